"""The hand's poses over its ranges of motion that the clearance and interference checks try."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # (the skeleton imports this module)
    from rimcad.skeleton import Skeleton

POSE_STEPS = 7  # samples per joint across its range, ends included: every 15° for 0–90°


def pose_grid(skeleton: Skeleton, steps: int = POSE_STEPS) -> list[tuple]:
    """Hand poses (finger pose, thumb pose) over the ranges, as Skeleton.frames takes them.

    The fingers' MCP and PIP on a steps × steps grid (DIP follows PIP) with the CMCs neutral,
    then the corners with the rolling CMCs at half and full range; the thumb's ball joint
    straight and tilted to the bearing's limit in eight directions round its cone (flexion and
    abduction together: the bearing limits the shaft's tilt, not each angle apart), each at
    rotation 0 and ±55°, with its MCP and IP straight and fully flexed.
    """
    j = skeleton.spec.joints
    mcp = np.linspace(*np.radians(j["mcp"].rom_deg), steps)
    pip = np.linspace(*np.radians(j["pip"].rom_deg), steps)
    neutral_thumb = ((0.0, 0.0, 0.0), 0.0, 0.0)
    poses = [((float(a), float(b), 0.0), neutral_thumb) for a in mcp for b in pip]
    corners = [(float(a), float(b)) for a in mcp[::steps // 2] for b in pip[::steps // 2]]
    poses += [((a, b, s), neutral_thumb) for s in (0.5, 1.0) for a, b in corners]
    t = skeleton.thumb
    tj = {k: np.radians(v) for k, v in t.rom_deg.items()}
    for cmc in t.bearing_poses():
        for bent in (0, 1):
            poses.append(((0.0, 0.0, 0.0), (cmc, float(tj["mcp"][bent]), float(tj["ip"][bent]))))
    return poses
