"""Simulation checks of a build folder's MuJoCo model: ``run_checks(build_dir) -> [Finding]``.

Each check compares the model with the skeleton it was written from, or with what the paper and
the parameters require, and says in its detail what it measured:

1. the model compiles (the scene and the hand file on its own), is the one this build's
   parameters make, and weighs what the manifest says; 1 s of random controls inside ctrlrange
   raises no MuJoCo warning and leaves a finite state;
2. the fingertip sites follow the skeleton's forward kinematics within :data:`FK_TOLERANCE_MM`
   over a grid of poses;
3. one tendon pulled alone at the actuator's full force moves what it should (flexion: PIP and
   DIP at ⅔; lumbrical: MCP) to :data:`ROM_FRACTION` of the range, and released, every joint is
   back within :data:`RETURN_TOLERANCE_DEG` of neutral within :data:`RETURN_TIME_S`;
4. under that full load the rolling helpers stay within :data:`COUPLING_TOLERANCE_DEG` of eq. (2);
5. each tendon's excursion per joint angle in the model equals the skeleton's moment arm
   within :data:`MOMENT_ARM_TOLERANCE`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rimcad.mesh.validity import Finding
from rimcad.sim import scheme
from rimcad.sim.mjcf import (
    HAND_FILE,
    SCENE_FILE,
    SIM_DIR,
    BuildFolder,
    hand_model,
    joint_direction,
    read_build,
)
from rimcad.sim.scheme import JOINTS, M_PER_MM, TENDONS
from rimcad.skeleton.finger import FingerSkeleton

# The bars, from the task that set them (the simulation's acceptance list).
FK_TOLERANCE_MM = 0.5
ROM_FRACTION = 0.9
DIP_PER_PIP_TOLERANCE = 0.05
RETURN_TOLERANCE_DEG = 5.0
RETURN_TIME_S = 1.0
COUPLING_TOLERANCE_DEG = 0.5
MOMENT_ARM_TOLERANCE = 0.05
# The STL meshes are weighed by MuJoCo and by the build (B-rep volume); the build's own bar.
MASS_TOLERANCE = 0.01

# Design choices of the procedure (how long, how fine), none a dimension of the hand.
RANDOM_SECONDS = 1.0
RANDOM_SEED = 0
FK_GRID = 7  # poses per joint over its ROM
EXCURSION_GRID = 4
EXCURSION_STEP_RAD = 1e-5  # central differences of the skeleton's path length
NO_ARM_M = 1e-6  # below this a tendon does not act on a joint (a micrometre of moment arm)
HOLD_SECONDS = 0.5  # full force held; long enough to settle (slowest mode ≈ 0.15 s)
SETTLED_SECONDS = 0.1  # the held angle is the mean over the hold's last part
RAMP_SECONDS = 1.0  # slow ramp 0 → F: the force at which the driven joint reaches the bar
# What each tendon is meant to drive (section 2.2.1): flexion the PIP (the DIP follows through the
# coupling), lumbrical the MCP.
DRIVES = {"flexion": "pip", "lumbrical": "mcp"}


def _mujoco():
    import mujoco

    return mujoco


# -- model state helpers ----------------------------------------------------------------------

def set_pose(model, data, named_rad: dict[str, float]) -> None:
    """qpos at a pose given by named joints; every joint tied by an ``<equality><joint>`` (the
    rolling helpers, the DIP) is set from its polynomial in the model, in dependency order."""
    mj = _mujoco()
    data.qpos[:] = model.qpos0
    for name, value in named_rad.items():
        data.qpos[model.joint(name).qposadr[0]] = value
    eqs = [e for e in range(model.neq) if model.eq_type[e] == mj.mjtEq.mjEQ_JOINT and model.eq_obj2id[e] >= 0]
    for _ in range(len(eqs) + 1):  # a chain of dependencies is at most this long
        changed = False
        for e in eqs:
            a1 = model.jnt_qposadr[model.eq_obj1id[e]]
            a2 = model.jnt_qposadr[model.eq_obj2id[e]]
            x = data.qpos[a2] - model.qpos0[a2]
            value = model.qpos0[a1] + np.polynomial.polynomial.polyval(x, model.eq_data[e, :5])
            if value != data.qpos[a1]:
                data.qpos[a1], changed = value, True
        if not changed:
            break
    data.qvel[:] = 0
    mj.mj_forward(model, data)


def equality_residuals_rad(model, data) -> dict[str, float]:
    """How far each joint equality is from holding: q1 − q1₀ − poly(q2 − q2₀), by name."""
    mj = _mujoco()
    out = {}
    for e in range(model.neq):
        if model.eq_type[e] != mj.mjtEq.mjEQ_JOINT or model.eq_obj2id[e] < 0:
            continue
        a1 = model.jnt_qposadr[model.eq_obj1id[e]]
        a2 = model.jnt_qposadr[model.eq_obj2id[e]]
        poly = np.polynomial.polynomial.polyval(data.qpos[a2] - model.qpos0[a2], model.eq_data[e, :5])
        out[model.eq(e).name] = float(data.qpos[a1] - model.qpos0[a1] - poly)
    return out


def _coupling_errors_deg(model, data, prefix: str) -> tuple[float, float]:
    """(largest rolling-helper error, DIP coupling error) in degrees, for names under ``prefix``."""
    res = equality_residuals_rad(model, data)
    rolling = [abs(v) for k, v in res.items() if k.startswith(prefix) and "_roll" in k]
    dip = [abs(v) for k, v in res.items() if k.startswith(prefix) and k.endswith("_coupling")]
    return math.degrees(max(rolling, default=0.0)), math.degrees(max(dip, default=0.0))


def tendon_jacobian(model, data, tendon_id: int) -> np.ndarray:
    """d(ten_length)/dq of one tendon as a dense row (nv). MuJoCo ≥ 3.3 keeps ten_J sparse, its
    row structure in mjModel (earlier versions: in mjData, or ten_J dense)."""
    J = np.asarray(data.ten_J)
    if J.ndim == 2:
        return J[tendon_id].copy()
    owner = model if hasattr(model, "ten_J_rowadr") else data
    adr, nnz = int(owner.ten_J_rowadr[tendon_id]), int(owner.ten_J_rownnz[tendon_id])
    row = np.zeros(model.nv)
    row[np.asarray(owner.ten_J_colind[adr:adr + nnz])] = J[adr:adr + nnz]
    return row


def _warnings(data) -> dict[str, int]:
    mj = _mujoco()
    names = [n for n in mj.mjtWarning.__members__ if n != "mjNWARNING"]
    return {n.removeprefix("mjWARN_"): int(data.warning[getattr(mj.mjtWarning, n)].number) for n in names
            if data.warning[getattr(mj.mjtWarning, n)].number}


def _finite(data) -> bool:
    return bool(np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all() and np.isfinite(data.qacc).all())


def _in_palm_frame(model, data, side: str, point_world: np.ndarray) -> np.ndarray:
    """A world point in the hand frame (rh_palm's body frame), wherever the scene puts the hand."""
    palm = model.body(scheme.palm_name(side)).id
    return data.xmat[palm].reshape(3, 3).T @ (point_world - data.xpos[palm])


# -- the checks -------------------------------------------------------------------------------

@dataclass
class Pull:
    """One tendon pulled alone at full force, then released."""

    finger: str
    tendon: str
    held_deg: dict[str, float] = field(default_factory=dict)
    rolling_error_deg: float = 0.0  # largest helper error while loaded
    dip_error_deg: float = 0.0  # largest DIP-coupling error while loaded
    force_at_bar_n: float | None = None  # ramp force at which the driven joint reached the bar
    return_s: float | None = None  # None: not back within the window
    warnings: dict[str, int] = field(default_factory=dict)
    finite: bool = True


def pull(model, side: str, finger: FingerSkeleton, tendon: str, force_n: float) -> Pull:
    mj = _mujoco()
    data = mj.MjData(model)
    out = Pull(finger.name, tendon)
    prefix = f"{scheme.prefix(side)}_{finger.name}_"
    act = model.actuator(scheme.tendon_name(side, finger.name, tendon)).id
    adr = {j: model.joint(scheme.joint_name(side, finger.name, j)).qposadr[0] for j in JOINTS}
    drive = DRIVES[tendon]
    bar = ROM_FRACTION * math.radians(finger.rom_deg[drive][1])
    dt = model.opt.timestep

    # A slow ramp: the force that brings the driven joint to the bar (an upper bound of the
    # quasi-static force, as the joint lags the ramp a little).
    ramp = round(RAMP_SECONDS / dt)
    for i in range(ramp):
        data.ctrl[act] = force_n * (i + 1) / ramp
        mj.mj_step(model, data)
        if out.force_at_bar_n is None and data.qpos[adr[drive]] >= bar:
            out.force_at_bar_n = float(data.ctrl[act])

    ramp_warnings = _warnings(data)
    ramp_finite = _finite(data)

    # Full force applied at once from neutral (the harder case for the coupling), held.
    mj.mj_resetData(model, data)
    mj.mj_forward(model, data)
    data.ctrl[act] = force_n
    hold = round(HOLD_SECONDS / dt)
    settled = round(SETTLED_SECONDS / dt)
    tail = {j: [] for j in JOINTS}
    for i in range(hold):
        mj.mj_step(model, data)
        r, dd = _coupling_errors_deg(model, data, prefix)
        out.rolling_error_deg, out.dip_error_deg = max(out.rolling_error_deg, r), max(out.dip_error_deg, dd)
        if i >= hold - settled:
            for j in JOINTS:
                tail[j].append(data.qpos[adr[j]])
    out.held_deg = {j: math.degrees(float(np.mean(v))) for j, v in tail.items()}

    # Released: back within the tolerance, and staying there, within the window.
    data.ctrl[act] = 0.0
    back_since = None
    for i in range(round(RETURN_TIME_S / dt)):
        mj.mj_step(model, data)
        near = all(abs(math.degrees(data.qpos[adr[j]])) <= RETURN_TOLERANCE_DEG for j in JOINTS)
        if near and back_since is None:
            back_since = (i + 1) * dt
        elif not near:
            back_since = None
    out.return_s = back_since
    out.warnings = {k: ramp_warnings.get(k, 0) + _warnings(data).get(k, 0)
                    for k in sorted({*ramp_warnings, *_warnings(data)})}
    out.finite = ramp_finite and _finite(data)
    return out


def check_compiles(build: BuildFolder) -> tuple[list[Finding], object | None]:
    mj = _mujoco()
    sim = build.sim_dir
    findings = []
    model = None
    for name in (SCENE_FILE, HAND_FILE):
        path = sim / name
        try:
            m = mj.MjModel.from_xml_path(str(path))
            findings.append(Finding(f"{SIM_DIR}/{name}", "compiles", True,
                                    f"{m.nbody} bodies, {m.njnt} joints, {m.neq} equalities, {m.ntendon} tendons, "
                                    f"{m.nu} actuators"))
            if name == SCENE_FILE:
                model = m
        except (ValueError, FileNotFoundError) as exc:
            findings.append(Finding(f"{SIM_DIR}/{name}", "compiles", False, str(exc).splitlines()[0]))
    return findings, model


def check_up_to_date(build: BuildFolder) -> list[Finding]:
    expected = hand_model(build)
    out = []
    for name, text in ((HAND_FILE, expected.hand_xml), (SCENE_FILE, expected.scene_xml)):
        on_disk = (build.sim_dir / name).read_text(encoding="utf-8")
        out.append(Finding(f"{SIM_DIR}/{name}", "matches the build", on_disk == text,
                           "the text rimcad.sim.write_sim makes from this build's parameters and parts"
                           + ("" if on_disk == text else ": stale or edited, run write_sim again")))
    return out


def check_masses(model, build: BuildFolder) -> list[Finding]:
    listed = {a["name"]: a for a in build.manifest["artifacts"] if a.get("kind") == "part"}
    side = build.spec.side
    out = []
    worst, where = 0.0, ""
    for finger in build.skeleton.fingers.values():
        for seg, part in finger.parts.items():
            sim_g = float(model.body(scheme.body_name(side, finger.name, seg)).mass[0]) * 1000.0
            want = float(listed[part.name]["mass_g"])
            err = abs(sim_g - want) / want
            if err >= worst:
                worst, where = err, f"{part.name} {sim_g:.3f} g vs {want:.3f} g"
    out.append(Finding(f"{SIM_DIR}/{HAND_FILE}", "part masses match the manifest", worst <= MASS_TOLERANCE,
                       f"largest difference {worst:.3%} ({where}), limit {MASS_TOLERANCE:.0%}"))
    return out


def check_random_controls(model) -> list[Finding]:
    mj = _mujoco()
    data = mj.MjData(model)
    rng = np.random.default_rng(RANDOM_SEED)
    lo, hi = model.actuator_ctrlrange[:, 0], model.actuator_ctrlrange[:, 1]
    worst = 0.0
    for _ in range(round(RANDOM_SECONDS / model.opt.timestep)):
        data.ctrl[:] = rng.uniform(lo, hi)
        mj.mj_step(model, data)
        worst = max(worst, *(abs(v) for k, v in equality_residuals_rad(model, data).items() if "_roll" in k))
    warnings = _warnings(data)
    finite = _finite(data)
    return [Finding(f"{SIM_DIR}/{SCENE_FILE}", "random controls: no warning, finite state", not warnings and finite,
                    f"{RANDOM_SECONDS:g} s of uniform random tendon forces in ctrlrange, new each step; "
                    f"warnings {warnings or 'none'}, state {'finite' if finite else 'NOT finite'}, "
                    f"largest rolling-helper error {math.degrees(worst):.3f}°")]


def rom_grid(finger: FingerSkeleton, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """MCP and PIP angles (radians), ``steps`` each, over the finger's ranges."""
    return (np.radians(np.linspace(*finger.rom_deg["mcp"], steps)),
            np.radians(np.linspace(*finger.rom_deg["pip"], steps)))


def check_fingertips(model, build: BuildFolder) -> list[Finding]:
    mj = _mujoco()
    data = mj.MjData(model)
    side = build.spec.side
    out = []
    for finger in build.skeleton.fingers.values():
        mcp, pip = rom_grid(finger, FK_GRID)
        site = model.site(f"{scheme.prefix(side)}_{finger.name}_tip").id
        worst = 0.0
        for a in mcp:
            for p in pip:
                set_pose(model, data, {scheme.joint_name(side, finger.name, "mcp"): a,
                                       scheme.joint_name(side, finger.name, "pip"): p})
                got = _in_palm_frame(model, data, side, data.site_xpos[site])
                want = finger.in_hand(finger.tip(a, p)) * M_PER_MM
                worst = max(worst, float(np.linalg.norm(got - want)) / M_PER_MM)
        out.append(Finding(f"{scheme.prefix(side)}_{finger.name}", "fingertip follows the skeleton",
                           worst <= FK_TOLERANCE_MM,
                           f"largest tip error {worst:.2g} mm over {FK_GRID}×{FK_GRID} MCP×PIP poses "
                           f"(DIP following), limit {FK_TOLERANCE_MM:g} mm"))
    return out


def check_pulls(model, build: BuildFolder) -> tuple[list[Finding], list[Pull]]:
    side = build.spec.side
    force = build.spec.actuator.max_tendon_force_n
    out, pulls = [], []
    for finger in build.skeleton.fingers.values():
        art = f"{scheme.prefix(side)}_{finger.name}"
        for tendon in TENDONS:
            p = pull(model, side, finger, tendon, force)
            pulls.append(p)
            drive = DRIVES[tendon]
            rom = finger.rom_deg[drive][1]
            reached = p.held_deg[drive] / rom
            angles = ", ".join(f"{j.upper()} {p.held_deg[j]:.1f}°" for j in JOINTS)
            at_bar = "never" if p.force_at_bar_n is None else f"{p.force_at_bar_n:.1f} N"
            out.append(Finding(art, f"{tendon} pull reaches {ROM_FRACTION:.0%} of the {drive.upper()} range",
                               reached >= ROM_FRACTION and p.finite and not p.warnings,
                               f"at {force:g} N: {angles} ({reached:.1%} of {rom:g}°); "
                               f"a slow ramp reached the bar at {at_bar}"))
            if tendon == "flexion":
                ratio = p.held_deg["dip"] / p.held_deg["pip"] if p.held_deg["pip"] else float("nan")
                want = finger.dip_per_pip
                out.append(Finding(art, "flexion pull: DIP follows the PIP at 2/3",
                                   abs(ratio - want) <= DIP_PER_PIP_TOLERANCE,
                                   f"DIP/PIP {ratio:.4f}, want {want:.4f} ± {DIP_PER_PIP_TOLERANCE:g}"))
            else:
                still = max(abs(p.held_deg["pip"]), abs(p.held_deg["dip"]))
                out.append(Finding(art, "lumbrical pull leaves the PIP and DIP", still <= RETURN_TOLERANCE_DEG,
                                   f"PIP {p.held_deg['pip']:.2f}°, DIP {p.held_deg['dip']:.2f}° "
                                   f"(limit {RETURN_TOLERANCE_DEG:g}°: it crosses only the MCP)"))
            back = p.return_s is not None and p.return_s <= RETURN_TIME_S
            when = (f"every joint within {RETURN_TOLERANCE_DEG:g}° after {p.return_s:.3f} s" if p.return_s is not None
                    else f"not within {RETURN_TOLERANCE_DEG:g}° after {RETURN_TIME_S:g} s")
            out.append(Finding(art, f"{tendon} released: back to neutral", back and not p.warnings,
                               f"{when} (limit {RETURN_TIME_S:g} s); warnings {p.warnings or 'none'}"))
            out.append(Finding(art, f"{tendon} at full load: rolling coupling holds",
                               p.rolling_error_deg <= COUPLING_TOLERANCE_DEG and p.finite and not p.warnings,
                               f"largest helper error {p.rolling_error_deg:.3f}° (limit {COUPLING_TOLERANCE_DEG:g}°),"
                               f" DIP coupling error {p.dip_error_deg:.3f}°, {force:g} N applied at once"))
    return out, pulls


def skeleton_moment_arm_m(finger: FingerSkeleton, tendon: str, joint: str, mcp: float, pip: float) -> float:
    """−d(path length)/dθ of the skeleton's tendon waypoints, in m (positive: pulling flexes)."""
    h = EXCURSION_STEP_RAD

    def length(a, p):
        pts = finger.tendon_waypoints(tendon, a, p)
        return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))

    if joint == "mcp":
        d = (length(mcp + h, pip) - length(mcp - h, pip)) / (2 * h)
    else:
        d = (length(mcp, pip + h) - length(mcp, pip - h)) / (2 * h)
    return -d * M_PER_MM


def check_excursions(model, build: BuildFolder) -> list[Finding]:
    mj = _mujoco()
    data = mj.MjData(model)
    side = build.spec.side
    out = []
    for finger in build.skeleton.fingers.values():
        mcps, pips = rom_grid(finger, EXCURSION_GRID)
        for tendon in TENDONS:
            tid = model.tendon(scheme.tendon_name(side, finger.name, tendon)).id
            for joint in ("mcp", "pip"):
                u = joint_direction(model, side, finger, joint)
                sims, refs = [], []
                for a in mcps:
                    for p in pips:
                        set_pose(model, data, {scheme.joint_name(side, finger.name, "mcp"): a,
                                               scheme.joint_name(side, finger.name, "pip"): p})
                        sims.append(-float(tendon_jacobian(model, data, tid) @ u))
                        refs.append(skeleton_moment_arm_m(finger, tendon, joint, a, p))
                sims, refs = np.array(sims), np.array(refs)
                name = f"{tendon} excursion per {joint.upper()} angle = moment arm"
                if np.abs(refs).max() < NO_ARM_M:  # the tendon does not cross this joint: neither may pull on it
                    worst = float(np.abs(sims).max())
                    out.append(Finding(f"{scheme.prefix(side)}_{finger.name}", name, worst < NO_ARM_M,
                                       f"does not cross the {joint.upper()}: largest model arm {worst * 1e3:.2g} mm "
                                       f"(limit {NO_ARM_M * 1e3:g} mm)"))
                    continue
                worst = float(np.max(np.abs(sims - refs) / np.abs(refs)))
                out.append(Finding(f"{scheme.prefix(side)}_{finger.name}", name, worst <= MOMENT_ARM_TOLERANCE,
                                   f"model arm vs skeleton over {EXCURSION_GRID}×{EXCURSION_GRID} poses: largest "
                                   f"difference {worst:.2g} (limit {MOMENT_ARM_TOLERANCE:.0%}); skeleton arm "
                                   f"{refs.min() * 1e3:.2f} to {refs.max() * 1e3:.2f} mm"))
    return out


def run_checks(build_dir: Path) -> list[Finding]:
    """Every simulation check of ``build_dir`` (a folder written by rimcad build whose
    ``sim/`` was written by :func:`rimcad.sim.write_sim`).

    Raises:
        InputError: ``build_dir`` is not a complete build folder.
    """
    build = read_build(Path(build_dir))
    missing = [n for n in (HAND_FILE, SCENE_FILE) if not (build.sim_dir / n).is_file()]
    if missing:
        return [Finding(f"{SIM_DIR}/{n}", "present", False, "missing: write it with rimcad.sim.write_sim(build_dir)")
                for n in missing]
    findings, model = check_compiles(build)
    if model is None:
        return findings
    findings += check_up_to_date(build)
    findings += check_masses(model, build)
    findings += check_random_controls(model)
    findings += check_fingertips(model, build)
    pulls, _ = check_pulls(model, build)
    findings += pulls
    findings += check_excursions(model, build)
    return findings
