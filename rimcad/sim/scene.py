"""The scene: the hand, a floor, a light, the paper's test objects, and the keyframes.

``scene_spec(build, hand_xml)`` parses the scene with the hand's text once into a
``mujoco.MjSpec``; ``scene(build, mjspec, undamped)`` places the can on it, compiles it and returns
the text of ``sim/scene.xml`` and its keyframes' qpos. The scene only includes the hand file and
adds to it (Menagerie style); the keyframes live here, not in the hand file, because their qpos
holds the free objects too.

- **Objects** (free bodies, the paper's test objects in proportion to the hand's length,
  ``build.objects``, rimcad.sim.objects): the 64 mm × 80 mm can (on the paper's hand)
  lies in the palm at the grasp position, across the fingers, 0.5 mm above the hand's surfaces
  (:data:`REST_GAP_MM`), so nothing touches in the neutral pose and it settles onto the palm when
  the simulation starts; the 65 mm × 120 mm cylinder and the 70 mm ball stand on the floor behind
  the wrist, out of reach of the fixed hand (and the can with them in the keyframes that do not
  hold it).
- **Keyframes**, each with the tendon tensions (``ctrl``) that hold it: ``neutral`` (every
  joint 0, the wires straight); ``functional`` (Hume et al.'s functional MCP and PIP angles on
  every finger, the pose Tables 3–4's bend radii belong to); ``pinch`` (the thumb's and the
  index's pads meeting, solved on the skeleton's own chains, :func:`pinch_pose`); these three are
  the poses nearest those aims that the tendons hold in balance against the springs and gravity,
  solved with their tensions by rimcad.sim.hold (the thumb under gravity cannot stay at 0 with
  tendons that only pull, and the flexion tendon that holds a PIP at 60° flexes its MCP past
  61°), then settled for :data:`SETTLE_S` on the simulation (the pinch's pads then rest on each
  other's skin). ``power_grip``: the can held, the state at the end of the power-grip simulation
  of :mod:`rimcad.sim.grip` (run when the model is written) at the grip's tensions, settled the
  same way. Every object stands parked except the can in power_grip. Every helper and every DIP
  is set from its named joint through the model's own equalities.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from rimcad.folder import HAND_FILE
from rimcad.mechanics import nitinol
from rimcad.sim import scheme
from rimcad.sim.objects import CAN, OBJECT_FRICTION
from rimcad.sim.skin import PAD_CONTACT_BIT
from rimcad.sim.xml import as_written, fmt, parse_scene, quat, sub, text, vec
from rimcad.skeleton.frames import apply, rot_x
from rimcad.units import metres, millimetres

# Design choice: the hand is mounted palm-up, its frame turned +90° about its x (distal) axis so
# the palmar axis y is world z (up): the posture of the power-grip check (issue 5), and the
# fingers flex upward against gravity. MuJoCo's free camera keeps z up, so the scene views well.
MOUNT = rot_x(math.pi / 2)
# Design choice: the can starts this far above the hand's nearest surface (no contact at neutral).
REST_GAP_MM = 0.5
_REST_ITERATIONS = 50
_HIGH_MM = 300.0  # where the can starts, well clear of the hand: any height above every part will do
_REST_TOLERANCE_MM = 0.01
# Design choice: the can's axis lies across the fingers (along the hand's z), over the distal
# part of the metacarpals (0.8 of the way from the DH frame 0 to the MCP), as a can lies across
# a human palm's distal crease in a power grip (section 4.4: "a simple power grip"): there the
# proximal phalanges, flexed, lie along its side and the middle and distal ones wrap over it.
# Measured with the skins on: at mid-metacarpal (0.5) the fingertips only press on its top and
# the fingers-down hold (rimcad.sim.grip) loses it.
CAN_ALONG_METACARPAL = 0.8
# Design choice: parked objects stand this far apart, and this far behind the wrist (out of the
# pictures of the hand, rimcad.sim.render).
PARK_GAP_MM = 150.0
# Design choice: the pinch solution keeps the joints near neutral (a small weight on each angle),
# so of the poses where the pads meet it takes the least flexed (the keyframe's solve, nearest
# that pose, the same weight).
PINCH_REGULARISATION = 1e-3
# The solver stops after this many evaluations (the pads then meet to micrometres; the least
# flexed pose lies along a flat valley it would follow for thousands more), so the pose is the
# same on every run.
PINCH_EVALUATIONS = 100
KEYS = ("neutral", "functional", "pinch", "power_grip")
# Keyframe values are rounded to this many decimals (rad, m, N): the text must not hang on the
# last bits of a simulation.
KEY_DECIMALS = 6
# Each solved key is settled on the real simulation for this long under its tensions before it
# is written (rimcad.sim.hold.settle): the contacts the static balance leaves out (the objects on
# the floor, a finger resting on its neighbour, the can in the grip) come to rest. Numerical
# setting: the slowest joint mode decays in about 0.15 s (rimcad.sim.checks.HOLD_SECONDS).
SETTLE_S = 1.0


def _world(points_mm) -> np.ndarray:
    """Hand-frame points (mm) in the world (mm): the hand's mount."""
    return apply(MOUNT, points_mm)


def _hand_points(skeleton) -> np.ndarray:
    """Every ray's DH base and fingertip in the neutral pose, in the hand frame (mm)."""
    rays = [*skeleton.fingers.values(), skeleton.thumb]
    return np.vstack([np.vstack([r.base[:3, 3], r.in_hand(r.tip())]) for r in rays])


def can_pose_hand(skeleton) -> tuple[np.ndarray, np.ndarray]:
    """The can's centre (hand frame, mm, y still to be set by resting it) and its axis."""
    fingers = list(skeleton.fingers.values())
    # Along x: the middle of the metacarpals (from DH frame 0 to the MCP rolling centres).
    mcp_x = np.mean([f.in_hand([f.part_poses()["metacarpal"][0, 3] + f.parts["metacarpal"].length_mm, 0, 0])[0]
                     for f in fingers])
    base_x = np.mean([f.base[0, 3] for f in fingers])
    x = base_x + CAN_ALONG_METACARPAL * (mcp_x - base_x)
    # Across: centred on the four fingers' bases.
    z = float(np.mean([f.base[2, 3] for f in fingers]))
    return np.array([x, 0.0, z]), np.array([0.0, 0.0, 1.0])


def _objects_xml(world: ET.Element, objects, placements: dict[str, np.ndarray]) -> None:
    bits = str(1 | PAD_CONTACT_BIT)  # the hand, the floor and the palm pad (rimcad.sim.skin)
    for o in objects:
        pos, quat = placements[o.name][:3], placements[o.name][3:]
        body = sub(world, "body", name=o.name, pos=vec(pos), quat=vec(quat))
        sub(body, "freejoint", name=f"{o.name}_free")
        if o.height_mm is None:
            sub(body, "geom", name=o.name, type="sphere", size=metres([o.diameter_mm / 2]), mass=fmt(o.mass_kg),
                 contype=bits, conaffinity=bits,
                 friction=vec((OBJECT_FRICTION, 0.005, 0.0001)), rgba="0.85 0.45 0.2 1")
        else:
            sub(body, "geom", name=o.name, type="cylinder", size=metres([o.diameter_mm / 2, o.height_mm / 2]),
                 contype=bits, conaffinity=bits,
                 mass=fmt(o.mass_kg), friction=vec((OBJECT_FRICTION, 0.005, 0.0001)), rgba="0.7 0.72 0.75 1")


@dataclass(frozen=True)
class Key:
    """A keyframe: its state and the tendon tensions (N) that hold it."""

    qpos: np.ndarray
    ctrl: np.ndarray
    solved: object = None  # the static solve it came from (rimcad.sim.hold.Hold), if any


def _scene_xml(spec, skeleton, objects, placements, keys: dict[str, Key] | None, floor_z_m: float) -> str:
    pts = _world(_hand_points(skeleton))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    root = ET.Element("mujoco", model=f"{spec.name} scene")
    root.append(ET.Comment(" Generated by rimcad.sim: the hand, mounted palm-up (its palmar axis is world z), "
                           "a floor, a light, the paper's test objects and the keyframes. "))
    sub(root, "include", file=HAND_FILE)
    sub(root, "statistic", center=metres(centre), extent=fmt(float(metres(np.linalg.norm(hi - lo)))))
    vis = sub(root, "visual")
    sub(vis, "headlight", diffuse="0.6 0.6 0.6", ambient="0.3 0.3 0.3", specular="0 0 0")
    # Renders up to 1280 × 960 (rimcad.sim.render); the default offscreen buffer is 640 × 480.
    sub(vis, "global", azimuth="150", elevation="-30", offwidth="1280", offheight="960")
    asset = sub(root, "asset")
    sub(asset, "texture", type="skybox", builtin="gradient", rgb1="0.3 0.5 0.7", rgb2="0 0 0", width="512",
         height="3072")
    sub(asset, "texture", type="2d", name="groundplane", builtin="checker", mark="edge", rgb1="0.2 0.3 0.4",
         rgb2="0.1 0.2 0.3", markrgb="0.8 0.8 0.8", width="300", height="300")
    sub(asset, "material", name="groundplane", texture="groundplane", texuniform="true", texrepeat="5 5",
         reflectance="0.2")
    world = sub(root, "worldbody")
    sub(world, "light", pos=vec([*metres(centre[:2]), 1.0]), dir="0 0 -1", directional="true")
    sub(world, "geom", name="floor", pos=vec([0.0, 0.0, floor_z_m]), size="0 0 0.05", type="plane",
         material="groundplane")
    _objects_xml(world, objects, placements)
    if keys:
        key = sub(root, "keyframe")
        for name in KEYS:
            sub(key, "key", name=name, qpos=vec(np.round(keys[name].qpos, KEY_DECIMALS)),
                 ctrl=vec(np.round(keys[name].ctrl, KEY_DECIMALS)))
    return text(root)


def _placements(skeleton, objects, can_y_mm: float, floor_z_mm: float) -> dict[str, np.ndarray]:
    """pos (m) and quat of each object in the world: the can in the palm, the others parked."""
    parked = _parked(skeleton, objects, floor_z_mm)
    centre, _ = can_pose_hand(skeleton)
    centre = centre + np.array([0.0, can_y_mm, 0.0])
    # The can's axis is its geom's z; across the fingers it is the hand's z, i.e. the mount's turn.
    return {**parked, CAN: np.concatenate([metres(_world(centre)), quat(MOUNT)])}


def _parked(skeleton, objects, floor_z_mm: float) -> dict[str, np.ndarray]:
    """Every object standing on the floor behind the wrist (proximal of the carpal block), in a
    row across, :data:`PARK_GAP_MM` apart and that far from the hand's rearmost part."""
    pts = _world(_hand_points(skeleton))
    rear = min(float(pts[:, 0].min()), -skeleton.spec.palm.carpal_depth_mm)  # the carpal block's wrist face
    widest = max(o.diameter_mm for o in objects)
    x = rear - PARK_GAP_MM - widest / 2
    y = float(pts[:, 1].mean()) - (sum(o.diameter_mm for o in objects) + PARK_GAP_MM * (len(objects) - 1)) / 2
    out = {}
    for o in objects:
        r = o.diameter_mm / 2
        half = r if o.height_mm is None else o.height_mm / 2
        out[o.name] = np.array([*metres([x, y + r, floor_z_mm + half]), 1.0, 0.0, 0.0, 0.0])
        y += 2 * r + PARK_GAP_MM
    return out


def _floor_z_mm(skeleton) -> float:
    """The floor one finger's reach (DH base to tip, the longest) below the hand's lowest point,
    so no pose of the fixed hand reaches it (design choice)."""
    pts = _world(_hand_points(skeleton))
    reach = max(float(np.linalg.norm(r.in_hand(r.tip()) - r.base[:3, 3]))
                for r in [*skeleton.fingers.values(), skeleton.thumb])
    return float(pts[:, 2].min()) - reach


def scene_spec(build, hand_xml: str):
    """The scene's ``MjSpec``, the hand's text (``hand_xml``, its meshdir the build's) included,
    the can held :data:`_HIGH_MM` above the hand frame's x–z plane, clear of every part: the
    scene :func:`scene` places the can in and finds the keyframes of."""
    skeleton = build.skeleton
    floor_z = _floor_z_mm(skeleton)
    text = _scene_xml(build.spec, skeleton, build.objects, _placements(skeleton, build.objects, _HIGH_MM, floor_z), None,
                      float(metres(floor_z)))
    return parse_scene(text, hand_xml, next(iter(build.stl.values())).parent)


def _rest_can(model, side: str) -> float:
    """The can's height above the hand frame's x–z plane (mm, along palmar y) at which it lies
    :data:`REST_GAP_MM` above the hand (:func:`rest_on_hand`), from a compile of
    :func:`scene_spec` (the can still high)."""
    import mujoco

    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return _HIGH_MM - rest_on_hand(model, data, CAN, side)


def rest_on_hand(model, data, body: str, side: str) -> float:
    """Lower a free body straight down (world −z, the palm-up hand's palmar axis reversed) until
    it lies :data:`REST_GAP_MM` above the nearest hand geom: by the least distance to any of
    them, again and again, never into a part. Moves ``data.qpos``; returns the drop in mm."""
    import mujoco

    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == model.body(body).id]
    adr = model.jnt_qposadr[model.body(body).jntadr[0]]
    hand = [g for g in range(model.ngeom) if model.geom_contype[g]
            and model.body(model.geom_bodyid[g]).name.startswith(scheme.prefix(side) + "_")]
    drop = 0.0
    for _ in range(_REST_ITERATIONS):
        mujoco.mj_kinematics(model, data)
        gap = min(mujoco.mj_geomDistance(model, data, o, g, 1.0, None) for o in geoms for g in hand)
        gap = float(millimetres(gap))
        if gap - REST_GAP_MM < _REST_TOLERANCE_MM:
            return drop
        drop += gap - REST_GAP_MM
        data.qpos[adr + 2] -= float(metres(gap - REST_GAP_MM))
    raise ValueError(f"the {body} did not come to rest above the palm in {_REST_ITERATIONS} steps")


def pinch_pad_mm(skeleton) -> float:
    """The distance between the thumb's and the index's fingertip points when their pads touch:
    half of each distal phalanx's height at its tip."""
    return (skeleton.spec.thumb.height_mm["tip"] + skeleton.spec.fingers["index"].height_mm["tip"]) / 2


def pinch_pose(skeleton) -> tuple[dict[str, float], float]:
    """Named joint angles (rad) where the thumb's and the index's pads meet, and the gap left
    between the pads (mm). The pads are the fingertip points of the two chains; they meet when
    those points are half of each distal phalanx's tip height apart, per finger. Solved by
    bounded least squares over the thumb's five joints and the index's MCP and PIP, within their
    ranges, nearest neutral (:data:`PINCH_REGULARISATION`)."""
    from scipy.optimize import least_squares

    side = skeleton.spec.side
    thumb, index = skeleton.thumb, skeleton.fingers["index"]
    pad = pinch_pad_mm(skeleton)
    limits = [thumb.cmc_limits_deg[a] for a, _ in scheme.CMC_AXES]
    lo = np.radians([-v for v in limits] + [thumb.rom_deg["mcp"][0], thumb.rom_deg["ip"][0],
                                            index.rom_deg["mcp"][0], index.rom_deg["pip"][0]])
    hi = np.radians(limits + [thumb.rom_deg["mcp"][1], thumb.rom_deg["ip"][1],
                              index.rom_deg["mcp"][1], index.rom_deg["pip"][1]])

    def gap(q):
        t = thumb.in_hand(thumb.tip(tuple(q[:3]), q[3], q[4]))
        i = index.in_hand(index.tip(q[5], q[6]))
        return float(np.linalg.norm(t - i)) - pad

    def residual(q):
        return np.concatenate([[gap(q)], PINCH_REGULARISATION * np.asarray(q)])

    x0 = (lo + hi) / 2
    sol = least_squares(residual, x0, bounds=(lo, hi), max_nfev=PINCH_EVALUATIONS)
    q = sol.x
    names = [scheme.thumb_cmc_name(side, a) for a, _ in scheme.CMC_AXES] + [
        scheme.joint_name(side, thumb.name, "mcp"), scheme.joint_name(side, thumb.name, "ip"),
        scheme.joint_name(side, "index", "mcp"), scheme.joint_name(side, "index", "pip")]
    return dict(zip(names, map(float, q))), gap(q)


def scene(build, mjspec, undamped) -> tuple[str, dict[str, Key]]:
    """The scene's text and its keyframes. ``mjspec`` is :func:`scene_spec`'s, the hand's
    damping set on it; ``undamped`` a compile of it before that, the can still high. The can is
    rested on the hand in ``undamped``, moved there on ``mjspec``, and ``mjspec`` compiled again
    to find the keyframes and to simulate the grip."""
    import mujoco

    from rimcad.sim import grip, hold, state

    spec, skeleton = build.spec, build.skeleton
    side = spec.side
    floor_z = _floor_z_mm(skeleton)
    placements = _placements(skeleton, build.objects, _rest_can(undamped, side), floor_z)
    mjspec.body(CAN).pos = as_written(placements[CAN][:3])  # the model the scene's text gives
    model = mjspec.compile()
    data = mujoco.MjData(model)
    # In the poses that do not hold it, the can stands parked with the others, out of the way:
    # laid in the palm of the hand at rest it rolls off (the palm is not flat; it went 119 mm,
    # onto the fingertips and beyond).
    adr = model.jnt_qposadr[model.body(CAN).jntadr[0]]
    aside = model.qpos0.copy()
    aside[adr:adr + 7] = _parked(skeleton, build.objects, floor_z)[CAN]
    rest = {model.joint(j).name: 0.0 for j in hold.named_joints(model)}  # the wires straight
    passive = {scheme.joint_name(side, f.name, "cmc") for f in skeleton.fingers.values() if f.cmc_rom_deg is not None}
    functional = {scheme.joint_name(side, f, j): math.radians(nitinol.FUNCTIONAL_ANGLE_DEG[j])
                  for f in skeleton.fingers for j in ("mcp", "pip")}
    tips = [model.site(f"{scheme.prefix(side)}_{r}_tip").id for r in (scheme.THUMB, "index")]
    pad = pinch_pad_mm(skeleton)

    def pads_apart_mm(m, d):
        return float(millimetres(np.linalg.norm(d.site_xpos[tips[0]] - d.site_xpos[tips[1]]))) - pad

    # (aim, its weight per rad, the pads' gap or nothing). The pinch: the pads meeting, nearest
    # the skeleton's pinch (pinch_pose), as that one is nearest neutral.
    aims = {"neutral": (rest, 1.0, None), "functional": ({**rest, **functional}, 1.0, None),
            "pinch": ({**rest, **pinch_pose(skeleton)[0]}, PINCH_REGULARISATION, pads_apart_mm)}
    keys = {}
    for name, (aim, weight, extra) in aims.items():
        # The rolling CMC 4 and 5 have no aim: nothing drives them but the tendons that cross
        # them (Table 7, "passively deformed"), so they go where the balance puts them.
        held = hold.hold_pose(model, aside, {n: v for n, v in aim.items() if n not in passive}, weight, extra)
        state.set_pose(model, data, held.named_rad, aside)
        keys[name] = Key(hold.settle(model, data.qpos, held.ctrl, SETTLE_S), held.ctrl, held)
    # The simulated grip, at the grip's own tensions (the paper's 200 mA on every grip tendon):
    # the can's weight is carried by contacts, a balance the static solve does not see, so the
    # pose is where the grip came to rest, settled again from rest on its equalities.
    ctrl = np.zeros(model.nu)
    ctrl[grip.grip_actuators(model, side)] = grip.grip_force_n(spec)
    gripped = grip.power_grip(model, spec, hold_gravity=None).qpos  # as the scene stands: palm-up
    keys["power_grip"] = Key(hold.settle(model, gripped, ctrl, SETTLE_S), ctrl, None)
    return _scene_xml(spec, skeleton, build.objects, placements, keys, float(metres(floor_z))), keys
