"""Simulation checks of a build folder's MuJoCo model: ``run_checks(build_dir) -> [Finding]``.

Each check compares the model with the skeleton it was written from, or with what the paper and
the parameters require, and says in its detail what it measured:

1. the model compiles (the scene and the hand file on its own), is the one this build's
   parameters make, and weighs what the manifest says (each part, and the hand = parts + skins);
   1 s of random controls inside ctrlrange raises no MuJoCo warning and leaves a finite state;
   MuJoCo Menagerie's model test (rimcad.sim.model_test): 1 s of Halton noise on every actuator
   in each file raises no warning, and every keyframe, reset to its qpos and its ctrl, holds
   for 1 s (each joint within 1°, each object within 2 mm);
2. the fingertip sites follow the skeleton's forward kinematics within :data:`FK_TOLERANCE_MM`
   over a grid of poses;
3. one tendon pulled alone at the actuator's full force moves what it should (flexion: PIP and
   DIP at ⅔; lumbrical: MCP) to :data:`ROM_FRACTION` of the range, and released, every joint is
   back within :data:`RETURN_TOLERANCE_DEG` of neutral within :data:`RETURN_TIME_S`;
4. under that full load the rolling helpers stay within :data:`COUPLING_TOLERANCE_DEG` of eq. (2);
5. each tendon's excursion per joint angle in the model equals the skeleton's moment arm
   within :data:`MOMENT_ARM_TOLERANCE`; each thenar tendon turns the CMC 1 the way its moment
   arms say (:func:`thenar_reach`);
6. the power grip (rimcad.sim.grip) holds the can palm-up and fingers down where slack tendons
   lose it, at every force from the paper's 200 mA to the servos' stall; the soft palm's payload
   is measured against the rigid palm's; the palm squeezed across at the paper's 32 N gives its
   18 mm (:func:`check_palm_compression`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rimcad.folder import HAND_FILE, SCENE_FILE, SIM_DIR
from rimcad.mechanics import nitinol
from rimcad.params.schema import THUMB_JOINTS
from rimcad.mesh.validity import Finding
from rimcad.sim import grip, model_test, scheme, state
from rimcad.sim.mjcf import HAND_FRICTION, BuildFolder, hand_model, read_build, skin_layout
from rimcad.sim.objects import CAN, OBJECTS, object_named
from rimcad.sim.scene import pinch_pad_mm, rest_on_hand
from rimcad.sim.state import equality_residuals_rad, joint_direction, set_pose
from rimcad.skeleton.bodies import tendon_routes
from rimcad.units import M_PER_MM

# The bars, from the task that set them (the simulation's acceptance list).
FK_TOLERANCE_MM = 0.5
ROM_FRACTION = 0.9
DIP_PER_PIP_TOLERANCE = 0.05
RETURN_TOLERANCE_DEG = 5.0
RETURN_TIME_S = 1.0
COUPLING_TOLERANCE_DEG = 0.5
MOMENT_ARM_TOLERANCE = 0.05
# The ball of section 4.3.1 (its CMC 4 and 5 angles), laid where the can lies, from this far above
# so it starts clear of the hand whatever its size (it is then lowered onto the palm).
BALL = "ball"
BALL_START_ABOVE_M = 0.1
# Keyframes are written to 6 decimals (rimcad.sim.scene.KEY_DECIMALS): a tie may then be off by
# one unit of the last digit of each of its two joints.
KEY_EQUALITY_TOLERANCE_RAD = 2e-6
# The STL meshes are weighed by MuJoCo and by the build (B-rep volume); the build's own bar.
MASS_TOLERANCE = 0.01

# Section 4.3.2: the metacarpals compressed by 18 mm at about 32 N (about 28 %). Squeezed here
# between the index's and the little finger's MCP rolling centres (the metacarpal heads' joint
# line, where the paper's cable pulls) in steps to 32 N. Bar: the paper's 18 mm within 25 %
# (design choice: the paper reads its figure off a plot, "approximately").
PAPER_COMPRESSION_MM = 18.0
COMPRESSION_TOLERANCE = 0.25
COMPRESSION_RAYS = ("index", "little")
COMPRESSION_FORCES_N = (8.0, 16.0, 24.0, 32.0)
COMPRESSION_STEP_S = 0.5

# Design choices of the procedure (how long, how fine), none a dimension of the hand.
RANDOM_SECONDS = 1.0
RANDOM_SEED = 0
FK_GRID = 7  # poses per flexion joint over its ROM
EXCURSION_GRID = 4
CMC_GRID = 3  # poses per CMC rotation (rolling CMC 4 and 5, the CMC 1's three): its ends and middle
CMC_EXCURSION_GRID = 2  # its ends, for the excursions (the CMC 1's three make the grid 8 × larger)
EXCURSION_STEP_RAD = 1e-5  # central differences of the skeleton's path length
NEAR_AXIS_FRACTION = 0.1  # see check_excursions
NO_ARM_M = 1e-6  # below this a tendon does not act on a joint (a micrometre of moment arm)
HOLD_SECONDS = 0.5  # full force held; long enough to settle (slowest mode ≈ 0.15 s)
SETTLED_SECONDS = 0.1  # the held angle is the mean over the hold's last part
# The thenar tendons' reach: the CMC 1 rotations a tendon has a real lever on (a fifth of its
# largest arm or more) must turn at least this far its arm's way at full force.
THENAR_ARM_FRACTION = 0.2
THENAR_MIN_TURN_DEG = 2.0
RAMP_SECONDS = 1.0  # slow ramp 0 → F: the force at which the driven joint reaches the bar
# What each tendon is meant to drive (section 2.2.1: flexion the PIP, the DIP following through the
# coupling; lumbrical the MCP) is set per ray in :func:`rays`.


def _mujoco():
    import mujoco

    return mujoco


# -- the rays' kinematics, from the skeleton ------------------------------------------------

@dataclass(frozen=True)
class Ray:
    """A finger or the thumb, seen by the checks: its named joints (short keys), their ranges
    from the skeleton, and its chain as a function of those angles."""

    name: str
    skel: object  # FingerSkeleton or ThumbSkeleton
    keys: tuple[str, ...]  # "cmc", "mcp", "pip" | "cmc_flexion", ..., "mcp", "ip"
    ranges_rad: dict[str, tuple[float, float]]
    drives: dict[str, str]  # tendon → the joint it is meant to drive (section 2.2.1)
    leaves: dict[str, tuple[str, ...]]  # tendon → joints it must leave alone
    shown: tuple[str, ...]  # every joint the pulls report (a DIP, which follows, included)

    @property
    def thumb(self) -> bool:
        return self.name == scheme.THUMB

    def args(self, q: dict[str, float]):
        if self.thumb:
            return (tuple(q.get(f"cmc_{a}", 0.0) for a, _ in scheme.CMC_AXES), q.get("mcp", 0.0), q.get("ip", 0.0))
        return q.get("mcp", 0.0), q.get("pip", 0.0), q.get("cmc", 0.0)

    def poses(self, q: dict[str, float]) -> dict[str, np.ndarray]:
        return self.skel.part_poses(*self.args(q))

    def tip_hand_mm(self, q: dict[str, float]) -> np.ndarray:
        return self.skel.in_hand(self.skel.tip(*self.args(q)))

    def joint(self, side: str, key: str) -> str:
        return scheme.joint_name(side, self.name, key)


def rays(skeleton) -> list[Ray]:
    out = []
    for f in skeleton.fingers.values():
        keys = (("cmc",) if f.cmc_rom_deg is not None else ()) + ("mcp", "pip")
        rng = {k: tuple(np.radians(f.cmc_rom_deg if k == "cmc" else f.rom_deg[k])) for k in keys}
        out.append(Ray(f.name, f, keys, rng, {"flexion": "pip", "lumbrical": "mcp"},
                       {"lumbrical": ("pip", "dip")}, keys + ("dip",)))
    t = skeleton.thumb
    keys = tuple(f"cmc_{a}" for a, _ in scheme.CMC_AXES) + THUMB_JOINTS
    rng = {f"cmc_{a}": (-math.radians(t.cmc_limits_deg[a]), math.radians(t.cmc_limits_deg[a])) for a, _ in scheme.CMC_AXES}
    rng.update({j: tuple(np.radians(t.rom_deg[j])) for j in THUMB_JOINTS})
    # The thumb's flexion tendon ends in the distal phalanx (IP), its lumbrical in the proximal
    # one (MCP); each thenar tendon must turn the CMC 1 as the skeleton's moment arms about the
    # ball joint say (:func:`thenar_reach`).
    out.append(Ray(t.name, t, keys, rng, {"flexion": "ip", "lumbrical": "mcp"}, {"lumbrical": ("ip",)}, keys))
    return out


def reference_length_mm(skeleton, ray: Ray, tendon: str, q: dict[str, float]) -> float:
    """The tendon's length along the skeleton's waypoints at a pose: its route
    (``Skeleton.tendon_routes``, channels in the carpal block included) placed by
    ``Skeleton.placed_feature`` with the ray's parts at that pose."""
    poses = ray.poses(q)
    frames = {ray.skel.parts[seg].name: ray.skel.base @ t for seg, t in poses.items()}
    pts = np.vstack([skeleton.placed_feature(frames, part, feat)[0]
                     for part, feat in tendon_routes(skeleton, ray.name)[tendon]])
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def skeleton_moment_arm_m(skeleton, ray: Ray, tendon: str, key: str, q: dict[str, float]) -> float:
    """−d(path length)/dθ of the skeleton's tendon waypoints, in m (positive: pulling flexes)."""
    h = EXCURSION_STEP_RAD
    up, down = dict(q), dict(q)
    up[key] = q.get(key, 0.0) + h
    down[key] = q.get(key, 0.0) - h
    d = (reference_length_mm(skeleton, ray, tendon, up) - reference_length_mm(skeleton, ray, tendon, down)) / (2 * h)
    return -d * M_PER_MM


def joint_grid(ray: Ray, steps: int, cmc_steps: int) -> list[dict[str, float]]:
    """Poses over the ray's ranges: ``steps`` per flexion joint, ``cmc_steps`` per CMC rotation."""
    axes = [np.linspace(*ray.ranges_rad[k], cmc_steps if k.startswith("cmc") else steps) for k in ray.keys]
    return [dict(zip(ray.keys, map(float, combo))) for combo in itertools.product(*axes)]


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


def _in_palm_frame(model, data, side: str, point_world: np.ndarray) -> np.ndarray:
    """A world point in the hand frame (rh_palm's body frame), wherever the scene puts the hand."""
    palm = model.body(scheme.palm_name(side)).id
    return data.xmat[palm].reshape(3, 3).T @ (point_world - data.xpos[palm])


def _ray_tendons(model, side: str, ray: Ray) -> list[str]:
    """The ray's tendons as the model names them (every actuated tendon under its prefix)."""
    pre = f"{scheme.prefix(side)}_{ray.name}_"
    return [model.tendon(i).name.removeprefix(pre) for i in range(model.ntendon) if model.tendon(i).name.startswith(pre)]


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


def pull(model, side: str, ray: Ray, tendon: str, force_n: float) -> Pull:
    mj = _mujoco()
    data = mj.MjData(model)
    out = Pull(ray.name, tendon)
    prefix = f"{scheme.prefix(side)}_{ray.name}_"
    act = model.actuator(scheme.tendon_name(side, ray.name, tendon)).id
    adr = {j: model.joint(ray.joint(side, j)).qposadr[0] for j in ray.shown}
    drive = ray.drives.get(tendon)
    bar = None if drive is None else ROM_FRACTION * ray.ranges_rad[drive][1]
    dt = model.opt.timestep

    # A slow ramp: the force that brings the driven joint to the bar (an upper bound of the
    # quasi-static force, as the joint lags the ramp a little).
    ramp = round(RAMP_SECONDS / dt)
    for i in range(ramp):
        data.ctrl[act] = force_n * (i + 1) / ramp
        mj.mj_step(model, data)
        if bar is not None and out.force_at_bar_n is None and data.qpos[adr[drive]] >= bar:
            out.force_at_bar_n = float(data.ctrl[act])

    ramp_warnings = state.warnings(data)
    ramp_finite = state.finite(data)

    # Full force applied at once from neutral (the harder case for the coupling), held.
    mj.mj_resetData(model, data)
    mj.mj_forward(model, data)
    data.ctrl[act] = force_n
    hold = round(HOLD_SECONDS / dt)
    settled = round(SETTLED_SECONDS / dt)
    tail = {j: [] for j in adr}
    for i in range(hold):
        mj.mj_step(model, data)
        r, dd = _coupling_errors_deg(model, data, prefix)
        out.rolling_error_deg, out.dip_error_deg = max(out.rolling_error_deg, r), max(out.dip_error_deg, dd)
        if i >= hold - settled:
            for j in adr:
                tail[j].append(data.qpos[adr[j]])
    out.held_deg = {j: math.degrees(float(np.mean(v))) for j, v in tail.items()}

    # Released: back within the tolerance, and staying there, within the window.
    data.ctrl[act] = 0.0
    back_since = None
    for i in range(round(RETURN_TIME_S / dt)):
        mj.mj_step(model, data)
        near = all(abs(math.degrees(data.qpos[a])) <= RETURN_TOLERANCE_DEG for a in adr.values())
        if near and back_since is None:
            back_since = (i + 1) * dt
        elif not near:
            back_since = None
    out.return_s = back_since
    out.warnings = {k: ramp_warnings.get(k, 0) + state.warnings(data).get(k, 0)
                    for k in sorted({*ramp_warnings, *state.warnings(data)})}
    out.finite = ramp_finite and state.finite(data)
    return out


def check_compiles(build: BuildFolder) -> tuple[list[Finding], dict[str, object]]:
    """Compile the scene and the hand file on its own; the models that compiled, by file name."""
    mj = _mujoco()
    sim = build.sim_dir
    findings = []
    models = {}
    for name in (SCENE_FILE, HAND_FILE):
        path = sim / name
        try:
            m = mj.MjModel.from_xml_path(str(path))
            findings.append(Finding(f"{SIM_DIR}/{name}", "compiles", True,
                                    f"{m.nbody} bodies, {m.njnt} joints, {m.neq} equalities, {m.ntendon} tendons, "
                                    f"{m.nu} actuators"))
            models[name] = m
        except (ValueError, FileNotFoundError) as exc:
            findings.append(Finding(f"{SIM_DIR}/{name}", "compiles", False, str(exc).splitlines()[0]))
    return findings, models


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
    """Each part's body weighs its part (less the skin pieces it carries, rimcad.sim.skin), and
    the whole hand weighs its parts and skins, as the manifest lists them."""
    listed = {a["name"]: a for a in build.manifest["artifacts"] if a.get("kind") == "part"}
    side = build.spec.side
    carried = {k: sum(m for _, m, _ in v) for k, v in skin_layout(build).items()}
    worst, where = 0.0, ""
    for ray in (*build.skeleton.fingers.values(), build.skeleton.thumb):
        for seg, part in ray.parts.items():
            sim_g = (float(model.body(scheme.body_name(side, ray.name, seg)).mass[0])
                     - carried.get((ray.name, seg), 0.0)) * 1000.0
            want = float(listed[part.name]["mass_g"])
            err = abs(sim_g - want) / want
            if err >= worst:
                worst, where = err, f"{part.name} {sim_g:.3f} g vs {want:.3f} g"
    pre = scheme.prefix(side) + "_"
    hand_g = sum(float(model.body_mass[b]) for b in range(model.nbody) if model.body(b).name.startswith(pre)) * 1e3
    parts_g = sum(float(a["mass_g"]) for a in listed.values())
    skins_g = sum(float(a["mass_g"]) for a in build.skins.values())
    total_err = abs(hand_g - parts_g - skins_g) / (parts_g + skins_g)
    return [Finding(f"{SIM_DIR}/{HAND_FILE}", "part masses match the manifest", worst <= MASS_TOLERANCE,
                    f"largest difference {worst:.3%} ({where}, less its skin), limit {MASS_TOLERANCE:.0%}"),
            Finding(f"{SIM_DIR}/{HAND_FILE}", "hand mass = parts + skins", total_err <= MASS_TOLERANCE,
                    f"model {hand_g:.1f} g, manifest {parts_g:.1f} g of parts + {skins_g:.1f} g of skins "
                    f"= {parts_g + skins_g:.1f} g: {total_err:.3%} apart (limit {MASS_TOLERANCE:.0%}); each sleeve's "
                    f"mass split over its phalanges by volume, the palm skin's on the palm")]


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
    warnings = state.warnings(data)
    finite = state.finite(data)
    return [Finding(f"{SIM_DIR}/{SCENE_FILE}", "random controls: no warning, finite state", not warnings and finite,
                    f"{RANDOM_SECONDS:g} s of uniform random tendon forces in ctrlrange ({model.nu} actuators), "
                    f"new each step; warnings {warnings or 'none'}, state {'finite' if finite else 'NOT finite'}, "
                    f"largest rolling-helper error {math.degrees(worst):.3f}°")]


def _artifact(side: str, ray: Ray) -> str:
    return f"{scheme.prefix(side)}_{ray.name}"


def _grid_text(ray: Ray, grid: list) -> str:
    return f"{len(grid)} poses over {' × '.join(k.upper() for k in ray.keys)}"


def check_fingertips(model, build: BuildFolder) -> list[Finding]:
    mj = _mujoco()
    data = mj.MjData(model)
    side = build.spec.side
    out = []
    for ray in rays(build.skeleton):
        site = model.site(f"{scheme.prefix(side)}_{ray.name}_tip").id
        grid = joint_grid(ray, FK_GRID, CMC_GRID)
        worst = 0.0
        for q in grid:
            set_pose(model, data, {ray.joint(side, k): v for k, v in q.items()})
            got = _in_palm_frame(model, data, side, data.site_xpos[site])
            want = ray.tip_hand_mm(q) * M_PER_MM
            worst = max(worst, float(np.linalg.norm(got - want)) / M_PER_MM)
        out.append(Finding(_artifact(side, ray), "fingertip follows the skeleton", worst <= FK_TOLERANCE_MM,
                           f"largest tip error {worst:.2g} mm over {_grid_text(ray, grid)}"
                           f"{' (DIP following)' if 'dip' in ray.shown else ''}, limit {FK_TOLERANCE_MM:g} mm"))
    return out


def thenar_reach(ray: Ray, tendon: str, p: Pull) -> tuple[bool, str]:
    """A thenar tendon pulled alone turns the CMC 1 the way the skeleton's moment arms about the
    ball joint's three axes say (ThumbSkeleton.cmc_moment_arms, neutral): every rotation whose arm
    is at least :data:`THENAR_ARM_FRACTION` of the largest moves at least
    :data:`THENAR_MIN_TURN_DEG` in its arm's sense (positive arm: the rotation's positive sense)."""
    arms = ray.skel.cmc_moment_arms(tendon)
    big = np.abs(arms).max()
    bad, told = [], []
    for (axis, _), arm in zip(scheme.CMC_AXES, arms):
        got = p.held_deg[f"cmc_{axis}"]
        if abs(arm) >= THENAR_ARM_FRACTION * big:
            told.append(f"{axis} arm {arm:+.2f} mm → {got:+.1f}°")
            if math.copysign(1.0, arm) * got < THENAR_MIN_TURN_DEG:
                bad.append(axis)
    return not bad, ("skeleton's arms at neutral: " + ", ".join(told)
                     + (f"; against its arm: {', '.join(bad)}" if bad else "; each in its arm's sense")
                     + f" (arms under {THENAR_ARM_FRACTION:.0%} of the largest not judged)")


def check_pulls(model, build: BuildFolder) -> tuple[list[Finding], list[Pull]]:
    side = build.spec.side
    force = build.spec.actuator.max_tendon_force_n
    out, pulls = [], []
    for ray in rays(build.skeleton):
        art = _artifact(side, ray)
        for tendon in _ray_tendons(model, side, ray):
            p = pull(model, side, ray, tendon, force)
            pulls.append(p)
            angles = ", ".join(f"{j.upper()} {p.held_deg[j]:.1f}°" for j in ray.shown)
            drive = ray.drives.get(tendon)
            ok_run = p.finite and not p.warnings
            if drive is not None:
                rom = math.degrees(ray.ranges_rad[drive][1])
                reached = p.held_deg[drive] / rom
                at_bar = "never" if p.force_at_bar_n is None else f"{p.force_at_bar_n:.1f} N"
                out.append(Finding(art, f"{tendon} pull reaches {ROM_FRACTION:.0%} of the {drive.upper()} range",
                                   reached >= ROM_FRACTION and ok_run,
                                   f"at {force:g} N: {angles} ({reached:.1%} of {rom:g}°); "
                                   f"a slow ramp reached the bar at {at_bar}"))
            else:
                ok, said = thenar_reach(ray, tendon, p)
                out.append(Finding(art, f"{tendon} pull turns the CMC 1 as its moment arms say", ok and ok_run,
                                   f"at {force:g} N: {angles}; {said}"))
            if tendon == "flexion" and "dip" in ray.shown:
                ratio = p.held_deg["dip"] / p.held_deg["pip"] if p.held_deg["pip"] else float("nan")
                want = ray.skel.dip_per_pip
                out.append(Finding(art, "flexion pull: DIP follows the PIP at 2/3",
                                   abs(ratio - want) <= DIP_PER_PIP_TOLERANCE,
                                   f"DIP/PIP {ratio:.4f}, want {want:.4f} ± {DIP_PER_PIP_TOLERANCE:g}"))
            if tendon in ray.leaves:
                keep = ray.leaves[tendon]
                still = max(abs(p.held_deg[j]) for j in keep)
                out.append(Finding(art, f"{tendon} pull leaves the {' and '.join(j.upper() for j in keep)}",
                                   still <= RETURN_TOLERANCE_DEG,
                                   ", ".join(f"{j.upper()} {p.held_deg[j]:.2f}°" for j in keep)
                                   + f" (limit {RETURN_TOLERANCE_DEG:g}°: it crosses only the {drive.upper()})"))
            back = p.return_s is not None and p.return_s <= RETURN_TIME_S
            when = (f"every joint within {RETURN_TOLERANCE_DEG:g}° after {p.return_s:.3f} s" if p.return_s is not None
                    else f"not within {RETURN_TOLERANCE_DEG:g}° after {RETURN_TIME_S:g} s")
            out.append(Finding(art, f"{tendon} released: back to neutral", back and not p.warnings,
                               f"{when} (limit {RETURN_TIME_S:g} s); warnings {p.warnings or 'none'}"))
            out.append(Finding(art, f"{tendon} at full load: rolling coupling holds",
                               p.rolling_error_deg <= COUPLING_TOLERANCE_DEG and ok_run,
                               f"largest helper error {p.rolling_error_deg:.3f}° (limit {COUPLING_TOLERANCE_DEG:g}°),"
                               f" DIP coupling error {p.dip_error_deg:.3f}°, {force:g} N applied at once"))
    return out, pulls


def check_excursions(model, build: BuildFolder) -> list[Finding]:
    mj = _mujoco()
    data = mj.MjData(model)
    side = build.spec.side
    out = []
    for ray in rays(build.skeleton):
        grid = joint_grid(ray, EXCURSION_GRID, CMC_EXCURSION_GRID)
        tendons = _ray_tendons(model, side, ray)
        tid = {t: model.tendon(scheme.tendon_name(side, ray.name, t)).id for t in tendons}
        u = {k: joint_direction(model, ray.joint(side, k)) for k in ray.keys}
        sims = {(t, k): [] for t in tendons for k in ray.keys}
        refs = {(t, k): [] for t in tendons for k in ray.keys}
        for q in grid:
            set_pose(model, data, {ray.joint(side, k): v for k, v in q.items()})
            for t in tendons:
                row = tendon_jacobian(model, data, tid[t])
                for k in ray.keys:
                    sims[(t, k)].append(-float(row @ u[k]))
                    refs[(t, k)].append(skeleton_moment_arm_m(build.skeleton, ray, t, k, q))
        for (t, k), sim in sims.items():
            sim, ref = np.array(sim), np.array(refs[(t, k)])
            name = f"{t} excursion per {k.upper()} angle = moment arm"
            if np.abs(ref).max() < NO_ARM_M:  # the tendon does not cross this joint: neither may pull on it
                worst = float(np.abs(sim).max())
                out.append(Finding(_artifact(side, ray), name, worst < NO_ARM_M,
                                   f"does not cross the {k.upper()}: largest model arm {worst * 1e3:.2g} mm "
                                   f"(limit {NO_ARM_M * 1e3:g} mm)"))
                continue
            # Relative to the arm at each pose; where a tendon's line passes near a CMC rotation's
            # axis the arm goes through zero, and there to a tenth of its largest value.
            scale = np.maximum(np.abs(ref), NEAR_AXIS_FRACTION * np.abs(ref).max())
            worst = float(np.max(np.abs(sim - ref) / scale))
            out.append(Finding(_artifact(side, ray), name, worst <= MOMENT_ARM_TOLERANCE,
                               f"model arm vs skeleton over {_grid_text(ray, grid)}: largest difference "
                               f"{worst:.2g} (limit {MOMENT_ARM_TOLERANCE:.0%}); skeleton arm "
                               f"{ref.min() * 1e3:.2f} to {ref.max() * 1e3:.2f} mm"))
    return out


def ball_in_palm(model, side: str) -> np.ndarray:
    """The neutral state with the can parked (where the functional keyframe has it) and the ball
    in its place in the palm, resting on the hand (section 4.3.1's 70 mm ball)."""
    mj = _mujoco()
    data = mj.MjData(model)
    can = model.jnt_qposadr[model.body(CAN).jntadr[0]]
    ball = model.jnt_qposadr[model.body(BALL).jntadr[0]]
    data.qpos[:] = model.qpos0
    data.qpos[ball:ball + 3] = model.qpos0[can:can + 3]
    data.qpos[can:can + 7] = model.key_qpos[model.key("functional").id][can:can + 7]
    data.qpos[ball + 2] += BALL_START_ABOVE_M
    rest_on_hand(model, data, BALL, side)
    return data.qpos.copy()


def check_grip(model, build: BuildFolder) -> tuple[list[Finding], grip.Grip]:
    """The power grip of :mod:`rimcad.sim.grip`, two findings.

    - Issue 5's bar: the hand palm-up, the can held at the paper's 200 mA (moving less than
      :data:`grip.MAX_MOVE_MM` over the hold), and the same fingers down, where nothing but the
      fingers and thumb keep it in; with every tendon slack it is lost both ways (palm-up it rolls
      off the palm), which is what proves the grip holds it.
    - The same hold at every force of :data:`grip.FORCE_STEPS` up to the servos' stall, both
      ways: a grip that held only near one force would be a lucky point, not a grip.

    Beside them: the 70 mm ball's CMC 4 and 5 (the paper, 27° and 29°). Returns the findings and
    the fingers-down grip at 200 mA."""
    spec = build.spec
    ways = {"palm-up": grip.PALM_UP, "fingers down": grip.HOLD_GRAVITY}
    held = {w: grip.power_grip(model, spec, hold_gravity=g) for w, g in ways.items()}
    slack = {w: grip.power_grip(model, spec, force_n=0.0, hold_gravity=g) for w, g in ways.items()}
    base = held["fingers down"].force_n
    stall = spec.actuator.max_tendon_force_n
    forces = [base, *(f for f in (base * k for k in grip.FORCE_STEPS) if f < stall), stall]
    swept = {(w, base): g for w, g in held.items()}
    swept.update({(w, f): grip.power_grip(model, spec, force_n=f, hold_gravity=g)
                  for f in forces[1:] for w, g in ways.items()})
    ball = grip.power_grip(model, spec, held=BALL, qpos=ball_in_palm(model, spec.side), hold_gravity=None)

    def sound(g):
        return g.finite and not g.warnings

    def holds(g):
        return g.hold_move_mm < grip.MAX_MOVE_MM and sound(g)

    def cmc(state_qpos):
        return ", ".join(f"{f.name} CMC {math.degrees(state_qpos[model.joint(scheme.joint_name(spec.side, f.name, 'cmc')).qposadr[0]]):.1f}°"
                         for f in build.skeleton.fingers.values() if f.cmc_rom_deg is not None)

    ok = all(holds(g) for g in held.values()) and all(g.hold_move_mm > grip.MAX_MOVE_MM for g in slack.values())
    detail = (f"tendons {'/'.join(grip.GRIP_TENDONS)} of every ray at {base:.2f} N (the paper's 200 mA), skin "
              f"friction {HAND_FRICTION:g}: the can moved "
              + "; ".join(f"{w} {g.hold_move_mm:.2f} mm ({g.close_move_mm:.1f} mm while closing, touching "
                          f"{len(g.touching)} bodies)" for w, g in held.items())
              + f" over {grip.HOLD_S:g} s (limit {grip.MAX_MOVE_MM:g} mm); every tendon slack: "
              + ", ".join(f"{w} {g.hold_move_mm:.0f} mm" for w, g in slack.items())
              + f" (must exceed {grip.MAX_MOVE_MM:g} mm); {cmc(held['fingers down'].qpos)}; the 70 mm ball gripped "
              f"palm-up: {cmc(ball.qpos)} (the paper, with its soft palm: 27°, 29°); warnings "
              f"{', '.join(f'{k} {v}' for g in held.values() for k, v in g.warnings.items()) or 'none'}")
    worst = max(swept.items(), key=lambda kv: kv[1].hold_move_mm)
    range_ok = all(holds(g) for g in swept.values())
    range_detail = ("the can's largest move over the hold at each tendon force, palm-up / fingers down: "
                    + ", ".join(f"{f:.1f} N {swept[('palm-up', f)].hold_move_mm:.2f} / "
                                f"{swept[('fingers down', f)].hold_move_mm:.2f} mm" for f in forces)
                    + f" (limit {grip.MAX_MOVE_MM:g} mm; worst {worst[0][0]} at {worst[0][1]:.1f} N)")
    where = f"{SIM_DIR}/{SCENE_FILE}"
    return [Finding(where, "power grip holds the can palm-up and fingers down, slack tendons lose it", ok, detail),
            Finding(where, "power grip holds from 200 mA to the servos' stall", range_ok, range_detail)], held["fingers down"]


def check_payload(model, build: BuildFolder) -> list[Finding]:
    """Section 4.4.1's payload, soft palm against rigid (rimcad.sim.grip): fingers down at 200 mA,
    the pull on the can ramped until it slips. The paper: the soft palm holds more than twice the
    rigid palm's. The model does not reproduce that at 200 mA (measured on the default hand: the
    two within 4 %, see the README), so this row is a measurement: it reports both payloads and
    their ratio against the paper's, and fails only where the soft palm cannot hold the can
    itself fingers down (which the grip check asks too) or a run goes unstable."""
    spec = build.spec
    soft = grip.power_grip(model, spec, payload=True)
    rigid = grip.power_grip(grip.rigid_palm(model, spec.side), spec, payload=True)
    can = object_named(CAN).mass_kg

    def held(g):  # a grip that lost the can under its own weight held less than the can
        return g.payload_kg if g.payload_kg is not None else 0.0

    def text(g):
        return (f"{g.payload_kg * 1e3:.0f} g" if g.payload_kg is not None
                else f"under {can * 1e3:.0f} g (the can alone moved {g.hold_move_mm:.1f} mm)")

    ratio = held(soft) / held(rigid) if held(rigid) else float("inf")
    ok = held(soft) > can and soft.finite and rigid.finite
    return [Finding(f"{SIM_DIR}/{SCENE_FILE}", "payload: the soft palm holds more than the can", ok,
                    f"fingers down at {soft.force_n:.2f} N, pull ramped to {grip.PAYLOAD_MAX_N:g} N over "
                    f"{grip.PAYLOAD_RAMP_S:g} s until the can slips {grip.MAX_MOVE_MM:g} mm: soft palm {text(soft)} "
                    f"(the can alone {can * 1e3:.0f} g), rigid palm (the palm skin's shape, rigid, PLA friction "
                    f"{grip.PLA_FRICTION:g}, CMC 4 and 5 straight) {text(rigid)}; soft over rigid "
                    f"{'> ' + format(held(soft) / can, '.1f') if ratio == float('inf') else format(ratio, '.2f')} "
                    f"(the paper: more than 2; not reproduced at this force)")]


def check_palm_compression(model, build: BuildFolder) -> list[Finding]:
    """Section 4.3.2's palm compression: the metacarpals squeezed together across the palm, by
    equal and opposite pulls at the index's and the little finger's MCP rolling centres along the
    hand's z, stepped up to the paper's 32 N (each step held :data:`COMPRESSION_STEP_S`). The
    paper: 18 mm, about 28 % of the palm's breadth, at about 32 N; the check asks for its 18 mm
    within :data:`COMPRESSION_TOLERANCE` and reports the curve, and where the little CMC stops."""
    mj = _mujoco()
    side = build.spec.side
    data = mj.MjData(model)
    mj.mj_forward(model, data)
    palm = model.body(scheme.palm_name(side)).id
    a, b = (model.body(scheme.body_name(side, f, "proximal")).id for f in COMPRESSION_RAYS)
    # Across the palm, from the little finger toward the index: the hand's z on a right hand,
    # its −z on a left one (rimcad.skeleton.mirror).
    z = data.xmat[palm].reshape(3, 3)[:, 2].copy()  # a copy: data.xmat changes as it steps
    across = z * math.copysign(1.0, float((data.xpos[a] - data.xpos[b]) @ z))
    little_cmc = model.joint(scheme.joint_name(side, COMPRESSION_RAYS[1], "cmc"))
    top = math.radians(build.skeleton.fingers[COMPRESSION_RAYS[1]].cmc_rom_deg[1])

    def breadth():
        return float((data.xpos[a] - data.xpos[b]) @ across)

    start = breadth()
    curve, stop_at = [], None
    for force in COMPRESSION_FORCES_N:
        for _ in range(round(COMPRESSION_STEP_S / model.opt.timestep)):
            data.xfrc_applied[a, :3], data.xfrc_applied[b, :3] = -across * force, across * force
            mj.mj_step(model, data)
        curve.append((start - breadth()) / M_PER_MM)
        if stop_at is None and data.qpos[little_cmc.qposadr[0]] >= top - math.radians(0.5):
            stop_at = force
    squeeze = curve[-1]
    ok = abs(squeeze - PAPER_COMPRESSION_MM) <= COMPRESSION_TOLERANCE * PAPER_COMPRESSION_MM and state.finite(data)
    steps = ", ".join(f"{f:g} N {c:.1f} mm" for f, c in zip(COMPRESSION_FORCES_N, curve))
    return [Finding(f"{SIM_DIR}/{HAND_FILE}", "palm compression at 32 N is the paper's 18 mm", ok,
                    f"index and little MCP centres {start / M_PER_MM:.1f} mm apart, squeezed: {steps} "
                    f"({squeeze / (start / M_PER_MM):.0%} of the breadth); the paper: 18 mm, about 28 %, at about "
                    f"32 N (limit ±{COMPRESSION_TOLERANCE:.0%}); the {COMPRESSION_RAYS[1]} CMC at its "
                    f"{math.degrees(top):g}° stop from {'—' if stop_at is None else f'{stop_at:g} N'} on, beyond it "
                    f"the give of the joint limits and rolling constraints: the model's palm is soft to its stop "
                    f"and hard beyond, where the paper's force rises over the whole 18 mm")]


def check_keyframes(model, build: BuildFolder) -> list[Finding]:
    """Every keyframe keeps the equalities; neutral leaves the objects clear of the hand; pinch
    brings the thumb's and the index's pads together; power_grip has the can in the hand; and
    how far functional is from Hume's angles (its nearest pose the tendons hold)."""
    mj = _mujoco()
    data = mj.MjData(model)
    side = build.spec.side
    pre = scheme.prefix(side) + "_"
    worst, notes, ok = 0.0, [], True
    for k in range(model.nkey):
        mj.mj_resetDataKeyframe(model, data, k)
        mj.mj_forward(model, data)
        worst = max(worst, *(abs(v) for v in equality_residuals_rad(model, data).values()))
        touching = sorted({model.body(model.geom_bodyid[g]).name for c in data.contact[:data.ncon]
                           for g, other in ((c.geom1, c.geom2), (c.geom2, c.geom1))
                           if model.body(model.geom_bodyid[g]).name.startswith(pre)
                           and model.body(model.geom_bodyid[other]).name in {o.name for o in OBJECTS}})
        name = model.key(k).name
        if name == "neutral":
            ok &= not touching
            notes.append(f"neutral: objects touch {len(touching)} hand bodies")
        elif name == "functional":
            # The nearest pose the tendons hold (rimcad.sim.hold): the flexion tendon that holds
            # the PIP flexes the MCP too, so Hume's pair itself is out of reach. A measurement.
            off = {f"{f} {j.upper()}": math.degrees(data.qpos[model.joint(scheme.joint_name(side, f, j)).qposadr[0]])
                   - nitinol.FUNCTIONAL_ANGLE_DEG[j] for f in build.skeleton.fingers for j in ("mcp", "pip")}
            worst_at = max(off, key=lambda k: abs(off[k]))
            notes.append(f"functional: MCP and PIP from Hume's {nitinol.FUNCTIONAL_ANGLE_DEG['mcp']:g}° and "
                         f"{nitinol.FUNCTIONAL_ANGLE_DEG['pip']:g}° by {min(off.values()):+.1f}° to "
                         f"{max(off.values()):+.1f}° (most: {worst_at}), the nearest pose its tendons hold")
        elif name == "pinch":
            # The pads meet through their skins: the skeleton's bare pads (pinch_pad_mm apart)
            # would sink into the silicone, and the key is where the contact stops them.
            tips = [data.site_xpos[model.site(f"{pre}{r}_tip").id] for r in (scheme.THUMB, "index")]
            apart = float(np.linalg.norm(tips[0] - tips[1])) / M_PER_MM
            distal = {model.body(scheme.body_name(side, r, "distal")).id for r in (scheme.THUMB, "index")}
            pressed = sum(1 for c in data.contact[:data.ncon]
                          if {int(model.geom_bodyid[c.geom1]), int(model.geom_bodyid[c.geom2])} == distal)
            ok &= pressed > 0
            notes.append(f"pinch: the thumb's and the index's distal phalanges touch at {pressed} contacts, "
                         f"fingertip points {apart:.1f} mm apart (bare pads {pinch_pad_mm(build.skeleton):.1f} mm, "
                         f"the rest is skin)")
        elif name == "power_grip":
            ok &= bool(touching)
            notes.append(f"power_grip: the can touches {len(touching)} hand bodies")
    ok &= worst <= KEY_EQUALITY_TOLERANCE_RAD
    return [Finding(f"{SIM_DIR}/{SCENE_FILE}", "keyframes hold their equalities and their meaning", ok,
                    f"{model.nkey} keyframes, largest equality residual {math.degrees(worst):.2g}° "
                    f"(limit {math.degrees(KEY_EQUALITY_TOLERANCE_RAD):.2g}°); " + "; ".join(notes))]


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
    findings, models = check_compiles(build)
    if len(models) < 2:
        return findings
    scene, hand = models[SCENE_FILE], models[HAND_FILE]
    findings += check_up_to_date(build)
    findings += check_masses(hand, build)
    # Random controls in the scene, the can in the palm to be struck; the hand's own checks on
    # the hand file alone, so no object stands in a finger's way.
    findings += check_random_controls(scene)
    findings += model_test.run(models)
    findings += check_fingertips(hand, build)
    pulls, _ = check_pulls(hand, build)
    findings += pulls
    findings += check_excursions(hand, build)
    findings += check_palm_compression(hand, build)
    findings += check_keyframes(scene, build)
    found, _ = check_grip(scene, build)
    findings += found
    findings += check_payload(scene, build)
    return findings
