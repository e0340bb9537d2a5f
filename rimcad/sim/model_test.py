"""MuJoCo Menagerie's model test, on the written model: ``run(models) -> [Finding]``.

Menagerie's own test compiles every scene, steps it for a while under pseudo-random controls
inside each actuator's ctrlrange and fails on any MuJoCo warning. Here (the compile is
rimcad.sim.checks.check_compiles):

- every keyframe, reset to (its qpos and its ctrl, the tensions that hold it: rimcad.sim.hold)
  and simulated for :data:`HOLD_S`, keeps every hinge within :data:`HOLD_JOINT_DEG` of the key
  and every object within :data:`HOLD_OBJECT_MM` of where the key puts it;
- each file (the hand alone, the scene) runs :data:`NOISE_S` under a Halton sequence on every
  actuator, scaled to its ctrlrange (a low-discrepancy sequence: the controls cover the whole
  box evenly and the run is the same every time);
- and none of these runs raises any MuJoCo warning (``data.warning``) or leaves a state that is
  not finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rimcad.mesh.validity import Finding
from rimcad.sim import state
from rimcad.folder import SIM_DIR

# The bars (the model test's acceptance list): a key held for 1 s moves no hinge more than 1°
# and no object more than 2 mm; 1 s of noise, no warning of any kind.
HOLD_S = 1.0
HOLD_JOINT_DEG = 1.0
HOLD_OBJECT_MM = 2.0
NOISE_S = 1.0


def _mujoco():
    import mujoco

    return mujoco


def halton(count: int, dimension: int) -> np.ndarray:
    """The first ``count`` points of the unscrambled Halton sequence in ``dimension`` dimensions
    (the radical inverses of 0, 1, 2, … in the first primes), in [0, 1)."""
    from scipy.stats import qmc

    return qmc.Halton(d=dimension, scramble=False).random(count)


@dataclass
class KeyHold:
    """One keyframe held: how far it moved."""

    name: str
    joint: str = ""
    joint_deg: float = 0.0  # the hinge that moved most, and by how much
    body: str = ""
    body_mm: float = 0.0  # the free body that moved most
    warnings: dict[str, int] = field(default_factory=dict)
    finite: bool = True

    @property
    def ok(self) -> bool:
        return (self.joint_deg <= HOLD_JOINT_DEG and self.body_mm <= HOLD_OBJECT_MM and not self.warnings
                and self.finite)


def hold_key(model, key: int, seconds: float = HOLD_S) -> KeyHold:
    """Reset to a keyframe (qpos and ctrl), simulate ``seconds``, measure how far it went: each
    hinge's angle from the key's, each free body's position from where the key puts it."""
    mj = _mujoco()
    data = mj.MjData(model)
    mj.mj_resetDataKeyframe(model, data, key)
    mj.mj_forward(model, data)
    hinges = [j for j in range(model.njnt) if model.jnt_type[j] == mj.mjtJoint.mjJNT_HINGE]
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mj.mjtJoint.mjJNT_FREE]
    adr = model.jnt_qposadr[hinges]
    start_q = data.qpos[adr].copy()
    start_x = {j: data.qpos[model.jnt_qposadr[j]:model.jnt_qposadr[j] + 3].copy() for j in free}
    out = KeyHold(model.key(key).name)
    for _ in range(round(seconds / model.opt.timestep)):
        mj.mj_step(model, data)
        moved = np.abs(data.qpos[adr] - start_q)
        i = int(np.argmax(moved))
        if math.degrees(moved[i]) > out.joint_deg:
            out.joint, out.joint_deg = model.joint(hinges[i]).name, math.degrees(float(moved[i]))
        for j, x in start_x.items():
            mm = float(np.linalg.norm(data.qpos[model.jnt_qposadr[j]:model.jnt_qposadr[j] + 3] - x)) * 1e3
            if mm > out.body_mm:
                out.body, out.body_mm = model.body(model.jnt_bodyid[j]).name, mm
    out.warnings, out.finite = state.warnings(data), state.finite(data)
    return out


def noise_run(model, seconds: float = NOISE_S):
    """``seconds`` from the model's initial state with the controls a Halton sequence of
    dimension ``nu`` (one point per step) scaled to each actuator's ctrlrange; the data after it."""
    mj = _mujoco()
    data = mj.MjData(model)
    mj.mj_forward(model, data)
    steps = round(seconds / model.opt.timestep)
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    controls = lo + (hi - lo) * halton(steps, model.nu)
    for u in controls:
        data.ctrl[:] = u
        mj.mj_step(model, data)
    return data


def _warned(found: dict[str, int], finite: bool) -> str:
    return (f"warnings {', '.join(f'{k} {v}' for k, v in found.items()) or 'none'}, "
            f"state {'finite' if finite else 'NOT finite'}")


def check_keys_hold(model, file: str) -> list[Finding]:
    """One finding per keyframe (:func:`hold_key`)."""
    out = []
    for k in range(model.nkey):
        h = hold_key(model, k)
        tension = model.key_ctrl[k]
        out.append(Finding(f"{SIM_DIR}/{file}", f"keyframe {h.name} holds for {HOLD_S:g} s", h.ok,
                           f"reset to the key, its tendons at {tension.min():.2f} to {tension.max():.2f} N: "
                           f"largest joint move {h.joint_deg:.3f}° "
                           f"({h.joint}; limit {HOLD_JOINT_DEG:g}°), largest object move {h.body_mm:.3f} mm "
                           f"({h.body}; limit {HOLD_OBJECT_MM:g} mm); {_warned(h.warnings, h.finite)}",
                           value=h.joint_deg, limit=HOLD_JOINT_DEG, unit="°",
                           figures={"object move mm": h.body_mm, "object limit mm": HOLD_OBJECT_MM}))
    return out


def check_noise(model, file: str) -> list[Finding]:
    """Menagerie's noise run on one file (:func:`noise_run`)."""
    data = noise_run(model)
    found, finite = state.warnings(data), state.finite(data)
    return [Finding(f"{SIM_DIR}/{file}", "Halton noise on every actuator: no warning", not found and finite,
                    f"{NOISE_S:g} s from the initial state, the {model.nu} tendon tensions a Halton sequence over "
                    f"their ctrlrange (one point a step); {_warned(found, finite)}")]


def run(models: dict) -> list[Finding]:
    """The model test on the compiled files (file name → model): the noise on each, the
    keyframes on those that have them."""
    out = []
    for file, model in models.items():
        out += check_noise(model, file)
        if model.nkey:
            out += check_keys_hold(model, file)
    return out
