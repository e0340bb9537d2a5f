"""The thumb ray: a 3-DOF ball-joint CMC (section 2.1.2, Fig. 2(c)), the thumb metacarpal,
and the proximal and distal phalanges on rolling MCP and IP joints.

The parts are laid out by the same feature makers as the fingers' (rolling ends with tongue and
groove, Nitinol bores and crimp pockets, palmar tendon exits, anchors); what differs is the
chain, the metacarpal's base (a shaft into a spherical bearing instead of a seat) and the
tendons: flexion (to the distal phalanx, MCP and IP), lumbrical (to the proximal phalanx, MCP).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rimcad.params.schema import HandSpec, ThumbSpec
from rimcad.skeleton.finger import _Layout
from rimcad.skeleton.frames import apply, rot_x, rot_y, rot_z, translate
from rimcad.skeleton.parts import Feature, PartGeometry
from rimcad.skeleton.rolling import joint_transform

THUMB_SEGMENTS = ("metacarpal", "proximal", "distal")
# Design choices for the bearing's seat: the outer ring's pocket is this much larger in
# diameter (a light press fit in a print), the seat's side this much beyond the ring and its
# walls, and the room behind the bearing for the shaft's end this much wider than the bore, so
# the shaft clears it at the bearing's full tilt.
BEARING_POCKET_CLEARANCE_MM = 0.1
SEAT_MARGIN_MM = 2.0
SHAFT_END_CLEARANCE_MM = 2.0
THUMB_TENDON_ROUTES = {
    "flexion": [("metacarpal", "flexion"), ("proximal", "flexion"), ("distal", "flexion_anchor")],
    "lumbrical": [("metacarpal", "lumbrical"), ("proximal", "lumbrical_anchor")],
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

    def part_poses(self, cmc_rad=(0.0, 0.0, 0.0), mcp_rad: float = 0.0, ip_rad: float = 0.0) -> dict[str, np.ndarray]:
        """Each part's frame in the thumb's base frame. ``cmc_rad`` = (flexion about z,
        abduction about y, axial rotation about x), turned about the bearing's centre."""
        fl, ab, ro = cmc_rad
        meta = rot_z(fl) @ rot_y(ab) @ rot_x(ro) @ translate(self.base_gap_mm)
        prox = meta @ translate(self.parts["metacarpal"].length_mm) @ joint_transform(self.radii_mm["mcp"], mcp_rad)
        dist = prox @ translate(self.body_mm["proximal"]) @ joint_transform(self.radii_mm["ip"], ip_rad)
        return {"metacarpal": meta, "proximal": prox, "distal": dist}

    def tip(self, cmc_rad=(0.0, 0.0, 0.0), mcp_rad: float = 0.0, ip_rad: float = 0.0) -> np.ndarray:
        return apply(self.part_poses(cmc_rad, mcp_rad, ip_rad)["distal"], [self.body_mm["distal"], 0.0, 0.0])

    def in_hand(self, points) -> np.ndarray:
        return apply(self.base, points)

    def tendon_waypoints(self, tendon: str, cmc_rad=(0.0, 0.0, 0.0), mcp_rad=0.0, ip_rad=0.0) -> np.ndarray:
        poses = self.part_poses(cmc_rad, mcp_rad, ip_rad)
        return np.vstack([apply(poses[seg], self.parts[seg].feature(f).array())
                          for seg, f in THUMB_TENDON_ROUTES[tendon]])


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
        base_gap_mm=c.base_gap_mm, body_mm=body, seat=layout.seat(), seat_frame=base @ translate(-layout.seat_depth))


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
        # Design choice: the seat reaches back one bearing diameter behind the bearing's centre.
        self.seat_depth = c.bearing_outer_diameter_mm

    def features_metacarpal(self, part):
        n, c = self.spec.nitinol, self.f.cmc
        feats = []
        for key, z in (("pos", n.mcp_pair_spacing_mm / 2), ("neg", -n.mcp_pair_spacing_mm / 2)):
            tip = self.end_x(part, True, z)
            feats.append(self.bore(f"nitinol_free_{key}", [(tip, 0.0, z), (tip - n.free_end_length_mm, 0.0, z)],
                                   open_start=True))
        for name, z in (("flexion", 0.0), ("lumbrical", self.spec.tendon.lumbrical_lateral_mm)):
            # In from the palm through a palmar exit near the base (the base holds the shaft).
            feats.append(self.through(part, name, z, "thumb.height_mm.base"))
        bore = c.shaft_diameter_mm + 2 * c.shaft_fit_clearance_mm
        feats.append(Feature("shaft_bore", "shaft_bore", ((0.0, 0.0, 0.0), (c.shaft_engagement_mm, 0.0, 0.0)),
                             bore, "thumb.cmc.shaft_diameter_mm", open_start=True))
        return feats, []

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
        n = self.spec.nitinol
        tip = self.end_x(part, False, 0.0)
        feats = [self.bore("nitinol_ip_free", [(tip, 0.0, 0.0), (tip + n.free_end_length_mm, 0.0, 0.0)],
                           open_start=True)]
        m0, i0 = self.mouth(part, False, 0.0, local=True)
        feats += self.anchor(part, "flexion_anchor", [m0, i0], None, "palmar", "tendon.exit_setback_mm")
        return feats, []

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
                         ((front - 2 * c.bearing_width_mm, 0.0, 0.0), (front - c.bearing_width_mm, 0.0, 0.0)),
                         c.bearing_bore_mm + SHAFT_END_CLEARANCE_MM, "thumb.cmc.bearing_bore_mm", open_end=True,
                         joins=("bearing_pocket",))]
        feats[0] = Feature(**{**feats[0].__dict__, "joins": ("shaft_clearance",)})
        return PartGeometry(**{**shell.__dict__, "features": tuple(feats)})
