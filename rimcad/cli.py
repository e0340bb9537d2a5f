"""Command line: arguments → pipeline → exit code (0 ok, 1 a check failed, 2 bad input)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from rimcad.errors import InputError, RimcadError
from rimcad.params import DEFAULT_PARAMS
from rimcad.params.schema import SIDES


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # bad arguments: exit 2 with one line, as for bad parameters
        self.print_usage(sys.stderr)
        print(f"rimcad: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="rimcad", description="Parametric CAD and fabrication generator for the RIM Hand.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    b = sub.add_parser("build", help="build every part of a hand (STEP, STL) and its manifest")
    b.add_argument("params", nargs="?", default=DEFAULT_PARAMS, help=f"parameter file (default {DEFAULT_PARAMS})")
    b.add_argument("--out", metavar="DIR", help="put out/<hand>/ and molds/<hand>/ under DIR (default: here)")
    b.add_argument("--jobs", type=int, metavar="N", help="worker processes (default: number of CPUs)")
    b.add_argument("--quiet", action="store_true", help="no progress display")
    b.add_argument("--hand-length", type=float, metavar="MM",
                   help="size the hand: wrist crease to middle fingertip (README: sizing a hand)")
    b.add_argument("--hand-breadth", type=float, metavar="MM", help="size the hand: across the metacarpal heads")
    b.add_argument("--side", choices=SIDES, help="left or right hand (default: the parameter file's)")
    c = sub.add_parser("check", help="validate a build folder (out/<hand>/); exit 1 on a failure")
    c.add_argument("dir", help="a build folder holding manifest.json")
    s = sub.add_parser("sim", help="run the simulation checks on a build folder's MuJoCo model; exit 1 on a failure")
    s.add_argument("dir", help="a build folder holding manifest.json and sim/")
    s.add_argument("--no-render", action="store_true", help="skip the pictures (DIR/renders/*.png)")
    s.add_argument("--quick", action="store_true",
                   help="skip the palm experiments (payload, contact area, metacarpal flexion, largest can)")
    t = sub.add_parser("batch", help="a hand for each person of a table: built, checked and simulated on Dask")
    t.add_argument("people", nargs="?", help="a CSV table: id, hand_length_mm, hand_breadth_mm, ... (README: batches)")
    t.add_argument("--sample", type=int, metavar="N", help="instead of a table: N people drawn from ANSUR II")
    t.add_argument("--seed", type=int, default=0, help="the sample's seed (default 0): the same seed, the same people")
    t.add_argument("--base", default=DEFAULT_PARAMS, help=f"the parameter file each hand is sized from (default {DEFAULT_PARAMS})")
    t.add_argument("--out", metavar="DIR", help="the batch's folder (default: here): out/<id>/, batch.csv, batch.html")
    t.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: number of CPUs)")
    t.add_argument("--scheduler", metavar="ADDRESS", help="run on this existing Dask cluster instead")
    t.add_argument("--cache", metavar="DIR", help="the artifact store (default DIR/cache); on a cluster, a path every worker sees")
    t.add_argument("--no-sim", action="store_true", help="build and check only")
    t.add_argument("--quiet", action="store_true", help="no progress display")
    return p


def _batch(args) -> int:
    from rimcad.batch.people import people_csv, read_people, sample_people
    from rimcad.batch.results import write_results
    from rimcad.batch.run import run_batch
    from rimcad.console import print_batch, progress
    from rimcad.output_root import check_output_root
    from rimcad.sizing import load_hand

    if (args.people is None) == (args.sample is None):
        raise InputError("give a table of people or --sample N, not both nor neither", key="PEOPLE.csv",
                         allowed="rimcad batch PEOPLE.csv, or rimcad batch --sample N")
    if args.workers is not None and args.workers < 1:
        raise InputError("must be at least 1", key="--workers", value=args.workers, allowed="a positive integer")
    root = Path(args.out) if args.out else Path.cwd()
    check_output_root(root, "--out" if args.out else "the working folder")
    if args.cache and Path(args.cache).exists() and not Path(args.cache).is_dir():
        raise InputError("is not a folder", key="--cache", value=args.cache, allowed="a folder (made if missing)")
    load_hand(args.base)  # a bad base is bad input, said once, before a cluster starts
    if args.people is not None:
        people, source = read_people(args.people), str(args.people)
    else:
        people, source = sample_people(args.sample, args.seed), f"sample of {args.sample} from ANSUR II (seed {args.seed})"
    result = run_batch(people, args.base, root, workers=args.workers, scheduler=args.scheduler, cache=args.cache,
                       sim=not args.no_sim, source=source, table=people_csv(people) if args.sample is not None else None,
                       reporter=None if args.quiet else progress("hands"))
    write_results(root, result.rows, result.summary)
    print_batch(result, root)
    return 0 if result.ok else 1


def main(argv: list[str] | None = None) -> int:
    code = _main(argv)
    try:
        sys.stdout.flush()
    except BrokenPipeError:  # the reader went away (| head): not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return code


def _main(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "build":
            from rimcad.console import print_summary, progress

            from rimcad.build import build

            reporter = None if args.quiet else progress()
            size = {"hand_length_mm": args.hand_length, "hand_breadth_mm": args.hand_breadth, "side": args.side}
            result = build(args.params, root=args.out, jobs=args.jobs, reporter=reporter,
                           size=size if any(v is not None for v in size.values()) else None)
            print_summary(result)
            return 0
        if args.command == "batch":
            return _batch(args)
        if args.command in ("check", "sim"):
            from rimcad.output_root import recover_folder

            recover_folder(Path(args.dir))  # a build killed while publishing there: its output undone first
        if args.command == "check":
            from rimcad.check import check_build
            from rimcad.console import print_report

            report = check_build(Path(args.dir))
            print_report(report)
            return 0 if report.ok else 1
        if args.command == "sim":
            from rimcad.check import Report
            from rimcad.console import print_report
            from rimcad.sim import run_checks

            report = Report(Path(args.dir), run_checks(Path(args.dir), experiments=not args.quick))
            if not args.no_render:
                from rimcad.sim.render import render

                report.findings += render(Path(args.dir))
            from rimcad.reporting.artifact import write_sim_results

            # Kept beside the pictures, for the build report (the next rimcad build shows them).
            write_sim_results(Path(args.dir), report.findings)
            print_report(report, detail=True, command="sim")
            return 0 if report.ok else 1
    except RimcadError as exc:
        print(f"rimcad: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:  # the reader went away (| head): nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        # The build has stopped its workers and removed what it staged (rimcad.build).
        print("rimcad: interrupted; the previous output is left as it was", file=sys.stderr)
        return 130
    return 2


if __name__ == "__main__":
    sys.exit(main())
