"""The power grip across tendon forces, with the model's contact solver settings and without.

For a build folder's scene (rimcad build writes it), runs rimcad.sim.grip's power grip at each
tendon force, held palm-up and fingers down, and prints how far the can moved over the 2 s
hold: once with the model as written (elliptic friction cones, impratio and noslip iterations
of rimcad.sim.mjcf) and once with MuJoCo's defaults for them (pyramidal cones, impratio 1, no
noslip pass), everything else the same. "lost" is a move past the check's 10 mm. Simulated
figures: deterministic on one machine, so no repeats.

    python bench/grip_forces.py OUT/rim_hand [--forces 0,3,5,10,20,50]

The paper's 200 mA force (rimcad.sim.grip.grip_force_n, the checks' own) is always among them.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import mujoco

from rimcad.sim import grip
from rimcad.folder import SCENE_FILE
from rimcad.sim.build_folder import read_build

WAYS = {"palm-up": grip.PALM_UP, "fingers down": grip.HOLD_GRAVITY}


def moves(model, spec, forces) -> dict[float, tuple[float, float]]:
    return {f: tuple(grip.power_grip(model, spec, force_n=f, hold_gravity=g).hold_move_mm for g in WAYS.values())
            for f in forces}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build", type=Path)
    ap.add_argument("--forces", default="0,3,5,8,10,12,15,20,30,50")
    args = ap.parse_args()
    build = read_build(args.build)
    forces = sorted({*(float(f) for f in args.forces.split(",")), grip.grip_force_n(build.spec)})
    model = mujoco.MjModel.from_xml_path(str(build.sim_dir / SCENE_FILE))
    defaults = mujoco.MjModel.from_xml_path(str(build.sim_dir / SCENE_FILE))
    defaults.opt.cone, defaults.opt.impratio, defaults.opt.noslip_iterations = mujoco.mjtCone.mjCONE_PYRAMIDAL, 1.0, 0
    t = time.perf_counter()
    table = {"as written": moves(model, build.spec, forces), "MuJoCo's defaults": moves(defaults, build.spec, forces)}
    wall = time.perf_counter() - t

    def cell(mm: float) -> str:
        return f"{mm:6.2f}" if mm < grip.MAX_MOVE_MM else "  lost"

    print(f"{args.build}: the can's move over the {grip.HOLD_S:g} s hold (mm), palm-up / fingers down")
    print(f"{'force N':>8}  " + "  ".join(f"{k:>17}" for k in table))
    for f in forces:
        print(f"{f:8.2f}  " + "  ".join(f"{cell(t[f][0])} / {cell(t[f][1])}" for t in table.values()))
    print(f"({len(forces) * 4} grips in {wall:.0f} s)")


if __name__ == "__main__":
    main()
