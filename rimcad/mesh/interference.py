"""Do parts interpenetrate at poses across the range of motion?

Parts are placed by the skeleton's own chain (the same frames the MJCF will use) and every
pair in a finger, and every pair across neighbouring fingers, is intersected. Convex rolling
arcs are tessellated inside the true surface, so two parts in rolling contact meet at a line
and intersect in (numerically) nothing; anything above :data:`OVERLAP_MM3` is a collision.
Neighbours across a joint must also really touch: their gap may not exceed the two
tessellations' chordal deviation, or the chain has let the rolling contact come apart.
"""

from __future__ import annotations

import itertools
import math

import manifold3d
import numpy as np

from rimcad.mesh.validity import Finding
from rimcad.skeleton import SEGMENTS, Skeleton

OVERLAP_MM3 = 0.01
POSE_STEPS = 7  # samples per joint across its range, ends included: every 15° for 0–90°


def pose_grid(skeleton: Skeleton, steps: int = POSE_STEPS) -> list[tuple[float, float, float]]:
    """(theta_MCP, theta_PIP, CMC fraction) over the ranges; DIP follows PIP, and a rolling CMC
    (Table 2: 4th, 5th) turns by the fraction of its own range."""
    j = skeleton.spec.joints
    mcp = np.linspace(*np.radians(j["mcp"].rom_deg), steps)
    pip = np.linspace(*np.radians(j["pip"].rom_deg), steps)
    grid = [(float(a), float(b), 0.0) for a in mcp for b in pip]
    corners = [(float(a), float(b)) for a in mcp[::steps // 2] for b in pip[::steps // 2]]
    return grid + [(a, b, s) for s in (0.5, 1.0) for a, b in corners]


def _cmc(finger, fraction: float) -> float:
    if finger.cmc_rom_deg is None:
        return 0.0
    lo, hi = np.radians(finger.cmc_rom_deg)
    return float(lo + fraction * (hi - lo))


def _placed(skeleton: Skeleton, meshes: dict[str, manifold3d.Manifold], pose) -> dict[str, manifold3d.Manifold]:
    mcp, pip, cmc = pose
    out = {skeleton.carpal.name: meshes[skeleton.carpal.name]}  # the carpal block is in the hand frame
    for finger in skeleton.fingers.values():
        poses = finger.part_poses(mcp, pip, _cmc(finger, cmc))
        for seg in SEGMENTS:
            name = finger.parts[seg].name
            t = finger.base @ poses[seg]
            out[name] = meshes[name].transform(t[:3, :])
    return out


def _boxes_touch(a: manifold3d.Manifold, b: manifold3d.Manifold) -> bool:
    ba, bb = np.asarray(a.bounding_box()), np.asarray(b.bounding_box())
    return bool(np.all(ba[:3] <= bb[3:]) and np.all(bb[:3] <= ba[3:]))


def check_interference(skeleton: Skeleton, meshes: dict[str, manifold3d.Manifold],
                       poses: list[tuple[float, float, float]] | None = None) -> list[Finding]:
    poses = poses if poses is not None else pose_grid(skeleton)
    contact_limit = 2 * skeleton.spec.mesh.tolerance_mm + 0.01
    carpal = skeleton.carpal.name
    adjacent = [(f.parts[a].name, f.parts[b].name) for f in skeleton.fingers.values()
                for a, b in zip(SEGMENTS[:-1], SEGMENTS[1:])]
    adjacent += [(carpal, f.parts["metacarpal"].name) for f in skeleton.fingers.values()]
    widest = {p: (0.0, None) for p in adjacent}
    names = list(skeleton.fingers)
    pairs = []
    for finger in skeleton.fingers.values():
        pairs += list(itertools.combinations([finger.parts[s].name for s in SEGMENTS], 2))
    for fa, fb in zip(names[:-1], names[1:]):
        pairs += [(skeleton.fingers[fa].parts[a].name, skeleton.fingers[fb].parts[b].name)
                  for a in SEGMENTS for b in SEGMENTS]
    pairs += [(carpal, p.name) for p in skeleton.finger_parts()]
    worst = {p: (0.0, None) for p in pairs}
    for pose in poses:
        placed = _placed(skeleton, meshes, pose)
        for a, b in pairs:
            if not _boxes_touch(placed[a], placed[b]):
                continue
            v = (placed[a] ^ placed[b]).volume()
            if v > worst[(a, b)][0]:
                worst[(a, b)] = (v, pose)
        for a, b in adjacent:
            gap = placed[a].min_gap(placed[b], 1.0)
            if gap > widest[(a, b)][0]:
                widest[(a, b)] = (gap, pose)
    out = []
    for (a, b), (gap, pose) in widest.items():
        out.append(Finding(f"{a} / {b}", "in rolling contact", gap <= contact_limit,
                           f"widest gap {gap:.3f} mm{_where(pose)}, limit {contact_limit:.2f} mm"))
    for (a, b), (v, pose) in worst.items():
        out.append(Finding(f"{a} / {b}", "no interpenetration", v <= OVERLAP_MM3,
                           f"largest overlap {v:.4f} mm³{_where(pose)} over {len(poses)} poses"))
    return out


def _where(pose) -> str:
    if not pose:
        return ""
    return f" at MCP {math.degrees(pose[0]):.0f}°, PIP {math.degrees(pose[1]):.0f}°, CMC {pose[2]:.0%} of range"
