"""The controls that hold a pose: each keyframe's tendon tensions, solved on the model.

At rest (qvel = qacc = 0) the hand holds a pose when its tendons' pull balances the Nitinol
springs and gravity. The balance is taken in the named joints' coordinates (each named joint
moving with the helpers and the DIP its ``<equality><joint>`` ties make follow it,
:func:`rimcad.sim.state.joint_direction`): along those directions the equality constraints do
no work, so by virtual work the tie forces drop out and fifteen equations remain, one per named
joint, ``Uᵀ(qfrc_actuator + qfrc_passive − qfrc_bias) = 0``. A joint at one of its stops is
balanced too when the net force pushes it into the stop (the limit carries it).

The tendons only pull (ctrl ≥ 0) and the thumb's five cannot pull every way: a pose is not
always one the hand can hold. :func:`hold_pose` therefore solves, by bounded nonlinear least
squares, for the controls (within ctrlrange) *and* the named angles (within their ranges) of the
pose nearest the one asked for that is in balance. Each joint's imbalance enters divided by its
stiffness, i.e. as the angle its spring would have to give to absorb it, weighted
:data:`BALANCE_WEIGHT` times an angle off the target, so a balanced pose wins over a nearer one.
Joints given no target (the rolling CMC 4 and 5, driven by nothing but the tendons that cross
them and contacts, Table 7) go wherever the balance puts them.

Contacts are not in this balance: the objects (parked on the floor, or held in a grasp) settle on
the real simulation (:func:`settle`). Imports MuJoCo and SciPy lazily.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rimcad.sim import state

# Numerical settings of the solve, none a property of the hand:
# - a joint out of balance by the torque its spring gives over this weight's inverse in radians
#   costs as much as being that many radians off its target (1e3: a thousandth of a radian of
#   imbalance weighs like a radian of pose);
BALANCE_WEIGHT = 1e3
# - among the controls that hold the same pose, the least tension (per unit of the stall force):
#   a small weight that only breaks ties between redundant tendons;
TENSION_WEIGHT = 1e-4
# - a named angle within this of its stop counts as on it (the solver keeps strictly inside);
AT_STOP_RAD = 1e-6
# - the step of the balance's differences in the angles, and the solver's stopping tolerances and
#   evaluation budget. The budget stops it along the flat valley of balanced poses (the thumb's
#   five tendons trade against each other), so the pose is the same on every run. Measured on the
#   default hand, 60 evaluations against 200: the imbalance left at most 5.5e-6 rad against
#   1.4e-7 (a spring's give of under 0.001° either way: both hold), the functional key 10.4°
#   from its aim at most against 8.7°, in a quarter of the time (3.6 s against 15 s a key).
ANGLE_STEP_RAD = 1e-7
SOLVE_TOLERANCE = 1e-12
SOLVE_EVALUATIONS = 60


def _mujoco():
    import mujoco

    return mujoco


@dataclass(frozen=True)
class Hold:
    """A pose the hand holds, and what holds it."""

    named_rad: dict[str, float]  # every named joint
    ctrl: np.ndarray  # tendon tensions (N), within ctrlrange
    imbalance_rad: float  # the largest imbalance left, over the joint's stiffness (rad)
    off_target_rad: dict[str, float]  # how far each targeted joint ended from its target


def named_joints(model) -> list[int]:
    """The hinges no joint equality makes follow another: the joints a user drives."""
    mj = _mujoco()
    dependent = set(state.ties(model).dependent.tolist())
    return [j for j in range(model.njnt) if model.jnt_type[j] == mj.mjtJoint.mjJNT_HINGE and j not in dependent]


def imbalance(model, data, joints: list[int], directions: np.ndarray) -> np.ndarray:
    """The net generalized force on each named joint at rest (N·m; after mj_forward with qvel = 0),
    the part a joint's stop carries taken off."""
    net = directions.T @ (data.qfrc_actuator + data.qfrc_passive - data.qfrc_bias)
    for i, j in enumerate(joints):
        if not model.jnt_limited[j]:
            continue
        q = data.qpos[model.jnt_qposadr[j]]
        lo, hi = model.jnt_range[j]
        if q <= lo + AT_STOP_RAD:
            net[i] = max(net[i], 0.0)  # pushed into its lower stop: the stop holds it
        elif q >= hi - AT_STOP_RAD:
            net[i] = min(net[i], 0.0)
    return net


class _Statics:
    """The model at rest at a pose given by its named joints: the balance of :func:`imbalance`
    and its derivatives, with only the stages of mj_forward the balance needs (no collision, no
    constraint solve: neither enters it)."""

    def __init__(self, model, base_qpos, extra=None):
        mj = _mujoco()
        self.extra = extra
        self.model, self.data = model, mj.MjData(model)
        self.joints = named_joints(model)
        self.names = [model.joint(j).name for j in self.joints]
        self.adr = model.jnt_qposadr[self.joints]
        self.directions = np.column_stack([state.joint_direction(model, n) for n in self.names])
        self.stiffness = np.array([state.joint_stiffness(model, n) for n in self.names])
        self.base = np.array(base_qpos, dtype=float)
        t = state.ties(model)
        self.ties = [(int(a1), int(a2), [float(c) for c in poly]) for a1, a2, poly in zip(t.adr1, t.adr2, t.poly)]

    def place(self, q_named) -> None:
        """qpos at the named angles, every tied joint on its equality (as state.set_pose)."""
        qpos, q0 = self.data.qpos, self.model.qpos0
        qpos[:] = self.base
        qpos[self.adr] = q_named
        for a1, a2, (c0, c1, c2, c3, c4) in self.ties:  # leaders first
            x = qpos[a2] - q0[a2]
            qpos[a1] = q0[a1] + c0 + x * (c1 + x * (c2 + x * (c3 + x * c4)))
        self.data.qvel[:] = 0

    def balance(self, q_named, ctrl) -> np.ndarray:
        """Each named joint's imbalance over its stiffness (rad), then the ``extra`` residuals
        of the pose (a function of the data after its kinematics)."""
        mj, m, d = _mujoco(), self.model, self.data
        self.place(q_named)
        d.ctrl[:] = ctrl
        mj.mj_kinematics(m, d)
        mj.mj_comPos(m, d)
        mj.mj_tendon(m, d)
        mj.mj_transmission(m, d)
        mj.mj_fwdVelocity(m, d)  # qfrc_bias (gravity at rest) and qfrc_passive (the springs)
        mj.mj_fwdActuation(m, d)
        own = imbalance(m, d, self.joints, self.directions) / self.stiffness
        return own if self.extra is None else np.concatenate([own, np.atleast_1d(self.extra(m, d))])

    def per_tension(self) -> np.ndarray:
        """d(balance)/d(ctrl) at the last pose placed (the balance is linear in the tensions)."""
        mj, m, d = _mujoco(), self.model, self.data
        cols = []
        for a in range(m.nu):
            d.ctrl[:] = 0.0
            d.ctrl[a] = 1.0
            mj.mj_fwdActuation(m, d)
            cols.append(self.directions.T @ d.qfrc_actuator / self.stiffness)
        return np.column_stack(cols)


def hold_pose(model, base_qpos, targets_rad: dict[str, float], target_weight: float = 1.0,
              extra=None) -> Hold:
    """The balanced pose nearest ``targets_rad`` (named joint → angle) and its controls.

    Every named joint is solved; those without a target only by the balance, from their
    spring's rest angle. ``base_qpos`` supplies everything else (the objects). ``extra``: more
    residuals the pose should zero, ``extra(model, data)`` after the pose's kinematics (e.g. two
    fingertips meeting), beside the angles off their targets times ``target_weight`` (per rad).
    See the module's docstring for the problem solved."""
    from scipy.optimize import least_squares, lsq_linear

    s = _Statics(model, base_qpos, extra)
    unknown = [n for n in targets_rad if n not in s.names]
    if unknown:
        raise ValueError(f"not named joints of the model: {unknown}")
    aimed = np.array([n in targets_rad for n in s.names])
    rest = model.qpos_spring[s.adr]
    lo_q, hi_q = model.jnt_range[s.joints, 0].copy(), model.jnt_range[s.joints, 1].copy()
    target = np.clip([targets_rad.get(n, r) for n, r in zip(s.names, rest)], lo_q, hi_q)
    lo_c, hi_c = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    nq = len(s.joints)
    tension = TENSION_WEIGHT / hi_c

    def residual(x):
        b = s.balance(x[:nq], x[nq:])
        return np.concatenate([BALANCE_WEIGHT * b[:nq], b[nq:], target_weight * (x[:nq] - target)[aimed],
                               tension * x[nq:]])

    def jacobian(x):
        here = s.balance(x[:nq], x[nq:])
        per_tension = s.per_tension()
        per_angle = np.empty((len(here), nq))
        for i in range(nq):  # forward differences, stepping away from the nearer stop
            step = ANGLE_STEP_RAD if x[i] + ANGLE_STEP_RAD <= hi_q[i] else -ANGLE_STEP_RAD
            moved = x[:nq].copy()
            moved[i] += step
            per_angle[:, i] = (s.balance(moved, x[nq:]) - here) / step
        per_tension = np.vstack([per_tension, np.zeros((len(here) - nq, model.nu))])  # the extra: the pose's alone
        return np.vstack([BALANCE_WEIGHT * np.hstack([per_angle[:nq], per_tension[:nq]]),
                          np.hstack([per_angle[nq:], per_tension[nq:]]),
                          np.hstack([target_weight * np.eye(nq)[aimed], np.zeros((int(aimed.sum()), model.nu))]),
                          np.hstack([np.zeros((model.nu, nq)), np.diag(tension)])])

    # Start at the targets (the others at their springs' rest) with the tensions that balance
    # them best there, a linear problem (the balance is linear in the tensions): from there the
    # pose moves only where the tendons cannot hold it. A start on a stop stays on it (the solver
    # moves it a hair inside, within AT_STOP_RAD).
    unbalanced = s.balance(target, np.zeros(model.nu))[:nq]
    first = lsq_linear(np.vstack([s.per_tension(), np.diag(tension)]), np.r_[-unbalanced, np.zeros(model.nu)],
                       bounds=(lo_c, hi_c))
    x0 = np.concatenate([target, first.x])
    sol = least_squares(residual, x0, jac=jacobian, bounds=(np.r_[lo_q, lo_c], np.r_[hi_q, hi_c]),
                        xtol=SOLVE_TOLERANCE, ftol=SOLVE_TOLERANCE, gtol=SOLVE_TOLERANCE,
                        max_nfev=SOLVE_EVALUATIONS)
    q = sol.x[:nq].copy()
    # On a stop to within the solver's margin: on it.
    q = np.where(q - lo_q < AT_STOP_RAD, lo_q, np.where(hi_q - q < AT_STOP_RAD, hi_q, q))
    ctrl = sol.x[nq:].copy()
    left = float(np.abs(s.balance(q, ctrl)[:nq]).max())
    return Hold(dict(zip(s.names, q.tolist())), ctrl, left,
                {n: float(q[i] - target[i]) for i, n in enumerate(s.names) if aimed[i]})


def settle(model, qpos, ctrl, seconds: float) -> np.ndarray:
    """The state after ``seconds`` of the real simulation from rest at ``qpos`` under ``ctrl``,
    its tied joints put back on their equalities: where contacts (the objects on the floor, on
    the hand) and the constraints' give leave it."""
    mj = _mujoco()
    data = mj.MjData(model)
    data.qpos[:] = qpos
    data.ctrl[:] = ctrl
    mj.mj_forward(model, data)
    for _ in range(round(seconds / model.opt.timestep)):
        mj.mj_step(model, data)
    settled = data.qpos.copy()
    state.set_pose(model, data, {model.joint(j).name: float(settled[model.jnt_qposadr[j]])
                                 for j in named_joints(model)}, settled)
    return data.qpos.copy()
