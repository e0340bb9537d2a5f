"""The skeleton as the model's rigid bodies: which segment a part is, each segment's neutral
frame in the hand, what is rigid with what, and each tendon's points in the frames of the
bodies it runs through. The model (rimcad.sim) and its skin pieces place things by these, so
the MJCF's sites sit exactly where the CAD's channels are.
"""

from __future__ import annotations

import numpy as np

from rimcad.skeleton import SEGMENTS, Skeleton
from rimcad.skeleton.frames import apply

CARPAL = "carpal"  # the segment name of a tendon point in the carpal block (on the palm)
# Two points closer than this are one (a fixed ray's seat channel ends where its metacarpal's begins).
_SAME_POINT_MM = 1e-6
_POINT_DECIMALS = 12  # mm: tendon points are written to 9 significant digits anyway


def tip_in_distal_mm(ray) -> np.ndarray:
    """The chain's fingertip point in the distal part's frame (fixed in that part)."""
    return apply(np.linalg.inv(ray.part_poses()["distal"]), ray.tip())


def ray_of(skeleton: Skeleton, name: str):
    return skeleton.thumb if name == skeleton.thumb.name else skeleton.fingers[name]


def tendon_routes(skeleton: Skeleton, ray: str) -> dict[str, list[tuple[str, str]]]:
    """(part name, feature) along each tendon of a ray, from its exit channel in the carpal block
    to its anchor: the skeleton's own routes (``Skeleton.tendon_routes``, which the CAD channels,
    the path check and the bill of materials read too), under the tendon's short name. A
    finger's starts in its seat's exit channel (across a rolling CMC that channel carries it
    palmar of the rolling contact, so it acts on the CMC as the printed one does); the thumb's,
    every tendon the skeleton routes, in the thenar guide."""
    pre = f"{ray}_"
    return {name.removeprefix(pre): list(route) for name, route in skeleton.tendon_routes().items()
            if name.startswith(pre)}


def segment_of(ray, part: str) -> str:
    """The ray's segment a part is (its body), or ``carpal`` for the carpal block (the palm)."""
    return next((seg for seg, p in ray.parts.items() if p.name == part), CARPAL)


def tendon_points(skeleton: Skeleton, ray: str, tendon: str) -> list[tuple[str, np.ndarray]]:
    """(segment, point mm in that segment's body frame) along a tendon, wrist face to knot; a
    point in the carpal block (segment ``carpal``) is given in the palm's frame, the hand frame.
    Placed by the skeleton (``Skeleton.placed_feature``, neutral). A point equal to the one
    before it (a fixed ray's seat channel ends where its metacarpal's begins) is dropped.

    The tendon ends at the knot (the last point of the anchor channel, on the part's surface),
    not where the channel turns toward it: both lie in the anchoring part, so the model's
    dynamics and moment arms are the same either way, and ending at the knot makes the
    tendon's length the length of line actually threaded through the channels.
    """
    r = ray_of(skeleton, ray)
    frames = skeleton.frames()
    out: list[tuple[str, np.ndarray]] = []
    last = None
    for part, feature in tendon_routes(skeleton, ray)[tendon]:
        segment = segment_of(r, part)
        hand_pts, _ = skeleton.placed_feature(frames, part, feature)
        to_body = np.linalg.inv(segment_in_hand(r, segment))
        for h in hand_pts:
            here = (h, rigid_with(r, segment))
            # The same point twice on one rigid whole: once is enough. On two bodies that move
            # apart, both stay (the tendon then crosses the joint between them).
            if not (last is not None and last[1] == here[1] and np.linalg.norm(here[0] - last[0]) <= _SAME_POINT_MM):
                # Through the hand frame and back: round off the last bits (a point on an axis stays on it).
                out.append((segment, np.round(apply(to_body, h), _POINT_DECIMALS)))
            last = here
    return out


def rigid_with(ray, segment: str) -> str:
    """The rigid whole a segment belongs to: the palm for the carpal block and a metacarpal fixed
    to it (Table 2: 2nd and 3rd), else the segment itself."""
    fixed = segment not in ray.parts or (segment == SEGMENTS[0] and getattr(ray, "cmc_radius_mm", 0) is None)
    return "palm" if fixed else segment


def segment_in_hand(ray, segment: str) -> np.ndarray:
    """A segment's neutral frame in the hand frame (the carpal block's is the hand frame)."""
    if segment not in ray.parts:
        return np.eye(4)
    return ray.base @ ray.part_poses()[segment]
