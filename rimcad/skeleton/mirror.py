"""Left hands: the right hand's skeleton mirrored through the hand frame's x-y plane (z → −z).

A left hand is the mirror image of a right one. With M = diag(1, 1, −1), a part placed by T in
the right hand is drawn mirrored in its own frame (every feature, band, groove, lug and slot at −z)
and placed by M·T·M, which is again a rotation and a translation: the hand frame stays
right-handed (x distal, y palmar, z = x × y), and on a left hand z points away from the thumb.
Flexion turns about each part's z axis and commutes with M, so the joints still flex toward the
palm and the parts' poses within a ray are the right hand's. Every part is then drawn from its
mirrored description as any other, so its solid and mesh are made directly, not reflected
afterwards: outward normals and positive volumes come as for a right hand.

The thumb's ball joint turns about y and x as well: on a left hand its abduction and axial
rotation keep their signs about the (mirrored) axes, i.e. a positive angle moves the thumb the
mirror way of a right thumb's positive angle. Its limits are symmetric, so its range is the
mirror of the right one.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from rimcad.skeleton.palm import build_carpal
from rimcad.skeleton.parts import Band, PartGeometry, RollingEnd

MIRROR = np.diag([1.0, 1.0, -1.0, 1.0])


def mirror_frame(transform: np.ndarray) -> np.ndarray:
    """A right hand's placement as the left hand's: M·T·M."""
    return MIRROR @ np.asarray(transform, dtype=float) @ MIRROR


def _end(end: RollingEnd | None) -> RollingEnd | None:
    if end is None:
        return None
    bands = tuple(Band(-b.z1_mm, -b.z0_mm, b.radius_mm) for b in reversed(end.bands))
    return dataclasses.replace(end, bands=bands)


def mirror_part(part: PartGeometry) -> PartGeometry:
    """The same part for the other hand: every lateral position z → −z in the part's frame."""
    feats = tuple(dataclasses.replace(f, points=tuple((x, y, -z) for x, y, z in f.points)) for f in part.features)
    grooves = tuple(dataclasses.replace(g, z_mm=-g.z_mm) for g in part.grooves)
    lugs = tuple(dataclasses.replace(lug, points=tuple((x, -z) for x, z in lug.points)) if lug.across == "y"
                 else dataclasses.replace(lug, z0_mm=-lug.z1_mm, z1_mm=-lug.z0_mm) for lug in part.lugs)
    # An angle from +y toward +z turns the other way.
    slots = tuple(dataclasses.replace(s, angle0_deg=-s.angle1_deg, angle1_deg=-s.angle0_deg) for s in part.slots)
    return dataclasses.replace(part, proximal_end=_end(part.proximal_end), distal_end=_end(part.distal_end),
                               features=feats, grooves=grooves, lugs=lugs, slots=slots)


def _ray(ray):
    return dataclasses.replace(ray, base=mirror_frame(ray.base), parts={k: mirror_part(p) for k, p in ray.parts.items()},
                               seat=mirror_part(ray.seat), seat_frame=mirror_frame(ray.seat_frame))


def _wire(w):
    """A CMC 1 wire in the thumb's (mirrored) base frame: z → −z."""
    def flip(p):
        return (p[0], p[1], -p[2])

    return dataclasses.replace(w, point=flip(w.point), direction=flip(w.direction),
                               carpal_end=flip(w.carpal_end), metacarpal_end=flip(w.metacarpal_end))


def mirror_skeleton(skeleton):
    """The left hand of a right hand's skeleton (and the right hand of a left one)."""
    fingers = {name: _ray(f) for name, f in skeleton.fingers.items()}
    t = skeleton.thumb
    thumb = dataclasses.replace(_ray(t), guide=mirror_part(t.guide), guide_frame=mirror_frame(t.guide_frame),
                                cmc1_wires={k: _wire(w) for k, w in t.cmc1_wires.items()},
                                # the mirror of turning one way is turning the other
                                rotation_stop_deg=t.rotation_stop_deg[::-1])
    carpal = build_carpal([(name, f.seat_frame, f.seat) for name, f in fingers.items()]
                          + [("thumb", thumb.seat_frame, thumb.seat), ("thenar", thumb.guide_frame, thumb.guide)],
                          skeleton.spec.palm.wrist_flat_mm, skeleton.spec.min_wall_mm)
    return dataclasses.replace(skeleton, fingers=fingers, thumb=thumb, carpal=carpal)
