"""Build benchmark: cold build, no-op rebuild, one-finger-changed rebuild, where the time goes.

Each build is the command a user types (`rimcad build`, a fresh process, imports included).
Prints medians over repeated runs, and ratios (parallel over serial, rebuilds over cold)
measured in the same run, because this kind of machine is shared and noisy; then each step of
the build's walk over its artifacts (rimcad.graph), cold and no-op, from in-process builds
(BuildResult.stage_seconds), and the parts' worker times.

    python bench/build_benchmark.py [--repeat 3] [--jobs 2]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from rimcad.build import build

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / "params" / "rim_hand.yaml"


def cli_build(params: Path, root: Path, jobs: int) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "rimcad", "build", str(params), "--out", str(root), "--jobs", str(jobs),
                    "--quiet"], check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def ring_variant(base: dict, folder: Path, i: int) -> Path:
    """The default hand with the ring finger's PIP section narrowed (two parts change)."""
    ring = {**base["fingers"]["ring"], "width_mm": {**base["fingers"]["ring"]["width_mm"], "pip": 11.4 - 0.1 * i}}
    path = folder / f"ring{i}.yaml"
    path.write_text(yaml.safe_dump({**base, "fingers": {**base["fingers"], "ring": ring}}))
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    runs: dict[str, list[float]] = {"cold": [], "serial": [], "noop": [], "ring": []}
    base = yaml.safe_load(PARAMS.read_text())
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for i in range(args.repeat):
            root = tmp / f"cold{i}"
            runs["cold"].append(cli_build(PARAMS, root, args.jobs))
            runs["noop"].append(cli_build(PARAMS, root, args.jobs))
            runs["ring"].append(cli_build(ring_variant(base, tmp, i), root, args.jobs))
            runs["serial"].append(cli_build(PARAMS, tmp / f"serial{i}", 1))
        per_part: dict[str, list[float]] = {}
        stages: dict[str, dict[str, list[float]]] = {"cold": {}, "no-op": {}}
        for i in range(args.repeat):
            for run in ("cold", "no-op"):
                result = build(PARAMS, root=tmp / f"stages{i}", jobs=args.jobs)
                for name, s in result.stage_seconds.items():
                    stages[run].setdefault(name, []).append(s)
                stages[run].setdefault("whole build (in process)", []).append(result.seconds)
                if run == "cold":
                    for name, s in result.part_seconds.items():
                        per_part.setdefault(name, []).append(s)
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(f"rimcad build benchmark: default hand, {len(per_part)} parts, medians of {args.repeat} runs, "
          "`rimcad build` wall time")
    print(f"  cold build, --jobs {args.jobs}        {med['cold']:6.2f} s")
    print(f"  cold build, --jobs 1        {med['serial']:6.2f} s   (parallel / serial {med['cold'] / med['serial']:.2f})")
    print(f"  no-op rebuild               {med['noop']:6.2f} s   (/ cold {med['noop'] / med['cold']:.3f})")
    print(f"  ring PIP width changed      {med['ring']:6.2f} s   (2 parts rebuilt; / cold {med['ring'] / med['cold']:.2f})")
    print(f"  each step of the walk (in process, --jobs {args.jobs}), cold and no-op:")
    for name in stages["cold"]:
        cold = statistics.median(stages["cold"][name])
        noop = statistics.median(stages["no-op"].get(name, [0.0]))
        share = cold / statistics.median(stages["cold"]["whole build (in process)"])
        print(f"    {name:38s} {cold:7.2f} s  ({share:4.0%})   no-op {noop:6.3f} s")
    total = sum(statistics.median(v) for v in per_part.values())
    print(f"  per part, in its worker (solid + STEP + STL), sum {total:.2f} s:")
    for name, times in sorted(per_part.items(), key=lambda kv: -statistics.median(kv[1])):
        print(f"    {name:20s} {statistics.median(times):5.2f} s")


if __name__ == "__main__":
    main()
