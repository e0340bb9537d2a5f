"""The carpal block: one seat per finger ray, in the hand frame, merged into one part.

Each seat is laid out by its ray (rimcad.skeleton.finger) in the ray's own frame; placing
them by their frames gives the carpal arch (section 2.1.2): the rays' splay, palmar offset and
roll (the 5th turned 10–15° toward the palm) are the arch.

The arch staggers and tilts the seats' wrist faces, so the merged block has no face of its own
to print on; its wrist end is cut flat (``palm.wrist_flat_mm``), normal to the hand's long
axis x: everything proximal of ``wrist_x_mm`` goes. Only features open at both ends (the tendon
channels and screw holes that leave the wrist faces) may cross the flat; the flat stops short
of every other by the minimum wall.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from rimcad.errors import InputError
from rimcad.skeleton.frames import apply
from rimcad.skeleton.parts import PartGeometry
from rimcad.skeleton.walls import samples


# The block prints standing on its wrist flat: the direction, in the hand frame (the part's
# own), that goes down into the bed (rimcad.plates' rule for it, as a mold piece's pull is).
WRIST_DOWN = (-1.0, 0.0, 0.0)


@dataclass(frozen=True)
class CarpalGeometry:
    name: str
    seats: tuple[tuple[str, tuple[tuple[float, ...], ...], PartGeometry], ...]  # (finger, frame, seat)
    wrist_x_mm: float  # the wrist flat, in the hand frame: the block keeps x ≥ this
    finger: str = "palm"
    segment: str = "carpal"

    def frames(self) -> dict[str, np.ndarray]:
        return {finger: np.asarray(frame) for finger, frame, _ in self.seats}

    def digest(self) -> str:
        data = [(finger, frame, seat.digest()) for finger, frame, seat in self.seats] + [self.wrist_x_mm]
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def build_carpal(seats: list[tuple[str, np.ndarray, PartGeometry]], wrist_flat_mm: float,
                 min_wall_mm: float) -> CarpalGeometry:
    """One block from every ray's seat: (ray, seat frame in the hand frame, seat), its wrist
    end cut flat ``wrist_flat_mm`` distal of the most proximal corner of the seats' wrist faces
    (each a flat rectangle of the seat's width and height at x = 0; its outline lies within it), or
    less, so that every feature not open at both ends keeps ``min_wall_mm`` from the flat."""
    corners = [apply(np.asarray(frame), [(0.0, y * seat.half_height(0.0), z * seat.half_width(0.0))
                                         for y in (-1, 1) for z in (-1, 1)])
               for _, frame, seat in seats]
    wrist_x = float(np.min(np.concatenate(corners)[:, 0])) + wrist_flat_mm
    for _, frame, seat in seats:
        for f in seat.features:
            if not (f.open_start and f.open_end):
                pts, _ = samples(f.array())
                wrist_x = min(wrist_x, float(np.min(apply(np.asarray(frame), pts)[:, 0])) - f.diameter_mm / 2 - min_wall_mm)
    return CarpalGeometry("carpal", tuple((name, tuple(map(tuple, np.round(frame, 12))), seat)
                                          for name, frame, seat in seats), round(wrist_x, 9))


def check_seats_apart(spec, carpal: CarpalGeometry) -> None:
    """Features of neighbouring seats share one part: they too keep the minimum wall."""
    wall = spec.min_wall_mm
    placed = []
    for finger, frame, seat in carpal.seats:
        for f in seat.features:
            pts, _ = samples(f.array())
            placed.append((seat.name, f, apply(np.asarray(frame), pts)))
    for i, (na, fa, pa) in enumerate(placed):
        for nb, fb, pb in placed[i + 1:]:
            if na == nb:
                continue  # within one seat: check_part's job
            d = float(np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)))
            gap = d - fa.diameter_mm / 2 - fb.diameter_mm / 2
            if gap < wall:
                raise InputError(f"carpal block: {na} {fa.name} and {nb} {fb.name} are {max(gap, 0):.2f} mm "
                                 f"apart, less than print.min_wall_mm = {wall:g}", file=spec.source,
                                 key="fingers.*.base_mm", allowed="rays far enough apart for their channels")
