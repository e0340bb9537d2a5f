"""The MJCF names of everything (DESIGN.md §3): bodies, joints, helpers, tendons, the CMC 1's
hinges. Other tools find the hand by these names; how the rolling joints become hinges is
:mod:`rimcad.sim.hinges`.

The thumb's ball-joint CMC 1 is three plain hinges about the bearing's centre
(:data:`CMC_AXES`), named after the skeleton's rotations: flexion, abduction, axial rotation.
The bearing stops a tilt in any direction at the same angle, a cone; two hinges with that limit
each make a square, whose corners tilt further (22.5° at 16° each; a limit MuJoCo's ball joint
would keep, but its single name would break the one-hinge-per-named-angle contract).
"""

from __future__ import annotations

SIDE_PREFIX = {"right": "rh", "left": "lh"}
TENDONS = ("flexion", "lumbrical")
THUMB = "thumb"
# The CMC 1's three rotations about the bearing's centre, in the order ThumbSkeleton.part_poses
# applies them (rot_z(fl) · rot_y(ab) · rot_x(ro)), each about its axis in the thumb's base frame.
# MuJoCo applies a body's hinges in the order they are written, each about its own axis as turned
# by those before it: the same product.
CMC_AXES = (("flexion", (0.0, 0.0, 1.0)), ("abduction", (0.0, 1.0, 0.0)), ("rotation", (1.0, 0.0, 0.0)))


def prefix(side: str) -> str:
    return SIDE_PREFIX[side]


def joint_name(side: str, finger: str, joint: str) -> str:
    return f"{prefix(side)}_{finger}_{joint}"


def helper_name(side: str, finger: str, joint: str, helper: str) -> str:
    return f"{joint_name(side, finger, joint)}_{helper}"


def body_name(side: str, finger: str, segment: str) -> str:
    return f"{prefix(side)}_{finger}_{segment}"


def palm_name(side: str) -> str:
    return f"{prefix(side)}_palm"


def tendon_name(side: str, finger: str, tendon: str) -> str:
    return f"{prefix(side)}_{finger}_{tendon}"


def thumb_cmc_name(side: str, axis: str) -> str:
    """The CMC 1's hinges: ``rh_thumb_cmc_flexion``, ``_abduction``, ``_rotation``, after the
    skeleton's own names for the ball joint's rotations (ThumbSkeleton.cmc_limits_deg, Table 2's
    FL, AB, RO), so a reader of either finds the other."""
    return f"{joint_name(side, THUMB, 'cmc')}_{axis}"
