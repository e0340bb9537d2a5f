"""The skeleton: every joint frame, rolling radius, part outline, tendon waypoint and Nitinol
path of the hand, in pure numpy. The CAD parts and the MJCF are both drawn from it."""

from __future__ import annotations

from dataclasses import dataclass

from rimcad.params.schema import HandSpec
from rimcad.skeleton.finger import SEGMENTS, FingerSkeleton, build_finger
from rimcad.skeleton.palm import CarpalGeometry, build_carpal, check_seats_apart
from rimcad.skeleton.parts import PartGeometry
from rimcad.skeleton.walls import check_part


@dataclass(frozen=True)
class Skeleton:
    spec: HandSpec
    fingers: dict[str, FingerSkeleton]
    carpal: CarpalGeometry

    def finger_parts(self) -> list[PartGeometry]:
        """The rays' parts, finger by finger, proximal to distal."""
        return [f.parts[s] for f in self.fingers.values() for s in SEGMENTS]

    def parts(self) -> list[PartGeometry | CarpalGeometry]:
        """Every printed part, in a fixed order: the carpal block, then the rays."""
        return [self.carpal, *self.finger_parts()]


def build_skeleton(spec: HandSpec) -> Skeleton:
    """Lay out the hand; raises InputError when a feature breaks the minimum wall."""
    fingers = {name: build_finger(spec, f) for name, f in spec.fingers.items()}
    for finger in fingers.values():
        for part in (*finger.parts.values(), finger.seat):
            check_part(spec, part)
    carpal = build_carpal(fingers)
    check_seats_apart(spec, carpal)
    return Skeleton(spec, fingers, carpal)


__all__ = ["SEGMENTS", "CarpalGeometry", "FingerSkeleton", "PartGeometry", "Skeleton", "build_skeleton"]
