"""The power grip (issue 5): the can held because of the grip, not because it lies in the palm.

The scene mounts the hand palm-up and lays the can across the palm (rimcad.sim.scene). From the
neutral keyframe every grip tendon (:data:`GRIP_TENDONS`: the fingers' flexion and lumbrical,
the thumb's five, its thenar tendons opposing it) is wound in over :data:`CLOSE_S` to the grip
force; then gravity is turned to the hold's direction in the hand's frame: :data:`PALM_UP` (the
issue's bar: the palm is not flat, and the can laid on it without a grip rolls off), or
:data:`HOLD_GRAVITY`, the hand *fingers down* (gravity along its distal axis, as if it hung from
the wrist), where nothing but the closed fingers and thumb keeps the can from falling out past
the fingertips. The can must stay within :data:`MAX_MOVE_MM` for :data:`HOLD_S`. The same run
with every tendon slack must lose it (more than :data:`MAX_MOVE_MM`): that is what proves the
grip holds it. Nothing holds the can but contact: no weld, no friction beyond the skins'
(rimcad.sim.mjcf.HAND_FRICTION); the contact solver's settings that keep static friction from
creeping are rimcad.sim.mjcf's CONE, IMPRATIO and NOSLIP_ITERATIONS.

The payload (section 4.4.1): the grip closed and turned fingers down, a pull on the can along
gravity is ramped up until it slips :data:`MAX_MOVE_MM`; the payload is the can plus that pull
over g. The rigid palm beside it is the same model with the palm pad made rigid: the pad's
shape kept (the paper replaced its soft palm with a "rigid counterpart"), its contact as stiff as
MuJoCo allows, its friction and the bare palm's and metacarpals' PLA's
(:data:`PLA_FRICTION`), and the rolling CMC 4 and 5 held straight: the paper's "Rigid Palm (no
deformation, low friction)"; the finger skins stay.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np

from rimcad.sim import scheme, state
from rimcad.sim.objects import CAN

# Section 2.2.1: the fingers close with their flexion and lumbrical tendons; the thumb with its
# own two and its thenar tendons (opposition, adduction, abduction), which turn it toward the
# fingers on its ball joint. Every actuator of these names, all at the same force.
GRIP_TENDONS = ("flexion", "lumbrical", "opposition", "adduction", "abduction")
# Gravity during the hold, in the hand frame (x distal): fingers down.
HOLD_GRAVITY = (1.0, 0.0, 0.0)
PALM_UP = (0.0, -1.0, 0.0)  # the mount's own: gravity against the palmar axis
# The payload ramp: up to this pull (N) over this time (s), slow against the grip's settling.
PAYLOAD_MAX_N = 20.0
PAYLOAD_RAMP_S = 4.0
# The rigid palm's surface: PLA on aluminium, design choice 0.3 (plastics on metal are quoted at
# 0.2 to 0.4 dry); the paper's "low friction".
PLA_FRICTION = 0.3
# The rigid pad's contact time constant in steps: two, MuJoCo's safe minimum (as the model's
# equality constraints, rimcad.sim.mjcf.CONSTRAINT_SOLREF), for a pad that does not give.
RIGID_TIME_STEPS = 2
# The bar (issue 5): held for 2 s, moving less than 10 mm.
HOLD_S = 2.0
MAX_MOVE_MM = 10.0
# The grip's force range: the 200 mA force times these, then the servos' stall (the parameters'
# actuator.max_tendon_force_n), each held both ways. Design choice: doublings, to the stall.
FORCE_STEPS = (2.0, 4.0)
# The grip's current. Section 4.4: every grasp and payload test drives each actuator "with a
# constant current of 200 mA", not at stall; the parameters' servo turns it into a tendon force
# (actuator.stall_current_a: 6.67 N on the default hand).
GRIP_CURRENT_A = 0.2
# Design choice: the servos wind the tendons in over this ramp (0 to the grip force) before the
# hold is timed; the fingers reach the can within about 0.1 s of it (measured).
CLOSE_S = 0.5


@dataclass
class Grip:
    force_n: float
    close_move_mm: float  # the can's travel while the hand closed on it
    hold_move_mm: float  # its largest displacement during the hold, from where the hold began
    qpos: np.ndarray  # the state at the end of the hold
    touching: list[str] = field(default_factory=list)  # hand bodies in contact with the can at the end
    warnings: dict[str, int] = field(default_factory=dict)
    finite: bool = True
    payload_kg: float | None = None  # the can and the pull it held (payload runs only)

    @property
    def holds(self) -> bool:
        """The object kept: it moved less than :data:`MAX_MOVE_MM` over the hold, the run sound
        (finite, no MuJoCo warning)."""
        return self.hold_move_mm < MAX_MOVE_MM and self.finite and not self.warnings


def grip_force_n(spec) -> float:
    """The tendon force of the paper's 200 mA grips (:data:`GRIP_CURRENT_A`), inside ctrlrange."""
    return spec.actuator.tendon_force_n(GRIP_CURRENT_A)


def grip_actuators(model, side: str, tendons=GRIP_TENDONS) -> list[int]:
    """Every ray's actuators of the given tendons (the model's own names, DESIGN.md §3)."""
    pre = scheme.prefix(side) + "_"
    out = []
    for a in range(model.nu):
        name = model.actuator(a).name
        if name.startswith(pre) and name.rsplit("_", 1)[-1] in tendons:
            out.append(a)
    return out


def _hand_gravity(model, data, side: str, direction) -> np.ndarray:
    """Gravity of the model's magnitude along ``direction`` given in the hand frame."""
    palm = model.body(scheme.palm_name(side)).id
    d = data.xmat[palm].reshape(3, 3) @ np.asarray(direction, dtype=float)
    return d / np.linalg.norm(d) * float(np.linalg.norm(model.opt.gravity))


def power_grip(model, spec, force_n: float | None = None, close_s: float = CLOSE_S, hold_s: float = HOLD_S,
               tendons=GRIP_TENDONS, hold_gravity=HOLD_GRAVITY, held: str = CAN, qpos=None,
               payload: bool = False) -> Grip:
    """Simulate the power grip from the model's neutral state (qpos0: the can at rest above the
    palm). ``force_n`` defaults to :func:`grip_force_n`; 0 measures the can without a grip.
    ``hold_gravity``: gravity's direction in the hand frame once the grip has closed (None: as
    the scene has it, palm-up). ``held`` and ``qpos``: another object, from another start (the
    ball laid in the palm). ``payload``: after the hold, ramp a pull on the object along gravity
    until it slips (:attr:`Grip.payload_kg`)."""
    import mujoco

    force = grip_force_n(spec) if force_n is None else force_n
    data = mujoco.MjData(model)
    if qpos is not None:
        data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    can = model.body(held).id
    acts = grip_actuators(model, spec.side, tendons)
    start = data.xpos[can].copy()
    dt = model.opt.timestep
    close = round(close_s / dt)
    for i in range(close):
        data.ctrl[acts] = force * (i + 1) / close  # a ramp: the servos wind the tendons in
        mujoco.mj_step(model, data)
    held = data.xpos[can].copy()
    worst = 0.0
    gravity = model.opt.gravity.copy()
    if hold_gravity is not None:
        model.opt.gravity[:] = _hand_gravity(model, data, spec.side, hold_gravity)
    payload_kg = None
    try:
        for _ in range(round(hold_s / dt)):
            mujoco.mj_step(model, data)
            worst = max(worst, float(np.linalg.norm(data.xpos[can] - held)))
        if payload and worst < MAX_MOVE_MM * 1e-3:
            down = model.opt.gravity / np.linalg.norm(model.opt.gravity)
            steps = round(PAYLOAD_RAMP_S / dt)
            for i in range(steps):
                pull = PAYLOAD_MAX_N * (i + 1) / steps
                data.xfrc_applied[can, :3] = down * pull
                mujoco.mj_step(model, data)
                if np.linalg.norm(data.xpos[can] - held) > MAX_MOVE_MM * 1e-3:
                    break
            payload_kg = float(model.body_subtreemass[can] + pull / np.linalg.norm(model.opt.gravity))
            data.xfrc_applied[can, :3] = 0.0
    finally:
        model.opt.gravity[:] = gravity
    touching = set()
    for c in data.contact[:data.ncon]:
        b1, b2 = model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]
        if can in (b1, b2):
            other = b2 if b1 == can else b1
            touching.add(model.body(other).name)
    return Grip(force, float(np.linalg.norm(held - start)) * 1e3, worst * 1e3, data.qpos.copy(),
                sorted(touching), state.warnings(data), state.finite(data), payload_kg)


def rigid_palm(model, side: str, overlay: bool = False):
    """A copy of the model with the paper's rigid palm: the palm pad's patches kept in shape, their
    contact as stiff as MuJoCo makes one safely (time constant :data:`RIGID_TIME_STEPS` steps,
    critically damped, the printed hull's impedance) and their friction :data:`PLA_FRICTION`,
    as the bare palm's and metacarpals' is; the rolling CMC 4 and 5 held straight. ``overlay``:
    the paper's second palm, rigid with a silicone overlay ("no deformation, high friction"):
    the same, but the pad's patches keep the skin's friction."""
    import mujoco

    rigid = copy.deepcopy(model)
    pre = scheme.prefix(side) + "_"
    palm = rigid.body(scheme.palm_name(side)).id
    printed = next(g for g in range(rigid.ngeom)
                   if rigid.geom_bodyid[g] == palm and rigid.geom_contype[g] and not rigid.geom(g).name.startswith(pre + "palm_skin_"))
    for g in range(rigid.ngeom):
        body = rigid.body(rigid.geom_bodyid[g]).name
        if rigid.geom(g).name.startswith(pre + "palm_skin_"):
            rigid.geom_solref[g] = (RIGID_TIME_STEPS * rigid.opt.timestep, 1.0)
            rigid.geom_solimp[g] = rigid.geom_solimp[printed]
            if not overlay:
                rigid.geom_friction[g, 0] = PLA_FRICTION
        elif rigid.geom_contype[g] and (body == scheme.palm_name(side) or body.endswith("_metacarpal")):
            rigid.geom_friction[g, 0] = PLA_FRICTION
    for j in range(rigid.njnt):
        name = rigid.joint(j).name
        if name.endswith("_cmc") and rigid.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            rigid.jnt_range[j] = (0.0, 0.0)
    return rigid
