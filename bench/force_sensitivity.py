"""The palm experiments against the tendon force: how much of each figure hangs on the one input
the paper does not give, the force its 200 mA makes (actuator.stall_current_a).

For a build folder (rimcad build writes its model), runs the payload of three palms, the contact
area and the metacarpal flexion of `rimcad sim` (rimcad.sim.grasp_checks, contact_area,
metacarpal_flexion) with the servo's stall current set so that 200 mA gives each tendon force
asked for, and prints each experiment's figures beside the paper's. The palm compression is left
out: the paper squeezes it with a cable, not the tendons. Simulated figures: deterministic on one
machine, so no repeats.

    python bench/force_sensitivity.py OUT/rim_hand [--times 0.5,1,2,4]

(--times: multiples of the paper's 200 mA force as the parameters make it.)
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import mujoco

from rimcad.folder import SCENE_FILE
from rimcad.sim import grip
from rimcad.sim.build_folder import read_build
from rimcad.sim.contact_area import check_contact_area
from rimcad.sim.grasp_checks import check_payload
from rimcad.sim.metacarpal_flexion import check_metacarpal_flexion


def at_force(build, force_n: float):
    """The build with the servo's stall current such that the paper's 200 mA pulls ``force_n``."""
    a = build.spec.actuator
    current = a.max_tendon_force_n * grip.GRIP_CURRENT_A / force_n
    spec = dataclasses.replace(build.spec, actuator=dataclasses.replace(a, stall_current_a=current))
    return dataclasses.replace(build, spec=spec)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build", type=Path)
    ap.add_argument("--times", default="0.5,1,2,4")
    args = ap.parse_args()
    build = read_build(args.build)
    model = mujoco.MjModel.from_xml_path(str(build.sim_dir / SCENE_FILE))
    own = grip.grip_force_n(build.spec)
    forces = sorted({own * float(k) for k in args.times.split(",")} | {own})
    columns = (("payload: the soft palm holds more than the can",
                ("soft palm g", "rigid palm g", "overlay palm g", "soft over rigid")),
               ("contact area: the cylinder gripped, soft palm and rigid", ("soft palm %", "rigid palm %")),
               ("metacarpal flexion on the baseball, by markers and SVD", ("ring flexion deg", "little flexion deg")))
    t = time.perf_counter()
    rows = {}
    for f in forces:
        b = at_force(build, f)
        found = {x.check: x for x in (*check_payload(model, b), *check_contact_area(model, b),
                                      *check_metacarpal_flexion(model, b))}
        rows[f] = {(check, k): found[check].figures.get(k) for check, keys in columns for k in keys}
    papers = {(check, k): found[check].figures.get(f"paper {k}") for check, keys in columns for k in keys}
    wall = time.perf_counter() - t
    heads = [k for _, keys in columns for k in keys]
    print(f"{args.build}: the palm experiments at each tendon force (the paper's 200 mA is {own:.2f} N here)")
    print(f"{'force N':>8}  " + "  ".join(f"{h:>15}" for h in heads))
    for f in forces:
        print(f"{f:8.2f}  " + "  ".join(f"{'—' if v is None else format(v, '.2f'):>15}" for v in rows[f].values()))
    print(f"{'paper':>8}  " + "  ".join(f"{'—' if v is None else format(v, '.2f'):>15}" for v in papers.values()))
    print(f"({len(forces)} forces in {wall:.0f} s)")


if __name__ == "__main__":
    main()
