"""Pictures of the model: one PNG per keyframe and one of the hand holding the can.

``render(build_dir)`` writes ``renders/<keyframe>.png`` and ``renders/holding_can.png`` into a
build folder, offscreen. MuJoCo picks its OpenGL back end when it is first imported, from
``MUJOCO_GL``; the process that ran the checks may have imported it already with none set, so the
pictures are drawn in a child process (``python -m rimcad.sim.render DIR``) whose ``MUJOCO_GL``
defaults to ``egl`` (Mesa's software rasteriser needs no GPU and no display; ``osmesa`` works too
where Debian's ``libosmesa6`` is installed).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from rimcad.folder import RENDER_DIR, SCENE_FILE
from rimcad.mesh.validity import Finding
from rimcad.png import png_bytes

GL_DEFAULT = "egl"
# Design choices, display only: picture size, and the free camera's distance as a fraction of
# MuJoCo's default (which frames the whole scene, the parked objects included).
WIDTH, HEIGHT = 960, 720
HAND_DISTANCE = 0.5
# The hand holding the can, seen from the thumb's side along the can's axis.
CAN_VIEW = {"azimuth": 90.0, "elevation": -20.0, "distance": 0.45}
HOLDING = "holding_can"
_TIMEOUT_S = 300


def render(build_dir: Path) -> list[Finding]:
    """Draw the pictures in a child process; one finding saying what was written or why not."""
    build_dir = Path(build_dir)
    env = dict(os.environ)
    env.setdefault("MUJOCO_GL", GL_DEFAULT)
    proc = subprocess.run([sys.executable, "-m", "rimcad.sim.render", str(build_dir)], env=env,
                          capture_output=True, text=True, timeout=_TIMEOUT_S)
    lines = proc.stdout.strip().splitlines()
    if proc.returncode == 0 and lines:
        return [Finding(RENDER_DIR, "pictures drawn", True,
                        f"{len(lines)} PNGs, {WIDTH}×{HEIGHT}, MUJOCO_GL={env['MUJOCO_GL']}: " + ", ".join(lines))]
    why = (proc.stderr.strip().splitlines() or ["no output"])[-1]
    return [Finding(RENDER_DIR, "pictures drawn", False,
                    f"MUJOCO_GL={env['MUJOCO_GL']} failed: {why}. Try MUJOCO_GL=osmesa (Debian: libosmesa6), "
                    "or rimcad sim --no-render")]


def _draw(build_dir: Path) -> list[Path]:
    """In the child process: every keyframe, then the grip's end state, as PNGs."""
    import mujoco

    from rimcad.atomic import write_bytes
    from rimcad.sim import grip, scheme
    from rimcad.sim.build_folder import read_build
    from rimcad.sim.objects import CAN, NAMES

    build = read_build(build_dir)
    model = mujoco.MjModel.from_xml_path(str(build.sim_dir / SCENE_FILE))
    data = mujoco.MjData(model)
    out_dir = build_dir / RENDER_DIR
    written = []
    with mujoco.Renderer(model, HEIGHT, WIDTH) as renderer:
        camera = mujoco.MjvCamera()

        rgba = model.geom_rgba.copy()
        objects = [model.geom(name).id for name in NAMES]
        palm = model.body(scheme.palm_name(build.spec.side)).id

        def shot(name: str, lookat, distance: float, azimuth: float | None = None,
                 elevation: float | None = None) -> None:
            # Parked objects (on the floor, below the palm-up hand) would only crowd the picture.
            for g in objects:
                parked = data.geom_xpos[g][2] < data.xpos[palm][2]
                model.geom_rgba[g] = (0, 0, 0, 0) if parked else rgba[g]
            mujoco.mjv_defaultFreeCamera(model, camera)
            camera.lookat[:] = lookat
            camera.distance *= distance
            if azimuth is not None:
                camera.azimuth, camera.elevation = azimuth, elevation
            renderer.update_scene(data, camera)
            path = out_dir / f"{name}.png"
            write_bytes(path, png_bytes(renderer.render()))
            written.append(path)

        for k in range(model.nkey):
            mujoco.mj_resetDataKeyframe(model, data, k)
            mujoco.mj_forward(model, data)
            shot(model.key(k).name, model.stat.center, HAND_DISTANCE)
        held = grip.power_grip(model, build.spec)
        mujoco.mj_resetData(model, data)
        data.qpos[:] = held.qpos
        mujoco.mj_forward(model, data)
        shot(HOLDING, data.xpos[model.body(CAN).id], CAN_VIEW["distance"], CAN_VIEW["azimuth"],
             CAN_VIEW["elevation"])
    return written


if __name__ == "__main__":
    folder = Path(sys.argv[1])
    for p in _draw(folder):
        print(p.relative_to(folder).as_posix())
