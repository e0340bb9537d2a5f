"""The carpal block: one seat per finger ray, in the hand frame, merged into one part.

Each seat is laid out by its ray (rimcad.skeleton.finger) in the ray's own frame; placing
them by their frames gives the carpal arch (section 2.1.2): the rays' splay, palmar offset and
roll (the 5th turned 10–15° toward the palm) are the arch.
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


@dataclass(frozen=True)
class CarpalGeometry:
    name: str
    seats: tuple[tuple[str, tuple[tuple[float, ...], ...], PartGeometry], ...]  # (finger, frame, seat)
    finger: str = "palm"
    segment: str = "carpal"

    def frames(self) -> dict[str, np.ndarray]:
        return {finger: np.asarray(frame) for finger, frame, _ in self.seats}

    def digest(self) -> str:
        data = [(finger, frame, seat.digest()) for finger, frame, seat in self.seats]
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def build_carpal(seats: list[tuple[str, np.ndarray, PartGeometry]]) -> CarpalGeometry:
    """One block from every ray's seat: (ray, seat frame in the hand frame, seat)."""
    return CarpalGeometry("carpal", tuple((name, tuple(map(tuple, np.round(frame, 12))), seat)
                                          for name, frame, seat in seats))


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
