"""What is cast, as data: each skin's sections in its own frame, laid out from the skeleton.

A sleeve (a finger's or the thumb's skin) is a ruled loft of polygon sections along the
straight ray in its neutral pose, in the frame of the ray's proximal phalanx (x distal, y
palmar). Its cavity is a rectangle per station that holds every phalanx's section plus the fit,
and never widens distally (the core that forms it pulls out through the open MCP end); its outer
section is a ten-sided polygon whose widest points lie on y = 0, the mold's parting plane, with
the mold's draft on the faces either side. The wall thins over the PIP and DIP so they bend
easily, and a pad thickens the palmar side over the distal phalanx.

Every vertex of both polygons is linear in the station's numbers (cavity half sizes, wall,
pad), so the ruled loft between two stations is exactly the section of the interpolated
numbers: the wall holds between stations as at them.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass

import numpy as np

from rimcad.params.schema import HandSpec
from rimcad.skeleton import Skeleton
from rimcad.skeleton.parts import PartGeometry

# The tip section of a sleeve, as a fraction of the last full one: the cap narrows to it so its
# faces keep draft toward both shells.
TIP_CAP_SCALE = 0.5
# Two stations closer than this are one.
STATION_EPS_MM = 1e-6


@dataclass(frozen=True)
class Feeder:
    """A pour sprue or an air vent: a straight channel from inside the skin out of the mold."""

    kind: str  # "sprue" or "vent"
    start: tuple[float, float, float]  # the channel's axis from here (a gate or vent: just inside
    end: tuple[float, float, float]  # the skin at one end, beyond the mold's face at the other)
    diameter_mm: float


@dataclass(frozen=True)
class SleeveGeometry:
    name: str  # {ray}_skin
    ray: str  # index, middle, ring, little, thumb
    frame: tuple[tuple[float, ...], ...]  # the skin's frame in the hand (neutral pose)
    cavity: tuple[tuple[float, float, float], ...]  # stations (x, half width, half height)
    outer: tuple[tuple[float, tuple[tuple[float, float], ...]], ...]  # (x, ((z, y), ...)) per station
    joints_x: tuple[float, ...]  # contact points of the joints the sleeve spans
    fit_mm: float  # cavity to skeleton (the skeleton check's expectation)
    kind: str = "sleeve"

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(asdict(self), sort_keys=True).encode()).hexdigest()

    @property
    def x0(self) -> float:
        return self.outer[0][0]

    def extents(self) -> dict[str, float]:
        """Largest outer half width and dorsal and palmar reach over the sleeve."""
        pts = np.array([p for _, poly in self.outer for p in poly])
        return {"z": float(np.abs(pts[:, 0]).max()), "dorsal": float(-pts[:, 1].min()),
                "palmar": float(pts[:, 1].max())}


def outer_polygon(a: float, b: float, wall: float, pad: float, draft_deg: float) -> tuple[tuple[float, float], ...]:
    """The outer section round a cavity of half sizes (a, b): (z, y) from the dorsal face round
    by +z. Each chamfer keeps ``wall`` to the cavity's corner ((2 − √2)·wall); the sides slope by
    the draft from the widest points at y = 0 to the dorsal and palmar faces."""
    c = (2 - math.sqrt(2)) * wall
    yd, yv = b + wall, b + wall + pad
    tan = math.tan(math.radians(draft_deg))
    a0 = a + wall + (max(yd, yv) - c) * tan
    ad, av = a0 - (yd - c) * tan, a0 - (yv - c) * tan
    half = [(ad - c, -yd), (ad, -yd + c), (a0, 0.0), (av, yv - c), (av - c, yv)]
    return tuple(half + [(-z, y) for z, y in reversed(half)])


def _envelope(pieces: list[tuple[PartGeometry, float]], xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Half width and half height of the phalanges' bounding sections at ``xs`` (skin frame):
    over each part's reach, its tapered section clipped at its ends."""
    hw, hh = np.full(len(xs), -np.inf), np.full(len(xs), -np.inf)
    for part, off in pieces:
        lo, hi = _reach(part)
        inside = (xs >= off + lo - STATION_EPS_MM) & (xs <= off + hi + STATION_EPS_MM)
        hw = np.where(inside, np.maximum(hw, part.half_width(xs - off)), hw)
        hh = np.where(inside, np.maximum(hh, part.half_height(xs - off)), hh)
    return hw, hh


def _reach(part: PartGeometry) -> tuple[float, float]:
    def radius(end):
        return max(b.radius_mm for b in end.bands) if end else 0.0

    return -radius(part.proximal_end), part.length_mm + radius(part.distal_end)


def _never_widening(xs: np.ndarray, half: np.ndarray, draft_deg: float) -> np.ndarray:
    """The least section ≥ ``half`` that shrinks distally by at least the draft: what a core
    pulled out proximally needs (maximum over every station at or beyond)."""
    tan = math.tan(math.radians(draft_deg))
    out = np.empty_like(half)
    for i, x in enumerate(xs):
        out[i] = np.max(half[i:] + (xs[i:] - x) * tan)
    return out


def _piecewise(xs: np.ndarray, points: list[tuple[float, float]]) -> np.ndarray:
    px, py = zip(*sorted(points))
    return np.interp(xs, px, py)


def build_sleeve(spec: HandSpec, ray: str, phalanges: list[PartGeometry], poses: list[np.ndarray],
                 frame: np.ndarray, joints: list[tuple[float, float]]) -> SleeveGeometry:
    """One sleeve over ``phalanges`` (proximal to distal), each at ``poses`` in the proximal
    phalanx's frame (the ray straight: pure translations along x); ``joints`` are the spanned
    joints' (contact x, rolling radius)."""
    s, m = spec.skin.sleeve, spec.skin.mold
    offsets = []
    for pose in poses:
        if not np.allclose(pose[:3, :3], np.eye(3)) or not np.allclose(pose[1:3, 3], 0.0):
            raise ValueError(f"{ray}: the phalanges are not in one straight line in the neutral pose")
        offsets.append(float(pose[0, 3]))
    pieces = list(zip(phalanges, offsets))
    x0 = s.start_mm
    x_tip = offsets[-1] + phalanges[-1].length_mm
    breaks = {x0, x_tip}
    for part, off in pieces:
        lo, hi = _reach(part)
        breaks.update(v for v in (off + lo, off, off + part.length_mm, off + hi) if x0 < v < x_tip)
    wall_points, pad_points = [(x0, s.wall_mm), (x_tip, s.wall_mm)], [(x0, 0.0)]
    for xc, r in joints:  # thin over each joint, back to the full wall 1.5 r either side
        wall_points += [(xc - 1.5 * r, s.wall_mm), (xc, s.joint_wall_mm), (xc + 1.5 * r, s.wall_mm)]
        breaks.update((xc - 1.5 * r, xc, xc + 1.5 * r))
    last, length = pieces[-1][1], phalanges[-1].length_mm
    pad_points += [(last, 0.0), (last + length / 3, s.pad_mm), (x_tip, s.pad_mm)]
    breaks.update((last, last + length / 3))
    xs = np.array(sorted(b for b in breaks if x0 <= b <= x_tip))
    xs = xs[np.concatenate([[True], np.diff(xs) > STATION_EPS_MM])]
    hw, hh = _envelope(pieces, xs)
    a = _never_widening(xs, hw, m.core_draft_deg) + s.fit_mm
    b = _never_widening(xs, hh, m.core_draft_deg) + s.fit_mm
    wall = _piecewise(xs, wall_points)
    pad = _piecewise(xs, pad_points)
    x_cav = x_tip + s.fit_mm
    cavity = [(float(x), float(ai), float(bi)) for x, ai, bi in zip(xs, a, b)]
    cavity.append((x_cav, cavity[-1][1], cavity[-1][2]))
    outer = [(float(x), outer_polygon(ai, bi, wi, pi, m.draft_deg)) for x, ai, bi, wi, pi in zip(xs, a, b, wall, pad)]
    outer.append((x_cav, outer_polygon(a[-1], b[-1], wall[-1], pad[-1], m.draft_deg)))
    cap = outer[-1][1]
    outer.append((x_cav + s.tip_wall_mm, tuple((z * TIP_CAP_SCALE, y * TIP_CAP_SCALE) for z, y in cap)))
    rounded = tuple((round(x, 9), tuple((round(z, 9), round(y, 9)) for z, y in poly)) for x, poly in outer)
    return SleeveGeometry(name=f"{ray}_skin", ray=ray, frame=tuple(map(tuple, np.round(frame, 12))),
                          cavity=tuple(tuple(round(v, 9) for v in c) for c in cavity), outer=rounded,
                          joints_x=tuple(round(xc, 9) for xc, _ in joints), fit_mm=s.fit_mm)


def sleeves(skeleton: Skeleton) -> list[SleeveGeometry]:
    """The four fingers' sleeves and the thumb's, in the neutral pose."""
    spec = skeleton.spec
    out = []
    frames = skeleton.frames()
    for f in skeleton.fingers.values():
        segs = ("proximal", "middle", "distal")
        poses = f.part_poses()
        inv = np.linalg.inv(poses["proximal"])
        joints = [(float((inv @ poses["middle"])[0, 3]) - f.radii_mm["pip"], f.radii_mm["pip"]),
                  (float((inv @ poses["distal"])[0, 3]) - f.radii_mm["dip"], f.radii_mm["dip"])]
        out.append(build_sleeve(spec, f.name, [f.parts[s] for s in segs], [inv @ poses[s] for s in segs],
                                frames[f.parts["proximal"].name], joints))
    t = skeleton.thumb
    poses = t.part_poses()
    inv = np.linalg.inv(poses["proximal"])
    joints = [(float((inv @ poses["distal"])[0, 3]) - t.radii_mm["ip"], t.radii_mm["ip"])]
    out.append(build_sleeve(spec, "thumb", [t.parts["proximal"], t.parts["distal"]],
                            [inv @ poses["proximal"], inv @ poses["distal"]], frames[t.parts["proximal"].name], joints))
    return out


def piece_names(geom) -> dict[str, str]:
    """Each mold piece's name by its role, known before the pieces are made (the build names
    their files from it)."""
    roles = ("dorsal", "palmar", "core") if geom.kind == "sleeve" else ("dorsal", "palmar", "pocket_core")
    return {r: f"{geom.name}_mold_{r}" for r in roles}
