"""Batch benchmark: hands per hour on a local Dask cluster of 1 worker and of 2, the share of
artifacts the hands share or find in the store, and the scheduler's cost per task: the figures
behind the README's estimate for a cluster of K machines.

Each batch is the command a user types (`rimcad batch --sample N`, a fresh process, a fresh
folder and store), with the simulation off unless --sim. The two cluster sizes run in one
invocation, alternating when --repeat > 1, and are compared as a ratio: this machine is shared
and noisy. Then the same sample again into a fresh folder sharing the first run's store (a
second clinic, or a batch rebuilt elsewhere): what a hand costs when every costly artifact is
already made. Per-hand figures are medians over the batch's hands (their rows' stage times).

    python bench/batch_benchmark.py [--sample 4] [--seed 0] [--repeat 1] [--sim] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SLICING_OFF = {**os.environ, "RIMCAD_SLICER": os.environ.get("RIMCAD_SLICER", "")}


def batch(out: Path, sample: int, seed: int, workers: int, sim: bool, cache: Path | None = None) -> dict:
    args = [sys.executable, "-m", "rimcad", "batch", "--sample", str(sample), "--seed", str(seed), "--workers",
            str(workers), "--quiet", "--out", str(out)]
    args += [] if sim else ["--no-sim"]
    args += ["--cache", str(cache)] if cache else []
    t = time.perf_counter()
    subprocess.run(args, env=SLICING_OFF, stdout=subprocess.DEVNULL, check=False)
    seconds = time.perf_counter() - t
    rows = [json.loads(p.read_text()) for p in sorted((out / "batch" / "rows").glob("*.json"))]
    nodes = json.loads((out / "batch" / "nodes.json").read_text())
    built = [r for r in rows if r["status"] in ("passed", "failed")]
    return {"seconds": seconds, "rows": rows, "built": built, "nodes": nodes}


def per_hand(run: dict, stage: str) -> float:
    return statistics.median(r["seconds"].get(stage, 0.0) for r in run["built"]) if run["built"] else float("nan")


def node_seconds(run: dict) -> float:
    return sum(n.get("seconds", 0.0) for n in run["nodes"].values())


def scheduler_overhead(tasks: int = 2000) -> float:
    """Seconds per task of Dask itself: trivial tasks through a local cluster of 2 workers."""
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0") as cluster, \
            Client(cluster) as client:
        client.gather(client.map(abs, range(100)))  # warm
        t = time.perf_counter()
        client.gather(client.map(abs, range(-tasks, 0)))
        return (time.perf_counter() - t) / tasks


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sample", type=int, default=4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--sim", action="store_true", help="simulate each hand too (rimcad sim)")
    p.add_argument("--keep", type=Path, metavar="DIR", help="keep the first 2-worker batch's folder here")
    a = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="rimcad-batch-bench-") as tmp:
        tmp = Path(tmp)
        runs: dict[int, list[dict]] = {1: [], 2: []}
        for i in range(a.repeat):
            for workers in (1, 2) if i % 2 == 0 else (2, 1):
                runs[workers].append(batch(tmp / f"w{workers}_{i}", a.sample, a.seed, workers, a.sim))
        first = runs[2][0]
        warm = batch(tmp / "warm", a.sample, a.seed, 2, a.sim, cache=tmp / "w2_0" / "cache")
        overhead = scheduler_overhead()
        if a.keep:
            shutil.copytree(tmp / "w2_0", a.keep, ignore=shutil.ignore_patterns("cache"))
    n_built = len(first["built"])
    print(f"sample of {a.sample} (seed {a.seed}): {n_built} hands built, {a.sample - n_built} refused by the sizing; "
          f"simulation {'on' if a.sim else 'off'}; slicing {'on' if SLICING_OFF['RIMCAD_SLICER'] else 'off'}; "
          f"{os.cpu_count()} CPUs; {a.repeat} run(s) per cluster size")
    wall = {w: statistics.median(r["seconds"] for r in rs) for w, rs in runs.items()}
    for w in (1, 2):
        print(f"  {w} worker(s): {wall[w]:7.1f} s for the batch (median), {3600 * n_built / wall[w]:5.1f} hands per hour")
    print(f"  2 workers / 1 worker: {wall[1] / wall[2]:.2f}x the hands per hour")
    nodes = first["nodes"]
    requested = sum(r["artifacts"].get("requested", 0) for r in first["built"])
    made = sum(bool(n.get("made")) for n in nodes.values())
    print(f"  artifacts (cold): {requested} wanted by the hands, {len(nodes)} distinct nodes, "
          f"{requested - len(nodes)} shared between hands ({(requested - len(nodes)) / max(requested, 1):.1%}), {made} made")
    work = node_seconds(first) + sum(r["seconds"].get(s, 0.0) for r in first["built"] for s in ("size", "build", "check", "sim"))
    print(f"  work per hand (cold, the nodes' own seconds on the workers): {work / max(n_built, 1):.0f} s; "
          f"of which sizing {per_hand(first, 'size'):.1f} s, parts/casts/assembly "
          f"{node_seconds(first) / max(n_built, 1):.1f} s, the hand's build {per_hand(first, 'build'):.1f} s, "
          f"check {per_hand(first, 'check'):.1f} s, sim {per_hand(first, 'sim'):.1f} s (medians over hands)")
    warm_made = sum(bool(n.get("made")) for n in warm["nodes"].values())
    warm_work = sum(r["seconds"].get(s, 0.0) for r in warm["built"] for s in ("size", "build", "check", "sim"))
    print(f"  the same sample again, sharing the store: {warm['seconds']:.1f} s, {warm_made} artifacts made, "
          f"{3600 * n_built / warm['seconds']:.1f} hands per hour, work per hand {warm_work / max(n_built, 1):.0f} s "
          f"(the hand's build {per_hand(warm, 'build'):.1f} s, check {per_hand(warm, 'check'):.1f} s)")
    print(f"  Dask's own cost per task: {overhead * 1e3:.2f} ms (2,000 trivial tasks, 2 local workers); "
          f"a hand is {requested / max(n_built, 1) + 4:.0f} tasks")
    return 0


if __name__ == "__main__":
    sys.exit(main())
