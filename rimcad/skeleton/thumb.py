"""The thumb ray: a 3-DOF ball-joint CMC (section 2.1.2, Fig. 2(c)), the thumb metacarpal,
and the proximal and distal phalanges on rolling MCP and IP joints.

The parts are laid out by the same feature makers as the fingers' (rolling ends with tongue and
groove, Nitinol bores and crimp pockets, palmar tendon exits, anchors); what differs is the
chain, the metacarpal's base (a shaft into a spherical bearing instead of a seat) and the
tendons: flexion (to the distal phalanx, MCP and IP), lumbrical (to the proximal phalanx, MCP),
and the three thenar tendons of Fig. 4 (opposition, adduction, abduction) on the metacarpal's
base, which turn the ball joint. All five leave the palm through the thenar guide, a flange of
the carpal block round the bearing's seat.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from rimcad.errors import InputError
from rimcad.params.schema import THUMB_JOINTS, HandSpec, ThumbSpec
from rimcad.skeleton.finger import _Layout
from rimcad.skeleton.frames import apply, rot_x, rot_y, rot_z, translate
from rimcad.skeleton.parts import ArcSlot, Feature, PartGeometry
from rimcad.skeleton.rolling import joint_transform
from rimcad.skeleton.rotation_stop import cone, design_stop

THUMB_SEGMENTS = ("metacarpal", "proximal", "distal")
# The thumb's rolling joints and the parts each joins (the chain, proximal first).
THUMB_JOINT_SEGMENTS = dict(zip(THUMB_JOINTS, zip(THUMB_SEGMENTS, THUMB_SEGMENTS[1:])))
# Design choices for the bearing's seat: the outer ring's pocket is this much larger in
# diameter (a light press fit in a print), the seat's side this much beyond the ring and its
# walls, and the room behind the bearing for the shaft's end this much wider than the bore, so
# the shaft clears it at the bearing's full tilt.
BEARING_POCKET_CLEARANCE_MM = 0.1
SEAT_MARGIN_MM = 2.0
SHAFT_END_CLEARANCE_MM = 2.0
# The thenar tendons (section 2.1.2, Fig. 4: opposition, adduction, abduction act on the CMC).
# Design choice: each is anchored on the metacarpal's base face and leaves the carpal block
# through the thenar guide, a flange round the bearing's seat whose front face is the seat's.
# Anchor and exit both lie behind the metacarpal's body, so the straight span between them
# cannot wrap round the metacarpal at any axial rotation; pulled from the guide, the base face's
# lever about the bearing's centre turns the metacarpal. Anchor angles in degrees in the
# thumb's base frame, from +y (the thumb's palmar side) toward +z (its radial, proximal side),
# each away from the flexion and lumbrical channels' palmar entries.
THENAR_ANCHORS_DEG = {"opposition": 110.0, "adduction": -110.0, "abduction": 160.0}
# Exits on the guide's front face, (y, z) in the thumb's base frame, mm, every one within the
# radius that keeps it behind the metacarpal's base face at the bearing's full tilt (tested), so
# no span wraps over the base's edge. Flexion and lumbrical: palmar of the seat, in their
# metacarpal channels' planes. Opposition: palmar and radial, as the opponens runs from the
# flexor retinaculum across the palm. Adduction: toward the index (the adductor's origin on the
# 3rd metacarpal), so it pulls the thumb toward the palm's plane; 1.5 mm palmar, which keeps
# the wall from the rotation stop's slot. Abduction: radial and proximal (the abductor's origin
# on the scaphoid and trapezium). Each exit's lever about the bearing's centre gives the moment
# its name says (tested).
GUIDE_EXITS_MM = {"flexion": (11.0, 0.0), "lumbrical": (11.0, 4.0), "opposition": (10.5, 7.0),
                  "adduction": (1.5, -10.5), "abduction": (-2.0, 10.5)}
# Design choice: the guide's least thickness along the thumb's axis; across it, the guide is
# only as large as its exits, the rotation stop's slot and the minimum wall round them need (the
# palm skin covers it), and it is as thick as the slot's depth and the wall behind it need.
GUIDE_LENGTH_MM = 6.0
# Design choice: the rotation stop's pin lies dorsally on the metacarpal, this far across
# (toward −z) from the middle of its dorsal face: clear of the abduction tendon's knot (at
# +1.3 mm), and turning the slot it swings in so that the slot's ends keep the wall from the
# adduction and abduction exits on either side (checked when the skeleton is laid out).
STOP_PIN_Z_MM = -1.5
THENAR_TENDONS = tuple(THENAR_ANCHORS_DEG)
# Design choice: the two crossed CMC 1 wires (section 2.2.2, Fig. 5(b)) pass each other with
# this gap where they cross.
CMC1_WIRE_GAP_MM = 0.1
CMC1_WIRES = ("cmc1_pos", "cmc1_neg")
# Every thumb tendon from its exit in the thenar guide (fixed in the palm) to its anchor.
THUMB_TENDON_ROUTES = {
    "flexion": [("guide", "flexion_exit"), ("metacarpal", "flexion"), ("proximal", "flexion"),
                ("distal", "flexion_anchor")],
    "lumbrical": [("guide", "lumbrical_exit"), ("metacarpal", "lumbrical"), ("proximal", "lumbrical_anchor")],
    **{t: [("guide", f"{t}_exit"), ("metacarpal", f"{t}_anchor")] for t in THENAR_TENDONS},
}


@dataclass(frozen=True)
class ThumbSkeleton:
    name: str
    base: np.ndarray  # the ball joint's centre and the thumb's neutral orientation, in the hand frame
    parts: dict[str, PartGeometry]
    radii_mm: dict[str, float]
    rom_deg: dict[str, tuple[float, float]]
    cmc_limits_deg: dict[str, float]  # ± per ball-joint rotation: flexion, abduction, rotation
    base_gap_mm: float
    body_mm: dict[str, float]
    seat: PartGeometry  # the bearing's seat in the carpal block
    seat_frame: np.ndarray
    guide: PartGeometry  # the thenar guide in the carpal block, every thumb tendon's exit
    guide_frame: np.ndarray  # in the hand frame
    cmc1_wires: dict[str, "CrossedWire"]  # the two crossed return wires of CMC 1
    # Where the axial-rotation stop lands, turning positive and negative: the least and the most
    # rotation (degrees) over the bearing's cone (see rimcad.skeleton.rotation_stop).
    rotation_stop_deg: tuple[tuple[float, float], tuple[float, float]]

    def part_poses(self, cmc_rad=(0.0, 0.0, 0.0), mcp_rad: float = 0.0, ip_rad: float = 0.0) -> dict[str, np.ndarray]:
        """Each part's frame in the thumb's base frame. ``cmc_rad`` = (flexion about z,
        abduction about y, axial rotation about x), turned about the bearing's centre."""
        meta = metacarpal_pose(cmc_rad, self.base_gap_mm)
        prox = meta @ translate(self.parts["metacarpal"].length_mm) @ joint_transform(self.radii_mm["mcp"], mcp_rad)
        dist = prox @ translate(self.body_mm["proximal"]) @ joint_transform(self.radii_mm["ip"], ip_rad)
        return {"metacarpal": meta, "proximal": prox, "distal": dist}

    def tip(self, cmc_rad=(0.0, 0.0, 0.0), mcp_rad: float = 0.0, ip_rad: float = 0.0) -> np.ndarray:
        return apply(self.part_poses(cmc_rad, mcp_rad, ip_rad)["distal"], [self.body_mm["distal"], 0.0, 0.0])

    def in_hand(self, points) -> np.ndarray:
        return apply(self.base, points)

    def tendon_waypoints(self, tendon: str, cmc_rad=(0.0, 0.0, 0.0), mcp_rad=0.0, ip_rad=0.0) -> np.ndarray:
        """The tendon's channel points in the thumb's base frame, from its exit in the guide
        (fixed in the palm) to its anchor."""
        poses = {**self.part_poses(cmc_rad, mcp_rad, ip_rad), "guide": np.linalg.inv(self.base) @ self.guide_frame}
        parts = {**self.parts, "guide": self.guide}
        return np.vstack([apply(poses[seg], parts[seg].feature(f).array()) for seg, f in THUMB_TENDON_ROUTES[tendon]])

    def cmc_moment_arms(self, tendon: str, cmc_rad=(0.0, 0.0, 0.0)) -> np.ndarray:
        """The tendon's moment arms about the ball joint's three axes (flexion, abduction,
        axial rotation, as :meth:`part_poses` turns them), mm: the torque per newton of tension
        where it leaves the guide for the metacarpal."""
        fl, ab, _ = cmc_rad
        pts = self.tendon_waypoints(tendon, cmc_rad)
        n = len(self.guide.feature(THUMB_TENDON_ROUTES[tendon][0][1]).points)
        exit_, anchor = pts[n - 1], pts[n]  # the bearing's centre is the base frame's origin
        moment = np.cross(anchor, (exit_ - anchor) / np.linalg.norm(exit_ - anchor))
        axes = [np.array([0.0, 0.0, 1.0]), rot_z(fl)[:3, 1], (rot_z(fl) @ rot_y(ab))[:3, 0]]
        return np.array([moment @ a for a in axes])

    def bearing_poses(self, directions: int = 8) -> list[tuple[float, float, float]]:
        """CMC poses (flexion, abduction, rotation) across what the bearing allows: straight and
        tilted to its limit in ``directions`` directions round its cone (flexion and abduction
        together: the bearing limits the shaft's tilt, not each angle apart), each at rotation 0
        and at both rotation limits."""
        tilt, rot = (math.radians(self.cmc_limits_deg[k]) for k in ("flexion", "rotation"))
        return [(fl, ab, ro) for fl, ab in cone(tilt, directions) for ro in (-rot, 0.0, rot)]

    def within_bearing(self, cmc_rad) -> bool:
        """Whether a CMC pose is one the bearing allows: its tilt (the shaft's angle off the
        bearing's axis, from flexion and abduction together) within the bearing's limit, and
        the axial rotation within its range."""
        fl, ab, ro = cmc_rad
        tilt = math.acos(min(1.0, math.cos(fl) * math.cos(ab)))
        return (tilt <= math.radians(self.cmc_limits_deg["flexion"]) + 1e-9
                and abs(ro) <= math.radians(self.cmc_limits_deg["rotation"]) + 1e-9)


def metacarpal_pose(cmc_rad, base_gap_mm: float) -> np.ndarray:
    """The thumb metacarpal's frame in the thumb's base frame: ``cmc_rad`` = (flexion about z,
    abduction about y, axial rotation about x), turned about the bearing's centre.

    ``cmc_rad`` may also be an (..., 3) array of poses, giving (..., 4, 4) frames: the
    rotation stop is designed by placing its pin at thousands of poses at once. The product
    is rot_z(fl) @ rot_y(ab) @ rot_x(ro) @ translate(base_gap_mm), written out."""
    q = np.asarray(cmc_rad, dtype=float)
    (cf, ca, cr), (sf, sa, sr) = np.cos(np.moveaxis(q, -1, 0)), np.sin(np.moveaxis(q, -1, 0))
    frame = np.zeros(q.shape[:-1] + (4, 4))
    frame[..., 0, :3] = np.stack([cf * ca, cf * sa * sr - sf * cr, cf * sa * cr + sf * sr], axis=-1)
    frame[..., 1, :3] = np.stack([sf * ca, sf * sa * sr + cf * cr, sf * sa * cr - cf * sr], axis=-1)
    frame[..., 2, :3] = np.stack([-sa, ca * sr, ca * cr], axis=-1)
    frame[..., :3, 3] = frame[..., :3, 0] * base_gap_mm
    frame[..., 3, 3] = 1.0
    return frame


@dataclass(frozen=True)
class CrossedWire:
    """One CMC 1 return wire in the thumb's base frame (bearing centre at the origin, neutral):
    straight along ``point + s·direction``, crimped at both ends so that it resists the axial
    rotation in torsion as well as the tilt in bending."""

    point: tuple[float, float, float]  # where it crosses the other wire
    direction: tuple[float, float, float]
    carpal_end: tuple[float, float, float]  # its crimp sleeve's centre in the seat
    metacarpal_end: tuple[float, float, float]

    def at(self, x: float) -> np.ndarray:
        """The wire's centre where it passes the plane at ``x`` along the thumb's axis."""
        p, d = np.asarray(self.point), np.asarray(self.direction)
        return p + (x - p[0]) / d[0] * d


def shaft_room(c) -> tuple[float, float]:
    """The room behind the bearing for the shaft's end as it tilts, from its back to the
    bearing's back face, along the thumb's axis from the bearing's centre (mm). Design choice:
    one bearing width deep."""
    return (-1.5 * c.bearing_width_mm, -0.5 * c.bearing_width_mm)


def crossed_wires(spec: HandSpec) -> dict[str, CrossedWire]:
    """The two crossed wires of CMC 1, through the shaft's tube.

    Why through the tube: outside the bearing (at least the pocket's radius, 7.6 mm, off the
    axis) ±55° of axial rotation would carry a wire's end 7 mm sideways, bending it to a radius
    of a few mm, far beyond the strain Tables 3–4 allow. Along the axis the rotation twists the
    wires instead, and the tilt bends them over their whole length. The two cross at the tube's
    middle, so each uses the tube's whole bore at both of its ends (the steepest crossing the
    tube allows), and their crimp pockets, where the two lines have drawn apart sideways enough
    for the minimum wall between them, sit in the metacarpal beyond the tube and in the seat
    behind the room for the shaft's end.
    """
    c, n, wall = spec.thumb.cmc, spec.nitinol, spec.min_wall_mm
    front = c.base_gap_mm + c.shaft_engagement_mm  # the tube's ends: in the metacarpal, ...
    back = -c.bearing_width_mm / 2  # ... and flush with the bearing's back face
    mid = (front + back) / 2
    half_gap = (n.diameter_mm + CMC1_WIRE_GAP_MM) / 2  # each wire's offset where they cross
    room = c.shaft_bore_mm / 2 - n.diameter_mm / 2 - n.bore_clearance_mm
    if room <= half_gap:
        raise InputError("the shaft's tube is too narrow for the two CMC 1 wires to pass each other",
                         file=spec.source, key="thumb.cmc.shaft_bore_mm", value=c.shaft_bore_mm,
                         allowed=f"> {2 * (half_gap + n.diameter_mm / 2 + n.bore_clearance_mm):.2f} mm")
    slope = math.sqrt(room**2 - half_gap**2) / (front - mid)
    pocket = n.crimp_sleeve_diameter_mm + 2 * n.crimp_clearance_mm
    length = n.crimp_sleeve_length_mm + 2 * n.crimp_clearance_mm
    apart = (pocket + wall) / 2 / slope  # side by side: both pockets' slots rise dorsally
    # The pockets' near ends: a wall (and the pocket's radius, as the wall check rounds a slot's
    # end) past the tube's end in the metacarpal and past the room for the shaft's end in the seat.
    m0 = max(front + wall + pocket / 2, mid + apart)
    c0 = min(shaft_room(c)[0] - wall - pocket / 2, mid - apart)
    wires = {}
    for name, sense in zip(CMC1_WIRES, (1.0, -1.0)):
        d = np.array([1.0, 0.0, sense * slope])
        d /= np.linalg.norm(d)
        w = CrossedWire((mid, sense * half_gap, 0.0), tuple(d), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        ends = {"carpal_end": tuple(w.at(c0 - length / 2)), "metacarpal_end": tuple(w.at(m0 + length / 2))}
        wires[name] = CrossedWire(w.point, w.direction, **ends)
    return wires


def build_thumb(spec: HandSpec) -> ThumbSkeleton:
    t = spec.thumb
    radii = {k: j.rolling_radius_mm for k, j in t.joints.items()}
    body = {"proximal": t.proximal_length_mm - radii["mcp"] - radii["ip"],
            "distal": t.distal_length_mm - radii["ip"]}
    layout = _ThumbLayout(spec, t, radii, body)
    parts = {seg: layout.part(seg) for seg in THUMB_SEGMENTS}
    c = t.cmc
    # The axis first (splay in the palm plane, then flexion out of it), then the roll about it.
    base = (translate(*c.centre_mm) @ rot_y(-math.radians(c.splay_deg)) @ rot_z(math.radians(c.flexion_deg))
            @ rot_x(math.radians(c.roll_deg)))
    return ThumbSkeleton(
        name="thumb", base=base, parts=parts, radii_mm=radii, rom_deg={k: j.rom_deg for k, j in t.joints.items()},
        cmc_limits_deg={"flexion": c.bearing_tilt_deg, "abduction": c.bearing_tilt_deg, "rotation": c.rom_deg},
        base_gap_mm=c.base_gap_mm, body_mm=body, seat=layout.seat(), seat_frame=base @ translate(-layout.seat_depth),
        guide=layout.guide(), guide_frame=base @ translate(c.bearing_width_mm / 2 - layout.guide_length),
        cmc1_wires=layout.wires, rotation_stop_deg=(layout.stop.engage_deg, layout.stop.engage_neg_deg))


@functools.lru_cache(maxsize=64)
def _rotation_stop(base_gap_mm: float, face_x_mm: float, half_height_mm: float, pocket_radius_mm: float,
                   wall_mm: float, tilt_deg: float, rom_deg: float):
    """The rotation stop for these dimensions, designed once: the design places its pin at
    thousands of poses (a quarter of a second), and it depends on nothing else, so the sizing,
    which lays out a hand many times over, and every hand whose thumb base is the stock
    shaft's share it (the result is immutable)."""
    return design_stop(lambda cmc: metacarpal_pose(cmc, base_gap_mm), base_gap_mm, face_x_mm, half_height_mm,
                       pocket_radius_mm, wall_mm, tilt_deg, rom_deg, STOP_PIN_Z_MM)


class _ThumbLayout(_Layout):
    """The finger layout's feature makers, on the thumb's three parts."""

    def __init__(self, spec: HandSpec, thumb: ThumbSpec, radii, body):
        self.spec, self.f, self.r, self.rr, self.body = spec, thumb, radii, {}, body
        self.ch = spec.tendon.channel_diameter_mm
        self.wall = spec.min_wall_mm
        self.rolling_cmc = False
        self.lengths = {"metacarpal": thumb.metacarpal_length_mm, "proximal": body["proximal"],
                        "distal": body["distal"]}
        self.stations = {"metacarpal": ("base", "mcp"), "proximal": ("mcp", "ip"), "distal": ("ip", "tip")}
        c = thumb.cmc
        self.wires = crossed_wires(spec)
        # Design choice: the seat reaches back one bearing diameter behind the bearing's centre,
        # or far enough to hold the CMC 1 wires' crimp pockets with the wall behind them.
        n = spec.nitinol
        pocket_end = min(w.carpal_end[0] for w in self.wires.values()) - (n.crimp_sleeve_length_mm / 2
                                                                          + n.crimp_clearance_mm)
        self.seat_depth = max(c.bearing_outer_diameter_mm, -pocket_end + self.wall)
        face = c.bearing_width_mm / 2  # the seat's and the guide's front face
        self.stop = _rotation_stop(c.base_gap_mm, face, thumb.height_mm["base"] / 2,
                                   (c.bearing_outer_diameter_mm + BEARING_POCKET_CLEARANCE_MM) / 2,
                                   self.wall, c.bearing_tilt_deg, c.rom_deg)
        self.guide_length = max(GUIDE_LENGTH_MM, face - self.stop.slot.x0_mm + self.wall)

    def features_metacarpal(self, part):
        n, c = self.spec.nitinol, self.f.cmc
        feats = []
        for key, z in (("pos", n.mcp_pair_spacing_mm / 2), ("neg", -n.mcp_pair_spacing_mm / 2)):
            feats.append(self.free_end(f"nitinol_free_{key}", part, z))
        for name, z in (("flexion", 0.0), ("lumbrical", self.spec.tendon.lumbrical_lateral_mm)):
            # In straight through the base face, not up to the palmar face: a mouth on the
            # palmar face near the base has the tendon wrap round the base's edge when the
            # metacarpal turns ±55° under it; from the base face it leaves behind the body.
            _, _, inner, mouth = self.through(part, name, z, "thumb.height_mm.base").points
            feats.append(Feature(name, "tendon_channel", ((0.0, inner[1], z), inner, mouth), self.ch,
                                 "thumb.height_mm.base", open_start=True, open_end=True))
        bore = c.shaft_diameter_mm + 2 * c.shaft_fit_clearance_mm
        feats.append(Feature("shaft_bore", "shaft_bore", ((0.0, 0.0, 0.0), (c.shaft_engagement_mm, 0.0, 0.0)),
                             bore, "thumb.cmc.shaft_diameter_mm", open_start=True))
        # The CMC 1 wires: on from the tube's end to their crimp pockets, which open dorsally.
        feats += self.wire_ends(-c.base_gap_mm, "metacarpal_end", "shaft_bore", c.base_gap_mm + c.shaft_engagement_mm)
        # The thenar anchors: in from the base face just outside the shaft bore's wall, then
        # out to the nearest face, where the knot sits.
        rho = bore / 2 + self.wall + self.ch / 2
        for tendon, angle in THENAR_ANCHORS_DEG.items():
            a = math.radians(angle)
            y, z = rho * math.cos(a), rho * math.sin(a)
            face = ("palmar" if y > 0 else "dorsal") if abs(y) >= abs(z) else ("+z" if z > 0 else "-z")
            feats += self.anchor(part, f"{tendon}_anchor", [(0.0, y, z)], (1.0, 0.0, 0.0), face,
                                 "thumb.cmc.shaft_diameter_mm")
        return feats, []

    def part(self, seg: str) -> PartGeometry:
        part = super().part(seg)
        if seg != "metacarpal":
            return part
        # The rotation stop's pin, on an arm from the dorsal face.
        return dataclasses.replace(part, lugs=(self.stop.arm, self.stop.pin))

    def features_proximal(self, part):
        n = self.spec.nitinol
        feats = self.fixed_pair(part, "nitinol_fixed")
        # The IP wire is crimped here, just short of the IP, and slides in the distal phalanx,
        # which is too slender for a crimp pocket beside the flexion tendon's anchor.
        L = part.length_mm
        x0 = L - self.wall
        pocket_end = x0 - n.crimp_sleeve_length_mm - 2 * n.crimp_clearance_mm
        feats.append(self.bore("nitinol_ip_fixed", [(pocket_end, 0.0, 0.0), (x0, 0.0, 0.0),
                                                    (self.end_x(part, True, 0.0), 0.0, 0.0)],
                               open_end=True, joins=("nitinol_ip_fixed_pocket",)))
        feats += self.crimp("nitinol_ip_fixed", x0, 0.0, -1)
        return feats + self.flexion_and_lumbrical_anchor(part), []

    def features_distal(self, part):
        feats = [self.free_end("nitinol_ip_free", part, 0.0, at_distal=False)]
        m0, i0 = self.mouth(part, False, 0.0, local=True)
        feats += self.anchor(part, "flexion_anchor", [m0, i0], None, "palmar", "tendon.exit_setback_mm")
        return feats, []

    def wire_ends(self, shift: float, end: str, joins: str, start_x: float) -> list[Feature]:
        """A bore along each CMC 1 wire from ``start_x`` (base frame) to its crimp pocket at
        ``end``, in a part whose frame is the base frame moved by ``shift`` along the axis."""
        n = self.spec.nitinol
        half = n.crimp_sleeve_length_mm / 2 + n.crimp_clearance_mm
        feats = []
        for name, w in self.wires.items():
            centre = np.asarray(getattr(w, end))
            toward = 1.0 if centre[0] > start_x else -1.0
            near, far = w.at(centre[0] - toward * half), w.at(centre[0] + toward * half)
            move = np.array([shift, 0.0, 0.0])
            # The tube's bore sets how far apart the two wires leave it: its key is the one to change.
            bore = Feature(f"nitinol_{name}", "nitinol_bore",
                           (tuple(w.at(start_x - toward * 0.5) + move), tuple(near + move)),
                           n.bore_diameter_mm, "thumb.cmc.shaft_bore_mm", joins=(joins, f"nitinol_{name}_pocket"))
            pocket = Feature(f"nitinol_{name}_pocket", "crimp_pocket", (tuple(near + move), tuple(far + move)),
                             n.crimp_sleeve_diameter_mm + 2 * n.crimp_clearance_mm, "nitinol.crimp_sleeve_diameter_mm",
                             slot_to_dorsal=True, joins=(f"nitinol_{name}",))
            feats += [bore, pocket]
        return feats

    def seat(self) -> PartGeometry:
        """The bearing's seat: a block on the thumb's axis from behind the bearing to its front
        face, holding the outer ring in a pocket pressed in from the front. The shaft leaves
        through the bearing's bore; the ring's own tilt limit is the flexion/abduction stop."""
        c = self.f.cmc
        side = c.bearing_outer_diameter_mm + 2 * self.wall + SEAT_MARGIN_MM
        length = self.seat_depth + c.bearing_width_mm / 2  # its front face is the bearing's front face
        front = length
        shell = PartGeometry(name="carpal_thumb", finger="thumb", segment="carpal", length_mm=length,
                             proximal_end=None, distal_end=None, distal_flat=True,
                             width_mm=(side, side), height_mm=(side, side))
        feats = [Feature("bearing_pocket", "bearing_pocket",
                         ((front - c.bearing_width_mm, 0.0, 0.0), (front, 0.0, 0.0)),
                         c.bearing_outer_diameter_mm + BEARING_POCKET_CLEARANCE_MM,
                         "thumb.cmc.bearing_outer_diameter_mm", open_end=True),
                 # Room behind the bearing for the shaft's end as it tilts (blind: the seat's back
                 # merges into the carpal block, whose channels run there).
                 Feature("shaft_clearance", "shaft_bore",
                         tuple((x + self.seat_depth, 0.0, 0.0) for x in shaft_room(c)),
                         c.bearing_bore_mm + SHAFT_END_CLEARANCE_MM, "thumb.cmc.bearing_bore_mm", open_end=True,
                         joins=("bearing_pocket",))]
        feats[0] = Feature(**{**feats[0].__dict__, "joins": ("shaft_clearance",)})
        # The CMC 1 wires: from the shaft's room behind the bearing back to their crimp pockets.
        feats += self.wire_ends(self.seat_depth, "carpal_end", "shaft_clearance", shaft_room(c)[0])
        return PartGeometry(**{**shell.__dict__, "features": tuple(feats)})

    def guide(self) -> PartGeometry:
        """The thenar guide: a flange round the bearing's seat, its front face the seat's, with
        every thumb tendon's exit channel straight through it, proximally along the thumb's
        axis, toward the actuators. Its frame is the thumb's base frame moved back along the axis
        to the guide's back face."""
        reach = self.ch / 2 + self.wall
        length = self.guide_length
        # The stop's slot, moved from the base frame to the guide's (its back face at x = 0).
        s = self.stop.slot
        shift = length - self.f.cmc.bearing_width_mm / 2
        slot = dataclasses.replace(s, x0_mm=s.x0_mm + shift, x1_mm=s.x1_mm + shift)
        arc = np.radians(np.linspace(s.angle0_deg, s.angle1_deg, 181))
        rim = (s.outer_radius_mm + self.wall) * np.column_stack([np.cos(arc), np.sin(arc)])
        height = 2 * max(max(abs(y) for y, _ in GUIDE_EXITS_MM.values()) + reach, float(np.abs(rim[:, 0]).max()))
        width = 2 * max(max(abs(z) for _, z in GUIDE_EXITS_MM.values()) + reach, float(np.abs(rim[:, 1]).max()))
        for tendon, (y, z) in GUIDE_EXITS_MM.items():
            gap = _to_sector((y, z), s) - self.ch / 2
            if gap < self.wall - 1e-9:
                # The range sets how far round the slot runs, between the thenar exits.
                raise InputError(f"carpal_thenar: the {tendon} exit is {max(gap, 0.0):.2f} mm from the thumb's "
                                 f"rotation-stop slot, less than print.min_wall_mm = {self.wall:g}",
                                 file=self.spec.source, key="thumb.cmc.rom_deg", value=self.f.cmc.rom_deg,
                                 allowed="a smaller axial rotation, whose stop's slot keeps the wall from "
                                 "the thenar guide's exits")
        feats = tuple(Feature(f"{tendon}_exit", "tendon_channel", ((0.0, y, z), (length, y, z)), self.ch,
                              "thumb.cmc.bearing_outer_diameter_mm", open_start=True, open_end=True)
                      for tendon, (y, z) in GUIDE_EXITS_MM.items())
        return PartGeometry(name="carpal_thenar", finger="thenar", segment="carpal", length_mm=length,
                            proximal_end=None, distal_end=None, distal_flat=True, width_mm=(width, width),
                            height_mm=(height, height), features=feats, slots=(slot,))


def _to_sector(point, s: ArcSlot) -> float:
    """The distance (mm) from a point (y, z) to an annular sector in the same plane."""
    y, z = point
    rho, phi = math.hypot(y, z), math.degrees(math.atan2(z, y)) % 360
    if s.angle0_deg <= phi <= s.angle1_deg:
        return max(s.inner_radius_mm - rho, rho - s.outer_radius_mm, 0.0)
    best = math.inf
    for a in np.radians([s.angle0_deg, s.angle1_deg]):  # the nearest point of either flat end
        u = np.array([math.cos(a), math.sin(a)])
        t = float(np.clip(np.dot((y, z), u), s.inner_radius_mm, s.outer_radius_mm))
        best = min(best, float(np.hypot(y - t * u[0], z - t * u[1])))
    return best
