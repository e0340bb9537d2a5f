"""Section 4.3.1's metacarpal flexion, measured as the paper measures it: the 70 mm baseball
gripped palm-up at 200 mA, markers on the 3rd, 4th and 5th metacarpals, their orientations by
singular value decomposition, and the 4th's and 5th's flexion against the plane of the 3rd.

The paper tracked three markers on each of the three metacarpals with motion capture, took the
3rd's as the reference plane, and found each of the 4th's and 5th's orientation by SVD of its
markers' coordinates: 27° and 29° for the RIM Hand with its soft palm, 27° and 23° for a human
hand. Here each metacarpal carries three markers fixed to its body (design choice: the two
corners of its base, ±half its width across, and the centre of its head, on its axis), read in
the gripped pose. The 3rd's plane is the plane of its markers (the singular vector of least
singular value is its normal, turned palmar); a metacarpal's long axis is its markers' singular
vector of greatest singular value (turned distal). Its flexion is the angle of that axis out of
the 3rd's plane, toward the palm, in the grip less the same angle in the neutral pose (the
carpal arch already tilts the 4th and 5th at rest).

The paper's own Table 2 gives the 4th CMC 10° of range and the 5th 44°. In this model nothing
but the CMC joint turns a metacarpal (the bones are rigid and the pad's pieces ride on them), so
the 4th cannot pass 10°; the row says so beside the figures.
"""

from __future__ import annotations

import math

import numpy as np

from rimcad.folder import SCENE_FILE, SIM_DIR
from rimcad.mesh.validity import Finding
from rimcad.sim import grip, scheme
from rimcad.sim.build_folder import BuildFolder
from rimcad.sim.grasp_checks import in_palm
from rimcad.sim.objects import BALL, object_named
from rimcad.sim.rays import load_mujoco
from rimcad.units import M_PER_MM

REFERENCE = "middle"  # the 3rd metacarpal
MEASURED = ("ring", "little")  # the 4th and 5th
PAPER_DEG = {"ring": 27.0, "little": 29.0}
HUMAN_DEG = {"ring": 27.0, "little": 23.0}


def markers_mm(part) -> np.ndarray:
    """A metacarpal's three markers in its own frame (x along it from its base, z across)."""
    half = float(part.half_width(0.0))
    return np.array([[0.0, 0.0, -half], [0.0, 0.0, half], [part.length_mm, 0.0, 0.0]])


def svd_axes(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The singular vectors of the centred points of greatest and of least singular value: a
    marker set's long axis and its plane's normal (signs as SVD gives them)."""
    _, _, vt = np.linalg.svd(points - points.mean(axis=0))
    return vt[0], vt[-1]


def flexion_deg(reference: np.ndarray, moving: np.ndarray, palmar: np.ndarray, distal: np.ndarray) -> float:
    """The angle of ``moving``'s long axis (turned along ``distal``) out of the plane of the
    ``reference`` markers (its normal turned along ``palmar``), positive toward the palm."""
    _, normal = svd_axes(reference)
    normal = normal if normal @ palmar >= 0 else -normal
    axis, _ = svd_axes(moving)
    axis = axis if axis @ distal >= 0 else -axis
    return math.degrees(math.asin(float(np.clip(axis @ normal, -1.0, 1.0))))


def _pose_angles(model, qpos: np.ndarray, build: BuildFolder) -> dict[str, float]:
    mj = load_mujoco()
    data = mj.MjData(model)
    data.qpos[:] = qpos
    mj.mj_kinematics(model, data)
    side = build.spec.side

    def world(ray: str) -> np.ndarray:
        b = model.body(scheme.body_name(side, ray, "metacarpal")).id
        pts = markers_mm(build.skeleton.fingers[ray].parts["metacarpal"])
        return data.xpos[b] / M_PER_MM + pts @ data.xmat[b].reshape(3, 3).T

    palm = data.xmat[model.body(scheme.palm_name(side)).id].reshape(3, 3)
    palmar, distal = palm[:, 1], palm[:, 0]  # the hand frame's y and x (rimcad.skeleton)
    ref = world(REFERENCE)
    return {ray: flexion_deg(ref, world(ray), palmar, distal) for ray in MEASURED}


def check_metacarpal_flexion(model, build: BuildFolder) -> list[Finding]:
    """The ball gripped palm-up at 200 mA; the 4th's and 5th's flexion against the 3rd's plane,
    beside the paper's and the human hand's (a measurement: it fails only where the grip loses
    the ball or goes unstable)."""
    spec = build.spec
    start = in_palm(model, spec.side, BALL)
    ball = grip.power_grip(model, spec, held=BALL, qpos=start, hold_gravity=None)
    rest, held = _pose_angles(model, model.qpos0, build), _pose_angles(model, ball.qpos, build)
    flexion = {ray: held[ray] - rest[ray] for ray in MEASURED}
    cmc = {ray: math.degrees(ball.qpos[model.joint(scheme.joint_name(spec.side, ray, "cmc")).qposadr[0]])
           for ray in MEASURED}
    ranges = {ray: build.skeleton.fingers[ray].cmc_rom_deg[1] for ray in MEASURED}
    ok = ball.holds
    diameter = object_named(build.objects, BALL).diameter_mm
    detail = (f"the {diameter:.1f} mm ball gripped palm-up at {ball.force_n:.2f} N (the paper's 200 mA); three markers on "
              f"each of the 3rd, 4th and 5th metacarpals, their axes by SVD, flexion out of the 3rd's plane "
              f"(less the neutral pose's {rest['ring']:.1f}° and {rest['little']:.1f}°): "
              + ", ".join(f"{'4th' if ray == 'ring' else '5th'} {flexion[ray]:.1f}° (its CMC {cmc[ray]:.1f}°, "
                          f"range {ranges[ray]:g}°; the paper {PAPER_DEG[ray]:g}°, a human hand {HUMAN_DEG[ray]:g}°)"
                          for ray in MEASURED)
              + f"; nothing but the CMC turns a metacarpal in this model (rigid bones, the pad's pieces ride "
              f"on them), so the 4th stays within its {ranges['ring']:g}° (Table 2) where the paper's reached "
              f"{PAPER_DEG['ring']:g}°; the ball moved {ball.hold_move_mm:.2f} mm over the hold "
              f"(limit {grip.MAX_MOVE_MM:g} mm)")
    figures = {**{f"{ray} flexion deg": flexion[ray] for ray in MEASURED},
               **{f"paper {ray} flexion deg": PAPER_DEG[ray] for ray in MEASURED},
               **{f"{ray} cmc deg": cmc[ray] for ray in MEASURED}}
    return [Finding(f"{SIM_DIR}/{SCENE_FILE}", "metacarpal flexion on the baseball, by markers and SVD", ok,
                    detail, value=flexion["little"], unit="°", figures=figures)]
