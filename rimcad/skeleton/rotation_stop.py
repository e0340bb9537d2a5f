"""The thumb's axial-rotation stop (Table 2: the 1st CMC turns about its axis within ±55°).

A spherical plain bearing tilts to its own limit (the flexion/abduction stop) but spins freely
about its axis, so the rotation needs a stop of its own. It is a pin on the metacarpal that
reaches back into an arc slot in the thenar guide's front face and lands on one of the slot's
flat ends, planes through the bearing's axis.

Why the pin's end lies on the bearing's centre plane, and why it is round in the (x, z) plan:
a stop anywhere else is coupled to the tilt. A point x mm along the axis from the bearing's
centre moves sideways by x·sin(tilt) when the shaft tilts about the radial line through it,
so a stop 4 mm in front of the centre, 10 mm off the axis, would land anywhere within ±6° of
its mark across the 16° cone. On the centre plane that sideways motion vanishes; tilting
about the tangent instead only carries the pin along the axis, which a plane through the axis
does not feel. The pin's end is a cylinder across its radial thickness, centred on the centre
plane, so whichever way the shaft tilts, the part of it that meets the slot's end is its
widest, on the centre plane; the stem above it is narrower by more than the lean it gets
between the centre plane and the guide's face. What is left is second order (the projected
angle of a tilted radius), measured by :func:`design_stop` across the cone.

Pure numpy: the pin and the slot are measured on sampled points of the same polygons the CAD
extrudes, at poses of the same chain the parts are placed by.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rimcad.skeleton.parts import ArcSlot, Lug

# Design choices, in mm. The pin's round end, its radius in the (x, z) plan, and the stem's
# half-width, which with the lean it gets up to the guide's face (2.5 mm × sin 16° = 0.69 mm)
# stays inside the round end's radius. Across its radial thickness the pin is 3.5 mm of PLA:
# a tendon at the servo's stall (50 N) with the largest rotation moment arm any thumb tendon
# has over the bearing's range (5.2 mm, the lumbrical at full tilt) puts about 25 N on the pin,
# 10.4 mm off the axis, and bends its stem's root, 6.5 mm above the round end, at about 36 MPa,
# under PLA's tensile strength by the margin below (tested); at the paper's working current
# (200 mA, 6.7 N a tendon) it is under 5 MPa.
PLA_TENSILE_STRENGTH_MPA = 50.0  # suppliers' data sheets give 45-60 MPa for printed PLA
STALL_MARGIN = 1.25
PIN_RADIUS_MM = 2.5
STEM_HALF_WIDTH_MM = 1.4
THICKNESS_MM = 3.5
# The arm that carries the pin out from the metacarpal's dorsal face, along the metacarpal
# from its base face; it starts this far inside the body so the union is one solid.
ARM_LENGTH_MM = 3.0
ARM_EMBED_MM = 0.5
# The slot's clearance round the pin's whole sweep (radially and at its bottom), and how far
# past the rotation limit the stop lands at the soonest: the sampled poses at ±55° keep that
# clearance, so only the stop's own engagement touches.
SLOT_CLEARANCE_MM = 0.3
MARGIN_DEG = 0.5
# Samples: the polygons' edges every this far, and the cone's directions.
SAMPLE_MM = 0.5
CONE_DIRECTIONS = 16
ROUND_END_SEGMENTS = 32


@dataclass(frozen=True)
class RotationStop:
    arm: Lug  # on the metacarpal, in its frame
    pin: Lug
    slot: ArcSlot  # in the thumb's base frame (the guide is the same frame moved along x)
    engage_deg: tuple[float, float]  # the rotation at which the stop lands, least and most
    engage_neg_deg: tuple[float, float]  # the same turning the other way (negative angles)


def _cone(tilt_rad: float, directions: int) -> list[tuple[float, float]]:
    """(flexion, abduction) tilting the shaft by ``tilt_rad`` in ``directions`` directions."""
    return [(math.atan2(math.sin(tilt_rad) * math.cos(b), math.cos(tilt_rad)),
             math.asin(math.sin(tilt_rad) * math.sin(b)))
            for b in np.linspace(0.0, 2 * math.pi, directions, endpoint=False)]


def cone(tilt_rad: float, directions: int) -> list[tuple[float, float]]:
    """The shaft straight, then tilted to ``tilt_rad`` in ``directions`` directions round the
    bearing's cone (the bearing limits the shaft's tilt, not flexion and abduction apart)."""
    return [(0.0, 0.0)] + _cone(tilt_rad, directions)


def _pin_profile(centre_x: float, centre_z: float, top_x: float) -> tuple[tuple[float, float], ...]:
    """The pin's (x, z) plan: a stem of half-width s from ``top_x`` down to a round end of
    radius r centred at (centre_x, centre_z), drawn as one closed polygon."""
    r, s = PIN_RADIUS_MM, STEM_HALF_WIDTH_MM
    meet = math.asin(s / r)  # where the stem's sides meet the round end, from +x
    # With corners exactly at its widest (on the centre plane) and at its bottom.
    corners = np.array([math.pi / 2, math.pi, 3 * math.pi / 2])
    even = np.linspace(meet, 2 * math.pi - meet, ROUND_END_SEGMENTS + 1)
    even = even[np.min(np.abs(even[:, None] - corners[None, :]), axis=1) > 0.05]  # no sliver edges
    angles = np.union1d(even, corners)
    arc = [(centre_x + r * math.cos(a), centre_z + r * math.sin(a)) for a in angles]
    return ((top_x, centre_z + s), *arc, (top_x, centre_z - s))


def _samples(polygon, v0: float, v1: float) -> np.ndarray:
    """Points over a closed (x, z) polygon extruded along y from v0 to v1: its edges at every
    level, and its inside at both caps, as (x, y, z)."""
    poly = np.asarray(polygon)
    edges = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        n = max(1, math.ceil(np.linalg.norm(b - a) / SAMPLE_MM))
        edges.append(a + np.linspace(0, 1, n, endpoint=False)[:, None] * (b - a))
    edge = np.vstack(edges)
    levels = np.linspace(v0, v1, max(2, math.ceil((v1 - v0) / SAMPLE_MM) + 1))
    side = [np.column_stack([edge[:, 0], np.full(len(edge), y), edge[:, 1]]) for y in levels]
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    gx, gz = np.meshgrid(np.arange(lo[0], hi[0], SAMPLE_MM), np.arange(lo[1], hi[1], SAMPLE_MM))
    grid = np.column_stack([gx.ravel(), gz.ravel()])
    grid = grid[_inside(grid, poly)]
    caps = [np.column_stack([grid[:, 0], np.full(len(grid), y), grid[:, 1]]) for y in (v0, v1)]
    return np.vstack(side + caps)


def _inside(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Even-odd test of 2D points against a closed polygon."""
    x, y = points[:, 0], points[:, 1]
    inside = np.zeros(len(points), dtype=bool)
    for (x0, y0), (x1, y1) in zip(poly, np.roll(poly, -1, axis=0)):
        crosses = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            at = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= crosses & (x < at)
    return inside


def _polar(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """x, the radius from the axis, and the angle from +y toward +z (degrees, 0 to 360)."""
    return points[:, 0], np.hypot(points[:, 1], points[:, 2]), np.degrees(np.arctan2(points[:, 2], points[:, 1])) % 360


@dataclass(frozen=True)
class _Pin:
    """The pin's sampled points, placed at many poses at once."""

    points: np.ndarray  # in the metacarpal's frame
    pose: Callable  # (n, 3) of (flexion, abduction, rotation) rad → (n, 4, 4): the metacarpal's frames in the base frame
    face_x: float  # the guide's front face, base frame: the slot's ends exist behind it

    def polar(self, poses, angles: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray]:
        """x, radius and (with ``angles``) angle of every point at every pose (one row per
        pose), and which of them lie within the slot's reach (behind the guide's face)."""
        frames = self.pose(np.asarray(poses, dtype=float))
        placed = np.matmul(frames[:, :3, :3], self.points.T) + frames[:, :3, 3:]  # (poses, xyz, points)
        x, y, z = placed[:, 0], placed[:, 1], placed[:, 2]
        phi = np.degrees(np.arctan2(z, y)) % 360 if angles else None
        return x, np.hypot(y, z), phi, x <= self.face_x

    def reach(self, poses, sense: float) -> np.ndarray:
        """How far round the pin reaches within the slot at each pose, turning with ``sense``
        (+1: toward larger angles), signed so that it grows that way. The pin stays on the
        dorsal half, clear of the 0°/360° seam, so angles compare directly."""
        _, _, phi, inside = self.polar(poses)
        return np.where(inside, sense * phi, -np.inf).max(axis=1)


def design_stop(pose: Callable, base_gap_mm: float, face_x_mm: float, half_height_mm: float,
                pocket_radius_mm: float, wall_mm: float, tilt_deg: float, rom_deg: float,
                pin_z_mm: float) -> RotationStop:
    """The pin and its slot for a metacarpal placed by ``pose`` ((n, 3) cmc radians → (n, 4, 4) frames in the
    thumb's base frame, whose origin is the bearing's centre).

    The pin lies dorsally (−y of the metacarpal) at ``pin_z_mm`` across; its distance from the
    axis is the least that keeps the slot's inner side ``wall_mm`` clear of the bearing's
    pocket (radius ``pocket_radius_mm``) over the pin's whole sweep. The slot's ends are set
    so that the stop lands ``MARGIN_DEG`` past ``rom_deg`` at the soonest over the bearing's
    cone; where it lands elsewhere in the cone is measured and returned.
    """
    tilts = cone(math.radians(tilt_deg), CONE_DIRECTIONS) + _cone(math.radians(tilt_deg) / 2, CONE_DIRECTIONS // 2)
    centre_x = -base_gap_mm  # the bearing's centre plane, in the metacarpal's frame
    profile = _pin_profile(centre_x, pin_z_mm, ARM_LENGTH_MM)
    rom = math.radians(rom_deg)
    sweep = [(fl, ab, ro) for fl, ab in tilts for ro in np.radians(np.linspace(-rom_deg - 10.0, rom_deg + 10.0, 15))]
    distance = pocket_radius_mm + wall_mm + SLOT_CLEARANCE_MM + THICKNESS_MM / 2 + 1.0
    for _ in range(8):  # the slot's inner side follows the pin's distance about one for one
        pin = _Pin(_samples(profile, -distance - THICKNESS_MM / 2, -distance + THICKNESS_MM / 2), pose, face_x_mm)
        x, rho, _, inside = pin.polar(sweep, angles=False)
        short = pocket_radius_mm + wall_mm - (rho[inside].min() - SLOT_CLEARANCE_MM)
        if abs(short) < 1e-3:
            break
        distance += short
    limit = rom + math.radians(MARGIN_DEG)
    # The slot's end on each side: the farthest the pin reaches there at the limit, over the cone.
    hi = float(pin.reach([(fl, ab, limit) for fl, ab in tilts], +1).max())
    lo = -float(pin.reach([(fl, ab, -limit) for fl, ab in tilts], -1).max())
    slot = ArcSlot("rotation_stop", float(x[inside].min() - SLOT_CLEARANCE_MM), face_x_mm,
                   float(rho[inside].min() - SLOT_CLEARANCE_MM), float(rho[inside].max() + SLOT_CLEARANCE_MM), lo, hi)
    root, tip = -half_height_mm + ARM_EMBED_MM, -distance - THICKNESS_MM / 2  # y: in the body, past the pin
    arm = Lug("rotation_stop_arm", ((0.0, root), (ARM_LENGTH_MM, root), (ARM_LENGTH_MM, tip), (0.0, tip)),
              pin_z_mm - STEM_HALF_WIDTH_MM, pin_z_mm + STEM_HALF_WIDTH_MM)
    pin_lug = Lug("rotation_stop_pin", profile, -distance - THICKNESS_MM / 2, -distance + THICKNESS_MM / 2, across="y")
    return RotationStop(arm, pin_lug, slot, _engagement(pin, tilts, hi, +1, rom), _engagement(pin, tilts, lo, -1, rom))


def _engagement(pin: _Pin, tilts, end_deg: float, sense: float, rom: float) -> tuple[float, float]:
    """The rotation (degrees, as a magnitude) at which the pin reaches the slot's end at
    ``end_deg``, least and most over the tilts: bisection, all tilts at once."""
    a = np.full(len(tilts), rom - math.radians(5.0))
    b = np.full(len(tilts), rom + math.radians(15.0))
    for _ in range(24):
        m = (a + b) / 2
        short = pin.reach([(fl, ab, sense * r) for (fl, ab), r in zip(tilts, m)], sense) < sense * end_deg
        a, b = np.where(short, m, a), np.where(short, b, m)
    found = np.degrees((a + b) / 2)
    return (float(found.min()), float(found.max()))
