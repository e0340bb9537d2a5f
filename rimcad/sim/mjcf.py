"""The MuJoCo model of the four finger rays, written from the same skeleton as the CAD.

``write_sim(build_dir)`` reads a build folder (manifest.json, params.resolved.yaml, parts/*.stl)
and writes ``sim/rim_hand.xml`` (the hand, includable on its own, Menagerie style) and
``sim/scene.xml`` (includes the hand, adds a floor and a light). Every length comes from the
skeleton or the parameters; the STL parts stay in mm and are scaled by the mesh default class,
everything else is converted mm → m once, by :func:`_m`.

What the model is (the numbers that are design choices say so where they stand below):

- Bodies: ``rh_palm`` (a fixed root at the hand frame, carrying the carpal block's meshes)
  carries each finger's metacarpal, fixed (a rolling CMC of the skeleton is held at 0 until the
  palm is modelled), at DH frame 0 (``finger.base``) times the metacarpal's pose; each phalanx is
  a child of the part before it. Each part has a visual mesh geom (no contact, no mass) and a
  collision geom of the same STL, which MuJoCo collides as its convex hull and weighs exactly
  (``inertia="exact"``, density of the print material).
- Joints: see :mod:`rimcad.sim.scheme`. ``rh_{finger}_{mcp,pip,dip}`` carry the full anatomical
  angle with the ROM of ``spec.joints``; two helper hinges per joint and the DIP follow through
  ``<equality><joint>``.
- Tendons: the flexion and lumbrical tendons pass through sites at the skeleton's own tendon
  waypoints (the CAD channels' centre lines), from the metacarpal base to the knot.
- Actuators: one per tendon, ``ctrl`` = tendon tension in N, 0 to the servo's stall force
  (``spec.actuator.max_tendon_force_n``); gain −1, so the force only ever pulls (MuJoCo's
  tendon force is negative when it shortens the tendon). ``forcerange`` [−F, 0] guards it again.
- Nitinol returns: stiffness from :mod:`rimcad.mechanics.nitinol` on the named joints,
  springref 0 (the neutral pose is the wires' straight state); damping critical on each joint
  (:data:`DAMPING_RATIO`), found by compiling the model once undamped (two passes).
- Integration: semi-implicit Euler with explicit damping (:data:`INTEGRATOR`, and why).
- Keyframes: ``neutral``, and ``functional``, Hume et al.'s average functional posture (the one
  Tables 3–4's bend radii belong to).
- Not modelled yet: the thumb, and the CMC joints of the 4th and 5th rays (held at 0).
"""

from __future__ import annotations

import json
import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rimcad.atomic import write_text
from rimcad.errors import InputError
from rimcad.mechanics import nitinol
from rimcad.params import load_hand
from rimcad.params.schema import HandSpec
from rimcad.sim import scheme
from rimcad.sim.scheme import JOINTS, M_PER_MM, TENDONS
from rimcad.skeleton import SEGMENTS, Skeleton, build_skeleton
from rimcad.skeleton.finger import JOINT_SEGMENTS, TENDON_ROUTES, FingerSkeleton
from rimcad.skeleton.frames import apply

HAND_FILE = "rim_hand.xml"
SCENE_FILE = "scene.xml"
SIM_DIR = "sim"

# Design choice: 1 ms steps. The equality and limit constraints below are made as stiff as
# MuJoCo allows at this step (time constant 2·timestep, its safe minimum); the fastest joint
# mode (the little finger's PIP on its Nitinol spring) has a period near 40 ms.
TIMESTEP_S = 0.001
# Semi-implicit Euler with *explicit* joint damping (eulerdamp disabled). Measured with MuJoCo
# 4.0.1: every integrator that treats damping implicitly (Euler's default, implicitfast,
# implicit) lets the equality constraints slip, by tens of degrees under a 50 N pull, because
# the damping is folded into the inertia after the constraint forces are found, and the named
# hinges' own inertia (a phalanx about its own rolling centre) is small next to their damping.
# Explicit damping is stable while timestep·damping/inertia < 2; here it is at most 0.8.
INTEGRATOR = "Euler"
# Equality constraints (rolling helpers, DIP coupling) and joint limits: time constant at
# MuJoCo's safe minimum of two steps, critically damped, and impedance 0.9999 (MuJoCo's maximum)
# from the first micrometre, so the rolling joint does not slip under the full tendon force.
# FIELD-NOTES measured the defaults slipping 7.6°; these are tighter than its 0.005 s / 0.99.
CONSTRAINT_SOLREF = (2 * TIMESTEP_S, 1.0)
CONSTRAINT_SOLIMP = (0.9999, 0.9999, 0.001)
# Design choice: each joint critically damped on its Nitinol spring, b = 2·ζ·sqrt(k·I) with
# I the finger's effective inertia about that joint (rolling included) from the compiled model.
# What damps the real return, the wire's superelastic hysteresis and the tendons' channel
# friction, the paper does not measure; critical damping returns without bouncing on the
# neutral stop (the ROM starts at the springs' rest angle). The DIP's share sits on the PIP it
# follows (exact under the ⅔ coupling: the same dissipated power), because the DIP hinge's own
# inertia is too small for an explicit damper at this step.
DAMPING_RATIO = 1.0
# Damping is rounded to this many significant digits, so that the written text does not hang on
# the last bits of a compile.
DAMPING_DIGITS = 4
# Hume et al.'s functional posture (rimcad.mechanics.nitinol.FUNCTIONAL_ANGLE_DEG), the
# "functional" keyframe: the pose the paper's bend radii are taken at.
FUNCTIONAL_KEY_JOINTS = ("mcp", "pip")

# Colours (RGBA): display only.
PART_RGBA = (0.92, 0.90, 0.85, 1.0)
COLLISION_RGBA = (0.55, 0.65, 0.85, 0.4)
TENDON_RGBA = {"flexion": (0.85, 0.25, 0.2, 1.0), "lumbrical": (0.2, 0.45, 0.85, 1.0)}
SITE_RGBA = (0.95, 0.75, 0.1, 1.0)


# -- numbers --------------------------------------------------------------------------------

def _m(values_mm) -> np.ndarray:
    """mm → m: the one place rimcad.sim converts lengths."""
    return np.asarray(values_mm, dtype=float) * M_PER_MM


def _fmt(x: float) -> str:
    """Deterministic, compact text for a number: 9 significant digits, no negative zero."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"non-finite number {x} in the model")
    text = f"{x:.9g}"
    return "0" if text in ("-0", "0") else text


def _vec(values) -> str:
    return " ".join(_fmt(v) for v in np.ravel(values))


def _quat(transform: np.ndarray) -> np.ndarray:
    """Rotation part of a 4×4 as a unit quaternion (w, x, y, z), w ≥ 0."""
    r = transform[:3, :3]
    w = math.sqrt(max(0.0, 1.0 + r[0, 0] + r[1, 1] + r[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1.0 + r[0, 0] - r[1, 1] - r[2, 2])) / 2, r[2, 1] - r[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1.0 - r[0, 0] + r[1, 1] - r[2, 2])) / 2, r[0, 2] - r[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1.0 - r[0, 0] - r[1, 1] + r[2, 2])) / 2, r[1, 0] - r[0, 1])
    q = np.array([w, x, y, z])
    return q / np.linalg.norm(q)


def _place(el: ET.Element, transform: np.ndarray) -> None:
    """pos (m) and, unless it is the identity, quat of a 4×4 in mm."""
    el.set("pos", _vec(_m(transform[:3, 3])))
    if np.abs(transform[:3, :3] - np.eye(3)).max() > 1e-12:
        el.set("quat", _vec(_quat(transform)))


def _sub(parent: ET.Element, tag: str, **attrs) -> ET.Element:
    el = ET.SubElement(parent, tag)
    for k, v in attrs.items():
        el.set(k.rstrip("_"), v if isinstance(v, str) else _vec(v))
    return el


# -- reading a build folder -----------------------------------------------------------------

@dataclass(frozen=True)
class BuildFolder:
    folder: Path
    manifest: dict
    spec: HandSpec
    skeleton: Skeleton
    stl: dict[str, Path]  # part name → absolute STL path

    @property
    def sim_dir(self) -> Path:
        return self.folder / SIM_DIR


def read_build(build_dir: Path) -> BuildFolder:
    """The manifest, parameters, skeleton and STL paths of a build; InputError if incomplete."""
    folder = Path(build_dir)
    path = folder / "manifest.json"
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
        params = folder / manifest["params_file"]
        parts = {a["name"]: a for a in manifest["artifacts"] if a.get("kind") == "part"}
    except FileNotFoundError:
        raise InputError("not a build folder: no manifest.json", file=str(folder),
                         allowed="a folder written by rimcad build, e.g. out/rim_hand") from None
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"unreadable manifest ({exc})", file=str(path),
                         allowed="a manifest written by rimcad build") from None
    spec = load_hand(params)
    if spec.sha256() != manifest.get("params_sha256"):
        raise InputError("the parameters do not match the manifest's params_sha256", file=str(params),
                         allowed="the params.resolved.yaml written with this manifest (rebuild the hand)")
    skeleton = build_skeleton(spec)
    stl = {}
    for part in modelled_parts(skeleton):
        entry = parts.get(part.name)
        rel = (entry or {}).get("files", {}).get("stl")
        if not rel or not (folder / rel).is_file():
            raise InputError(f"part {part.name} has no STL file", file=str(path),
                             allowed="a complete build: run rimcad build again")
        stl[part.name] = (folder / rel).resolve()
    dirs = {p.parent for p in stl.values()}
    if len(dirs) != 1:
        raise InputError("the part STL files are in more than one folder", file=str(path),
                         allowed="one parts/ folder, as rimcad build writes it")
    return BuildFolder(folder, manifest, spec, skeleton, stl)


def modelled_parts(skeleton: Skeleton) -> list:
    """The parts this model places: the carpal block (if the skeleton has one) and the four
    finger rays. The thumb is not modelled yet; its parts, if built, are left out."""
    carpal = getattr(skeleton, "carpal", None)
    rays = [f.parts[s] for f in skeleton.fingers.values() for s in SEGMENTS]
    return ([carpal] if carpal is not None else []) + rays


# -- the hand -------------------------------------------------------------------------------

def _relative_pose(finger: FingerSkeleton, segment: str) -> np.ndarray:
    """A part's neutral pose in its parent body's frame (the metacarpal's: in the palm's)."""
    poses = finger.part_poses(0.0, 0.0)
    if segment == "metacarpal":
        return finger.base @ poses["metacarpal"]
    parent = SEGMENTS[SEGMENTS.index(segment) - 1]
    return np.linalg.inv(poses[parent]) @ poses[segment]


def tip_in_distal_mm(finger: FingerSkeleton) -> np.ndarray:
    """The chain's fingertip point in the distal part's frame (fixed in that part)."""
    return apply(np.linalg.inv(finger.part_poses(0.0, 0.0)["distal"]), finger.tip(0.0, 0.0))


def tendon_points(finger: FingerSkeleton, tendon: str) -> list[tuple[str, np.ndarray]]:
    """(segment, point mm in the part frame) along a tendon, metacarpal base to knot.

    The tendon ends at the knot (the last point of the anchor channel, on the part's surface),
    not where the channel turns toward it: both lie in the anchoring part, so the model's
    dynamics and moment arms are the same either way, and ending at the knot makes the
    tendon's length the length of line actually threaded through the channels.
    """
    out = []
    for segment, feature in TENDON_ROUTES[tendon]:
        for p in finger.parts[segment].feature(feature).array():
            out.append((segment, p))
    return out


@dataclass(frozen=True)
class HandModel:
    """The written XML texts and what the checks need to know about them."""

    hand_xml: str
    scene_xml: str
    hinges: dict[tuple[str, str], scheme.RollingHinges]
    returns: dict[str, nitinol.JointReturn]


def _defaults(root: ET.Element, spec: HandSpec, returns: dict[str, nitinol.JointReturn]) -> None:
    density_kg_m3 = spec.print_material.density_g_cm3 * 1000.0
    force = spec.actuator.max_tendon_force_n
    d = _sub(root, "default")
    top = _sub(d, "default", class_="rim_hand")
    _sub(top, "mesh", scale=(M_PER_MM,) * 3, inertia="exact")  # STL in mm; exact: parts are watertight
    _sub(top, "joint", axis="0 0 1")
    _sub(top, "equality", solref=CONSTRAINT_SOLREF, solimp=CONSTRAINT_SOLIMP)
    _sub(top, "site", size=_m([spec.tendon.diameter_mm / 2]), rgba=SITE_RGBA, group="4")
    _sub(top, "tendon", width=_m([spec.tendon.diameter_mm / 2]))
    # ctrl = tendon tension in N, 0 to stall; force = −ctrl, i.e. it only ever shortens the tendon.
    _sub(top, "general", ctrlrange=(0.0, force), forcerange=(-force, 0.0), gainprm="-1", biastype="none")
    vis = _sub(top, "default", class_="visual")
    _sub(vis, "geom", type="mesh", contype="0", conaffinity="0", group="2", density="0", rgba=PART_RGBA)
    col = _sub(top, "default", class_="collision")
    _sub(col, "geom", type="mesh", group="3", density=_fmt(density_kg_m3), rgba=COLLISION_RGBA)
    roll = _sub(top, "default", class_="rolling")
    # The helper hinges: free in themselves, held at ±θ/2 by their equalities.
    _sub(roll, "joint", type="hinge", limited="false")
    for j in JOINTS:
        r = returns[j]
        cls = _sub(top, "default", class_=j)
        lo, hi = spec.joints[j].rom_deg
        _sub(cls, "joint", type="hinge", range=np.radians([lo, hi]), stiffness=_fmt(r.stiffness_nm_per_rad),
             springref="0", solreflimit=CONSTRAINT_SOLREF, solimplimit=CONSTRAINT_SOLIMP)


def _assets(root: ET.Element, build: BuildFolder) -> None:
    asset = _sub(root, "asset")
    for part in modelled_parts(build.skeleton):
        _sub(asset, "mesh", name=part.name, class_="rim_hand", file=build.stl[part.name].name)


def _finger_bodies(palm: ET.Element, spec: HandSpec, finger: FingerSkeleton,
                   hinges: dict[tuple[str, str], scheme.RollingHinges], qpos: list[tuple[str, object]],
                   damping: dict[str, float]) -> None:
    side = spec.side
    base = _sub(palm, "site", name=f"{scheme.prefix(side)}_{finger.name}_base")
    _place(base, finger.base)  # DH frame 0: x distal, y palmar, z = x × y
    sites = {seg: [] for seg in SEGMENTS}
    for t in TENDONS:
        for i, (seg, p) in enumerate(tendon_points(finger, t)):
            sites[seg].append((f"{scheme.tendon_name(side, finger.name, t)}_{i}", p))
    parent = palm
    joint_of = {b: j for j, (_, b) in JOINT_SEGMENTS.items()}
    for seg in SEGMENTS:
        body = _sub(parent, "body", name=scheme.body_name(side, finger.name, seg))
        _place(body, _relative_pose(finger, seg))
        if seg in joint_of:
            j = joint_of[seg]
            anchors = hinges[(finger.name, j)].anchors_mm
            # Order matters: MuJoCo applies a body's joints in turn (scheme.py).
            for helper, _ in scheme.HELPERS:
                name = scheme.helper_name(side, finger.name, j, helper)
                _sub(body, "joint", name=name, class_="rolling", pos=_m(anchors[helper]))
                qpos.append((name, (j, helper)))
            name = scheme.joint_name(side, finger.name, j)
            _sub(body, "joint", name=name, class_=j, pos=_m(anchors["named"]), damping=_fmt(damping.get(name, 0.0)))
            qpos.append((name, (j, None)))
        part = finger.parts[seg]
        _sub(body, "geom", name=f"{body.get('name')}_visual", class_="visual", mesh=part.name)
        _sub(body, "geom", name=f"{body.get('name')}_collision", class_="collision", mesh=part.name)
        for name, p in sites[seg]:
            _sub(body, "site", name=name, pos=_m(p))
        if seg == "distal":
            _sub(body, "site", name=f"{scheme.prefix(side)}_{finger.name}_tip", pos=_m(tip_in_distal_mm(finger)))
        parent = body


def _key_qpos(qpos_order, finger_angles: dict[str, dict[str, float]], fingers) -> str:
    """Every qpos entry of a keyframe, helpers consistent with their named joints."""
    values = []
    for name, (j, helper) in qpos_order:
        finger = name.split("_")[1]
        mcp, pip = finger_angles[finger]["mcp"], finger_angles[finger]["pip"]
        theta = {"mcp": mcp, "pip": pip, "dip": fingers[finger].dip_per_pip * pip}[j]
        values.append(theta if helper is None else scheme.helper_angles_rad(theta)[helper])
    return _vec(values)


def hand_model(build: BuildFolder) -> HandModel:
    """The hand and scene XML texts of a build folder (nothing is written).

    Two passes: the hand is compiled once undamped to find each joint's effective inertia, then
    written with the damping that makes it critically damped (:data:`DAMPING_RATIO`).
    """
    parts_dir = next(iter(build.stl.values())).parent
    undamped = _hand_model(build, {}, meshdir=parts_dir)
    model = compile_text(undamped.hand_xml)
    damping = {}
    for finger in build.skeleton.fingers.values():
        for j in ("mcp", "pip"):
            name = scheme.joint_name(build.spec.side, finger.name, j)
            k, inertia = effective_joint(model, build.spec.side, finger, j)
            damping[name] = float(f"{2 * DAMPING_RATIO * math.sqrt(k * inertia):.{DAMPING_DIGITS}g}")
    return _hand_model(build, damping)


def compile_text(hand_xml: str):
    """Compile a hand's XML text whose meshdir is absolute (imports MuJoCo)."""
    import mujoco

    return mujoco.MjModel.from_xml_string(hand_xml)


def full_mass_matrix(model, data) -> np.ndarray:
    """The dense nv × nv inertia matrix (mj_fullM changed its signature in MuJoCo 3.9)."""
    import mujoco

    mass = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, mass)
    except TypeError:
        mujoco.mj_fullM(model, mass, data.qM)
    return mass


def joint_direction(model, side: str, finger: FingerSkeleton, joint: str) -> np.ndarray:
    """dq/dθ for a named joint: the joint, its helpers, and for the PIP the DIP that follows."""
    u = np.zeros(model.nv)
    follows = {joint: 1.0}
    if joint == "pip":
        follows["dip"] = finger.dip_per_pip
    for j, rate in follows.items():
        u[model.joint(scheme.joint_name(side, finger.name, j)).dofadr[0]] += rate
        for helper, ratio in scheme.HELPERS:
            u[model.joint(scheme.helper_name(side, finger.name, j, helper)).dofadr[0]] += ratio * rate
    return u


def effective_joint(model, side: str, finger: FingerSkeleton, joint: str) -> tuple[float, float]:
    """(stiffness N·m/rad, inertia kg·m²) of a named joint's coordinate in the neutral pose,
    the DIP's spring included for the PIP (the DIP follows it at ``dip_per_pip``)."""
    import mujoco

    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    mass = full_mass_matrix(model, data)
    u = joint_direction(model, side, finger, joint)
    k = sum(model.jnt_stiffness[model.dof_jntid[i]] * u[i] ** 2 for i in np.nonzero(u)[0])
    return float(k), float(u @ mass @ u)


def _hand_model(build: BuildFolder, damping: dict[str, float], meshdir: Path | None = None) -> HandModel:
    """The XML texts; ``meshdir`` absolute for an in-memory compile, else relative to sim/."""
    spec, skeleton = build.spec, build.skeleton
    side = spec.side
    returns = {j: nitinol.joint_return(spec, j) for j in JOINTS}
    hinges = {(f.name, j): scheme.rolling_hinges(f, j) for f in skeleton.fingers.values() for j in JOINTS}
    root = ET.Element("mujoco", model=f"{spec.name} ({side})")
    root.append(ET.Comment(
        f" Generated by rimcad.sim from {spec.name}, params sha256 {spec.sha256()[:16]}; do not edit, rebuild. "
        "SI units; meshes in mm, scaled. Rolling joints: the named hinge and two helper hinges at +-1/2 "
        "(rimcad/sim/scheme.py); damping critical (rimcad/sim/mjcf.py). Nitinol return stiffness (N m/rad): "
        + ", ".join(f"{j} {returns[j].stiffness_nm_per_rad:.4g}" for j in JOINTS) + " "))
    sim_dir = build.sim_dir.resolve()
    parts_dir = next(iter(build.stl.values())).parent
    _sub(root, "compiler", angle="radian", autolimits="true",
         meshdir=str(meshdir) if meshdir is not None else Path(os.path.relpath(parts_dir, sim_dir)).as_posix())
    option = _sub(root, "option", timestep=_fmt(TIMESTEP_S), integrator=INTEGRATOR)
    _sub(option, "flag", eulerdamp="disable")
    _defaults(root, spec, returns)
    _assets(root, build)
    world = _sub(root, "worldbody")
    # No CMC joints yet: a fixed root at the hand frame carries the carpal block and the metacarpals.
    palm = _sub(world, "body", name=scheme.palm_name(side), childclass="rim_hand")
    carpal = getattr(skeleton, "carpal", None)
    if carpal is not None:  # the carpal block is laid out in the hand frame: the palm's own frame
        for cls in ("visual", "collision"):
            _sub(palm, "geom", name=f"{palm.get('name')}_{carpal.name}_{cls}", class_=cls, mesh=carpal.name)
    qpos_order: list = []
    for finger in skeleton.fingers.values():
        _finger_bodies(palm, spec, finger, hinges, qpos_order, damping)

    contact = _sub(root, "contact")
    for finger in skeleton.fingers.values():
        for a, b in JOINT_SEGMENTS.values():
            # Rolling neighbours touch by design; A is B's parent, so MuJoCo's parent filter already
            # drops the pair: the exclude states it and survives a model that disables that filter.
            _sub(contact, "exclude", body1=scheme.body_name(side, finger.name, a),
                 body2=scheme.body_name(side, finger.name, b))

    eq = _sub(root, "equality")
    for finger in skeleton.fingers.values():
        for j in JOINTS:
            for helper, ratio in scheme.HELPERS:
                name = scheme.helper_name(side, finger.name, j, helper)
                _sub(eq, "joint", name=name, class_="rim_hand", joint1=name,
                     joint2=scheme.joint_name(side, finger.name, j), polycoef=(0.0, ratio, 0.0, 0.0, 0.0))
        _sub(eq, "joint", name=f"{scheme.joint_name(side, finger.name, 'dip')}_coupling", class_="rim_hand",
             joint1=scheme.joint_name(side, finger.name, "dip"), joint2=scheme.joint_name(side, finger.name, "pip"),
             polycoef=(0.0, finger.dip_per_pip, 0.0, 0.0, 0.0))

    tendon = _sub(root, "tendon")
    actuator = _sub(root, "actuator")
    for finger in skeleton.fingers.values():
        for t in TENDONS:
            name = scheme.tendon_name(side, finger.name, t)
            sp = _sub(tendon, "spatial", name=name, class_="rim_hand", rgba=TENDON_RGBA[t])
            for i in range(len(tendon_points(finger, t))):
                _sub(sp, "site", site=f"{name}_{i}")
            _sub(actuator, "general", name=name, class_="rim_hand", tendon=name)

    key = _sub(root, "keyframe")
    zero = {f: {"mcp": 0.0, "pip": 0.0} for f in skeleton.fingers}
    functional = {f: {j: math.radians(nitinol.FUNCTIONAL_ANGLE_DEG[j]) for j in FUNCTIONAL_KEY_JOINTS}
                  for f in skeleton.fingers}
    _sub(key, "key", name="neutral", qpos=_key_qpos(qpos_order, zero, skeleton.fingers))
    # A pose, not an equilibrium: with ctrl 0 the Nitinol returns it to neutral.
    _sub(key, "key", name="functional", qpos=_key_qpos(qpos_order, functional, skeleton.fingers))

    ET.indent(root, space="  ")
    hand_xml = ET.tostring(root, encoding="unicode") + "\n"
    return HandModel(hand_xml, _scene(spec, skeleton), hinges, returns)


def _scene(spec: HandSpec, skeleton: Skeleton) -> str:
    """A scene that includes the hand and adds a floor, a light and a view framing the hand."""
    # Extent of the hand: every finger's DH base and its fingertip in the neutral pose.
    pts = np.vstack([np.vstack([f.base[:3, 3], f.in_hand(f.tip(0.0, 0.0))]) for f in skeleton.fingers.values()])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    reach = max(float(np.linalg.norm(f.in_hand(f.tip(0.0, 0.0)) - f.base[:3, 3])) for f in skeleton.fingers.values())
    root = ET.Element("mujoco", model=f"{spec.name} scene")
    root.append(ET.Comment(" Generated by rimcad.sim; the hand frame is the world frame: x distal, y palmar, "
                           "z toward the thumb (up), so gravity acts almost along the flexion axes (the rays' "
                           "splay and roll tilt them a few degrees). "))
    _sub(root, "include", file=HAND_FILE)
    _sub(root, "statistic", center=_m(centre), extent=_fmt(float(_m(np.linalg.norm(hi - lo)))))
    vis = _sub(root, "visual")
    _sub(vis, "headlight", diffuse="0.6 0.6 0.6", ambient="0.3 0.3 0.3", specular="0 0 0")
    _sub(vis, "global", azimuth="120", elevation="-25")
    asset = _sub(root, "asset")
    _sub(asset, "texture", type="skybox", builtin="gradient", rgb1="0.3 0.5 0.7", rgb2="0 0 0", width="512",
         height="3072")
    _sub(asset, "texture", type="2d", name="groundplane", builtin="checker", mark="edge", rgb1="0.2 0.3 0.4",
         rgb2="0.1 0.2 0.3", markrgb="0.8 0.8 0.8", width="300", height="300")
    _sub(asset, "material", name="groundplane", texture="groundplane", texuniform="true", texrepeat="5 5",
         reflectance="0.2")
    world = _sub(root, "worldbody")
    # Design choice: the floor one finger's reach (DH base to tip) below the hand's lowest base,
    # so no pose of the fixed hand reaches it; the light as far above.
    floor_z = float(lo[2]) - reach
    _sub(world, "light", pos=_m([centre[0], centre[1], float(hi[2]) + reach]), dir="0 0 -1", directional="true")
    _sub(world, "geom", name="floor", pos=_m([0.0, 0.0, floor_z]), size="0 0 0.05", type="plane",
         material="groundplane")
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def write_sim(build_dir: Path) -> dict[str, Path]:
    """Write ``sim/rim_hand.xml`` and ``sim/scene.xml`` into a build folder.

    Args:
        build_dir: a folder written by ``rimcad build`` (``out/<hand>/``).

    Returns:
        ``{"hand": path, "scene": path}``.

    Raises:
        InputError: not a complete build folder, or its parameters do not match its manifest.
    """
    build = read_build(Path(build_dir))
    model = hand_model(build)
    paths = {"hand": build.sim_dir / HAND_FILE, "scene": build.sim_dir / SCENE_FILE}
    write_text(paths["hand"], model.hand_xml)
    write_text(paths["scene"], model.scene_xml)
    return paths
