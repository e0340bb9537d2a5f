"""How a rolling joint becomes MuJoCo joints: three hinges, two of them helpers tied to the named one.

A rolling joint with equal radii (eq. 2) moves the distal part B, relative to the proximal part
A, by ``rot_z(θ/2)·translate(2r)·rot_z(θ/2)`` (rimcad.skeleton.rolling.joint_transform): B's
rolling centre swings on a circle of radius 2r about A's to the angle θ/2, and B turns θ.

The model puts three hinges about z in B's body, applied in this order:

1. ``{joint}_roll1`` at Q − D, turning +θ/2,
2. ``{joint}_roll2`` at Q, turning −θ/2,
3. the **named** hinge (``rh_index_pip``) at B's rolling centre, turning θ,

with D the line of centres (A's centre → B's centre, 2r long) and Q the line of centres turned
90° palmar, both in B's rest frame. The first two hinges are the two ends of a parallelogram
whose long side is the line of centres: together they carry B's frame, unturned, round the circle
of radius 2r to the angle θ/2; the named hinge then turns B by θ about its own centre. The product
is exactly the skeleton's joint transform for any Q not along D (checked to 1e-9 when the model
is written); Q sets only where the helper axes sit, and 90° keeps the three axes well apart over
the whole range (they fall in line only at θ = 180°). The helpers hang off the named hinge through
``<equality><joint joint1=helper joint2=named polycoef="0 ±0.5 0 0 0">``, exact and linear, and
the DIP hinge off the PIP hinge the same way (θ_DIP = ⅔ θ_PIP, finger.dip_per_pip).

Why not the paper's two hinges 2r apart, θ/2 each (Faive's model): the named joint must carry the
full angle, and a full-angle hinge added to that pair has to share an axis with one of them (the
scheme in the brief: named and helper coaxial at A's centre). Two coaxial hinges make the mass
matrix singular in their difference, which MuJoCo can only handle with invented armature. Helper
*slides* instead of helper hinges avoid that but fail in MuJoCo: its constraint regulariser adds
the two joints' inverse weights unscaled (m⁻¹ for the slide, rad⁻¹ kg⁻¹ m⁻² for the hinge), so
the slides' equality came out with an effective impedance near 0.6 and slipped millimetres
(measured). Three hinges at distinct, non-collinear axes have neither problem, need no virtual
body with an invented inertia, and A is B's parent, so MuJoCo's parent filter keeps their tangent
rolling surfaces from colliding. The named hinge is B's true rotation relative to A, so a spring
on it is the Nitinol's moment on the joint.

The same scheme serves every rolling joint of the hand: the fingers' MCP, PIP and DIP, the
rolling CMC 4 and 5 (the metacarpal rolling on its seat in the carpal block, the palm being
A), and the thumb's MCP and IP.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rimcad.skeleton.finger import JOINT_SEGMENTS, FingerSkeleton
from rimcad.skeleton.frames import rot_z, translate
from rimcad.skeleton.thumb import THUMB_JOINT_SEGMENTS, ThumbSkeleton

# Helper hinges: name suffix and their angle per unit of the named joint's angle.
HELPERS = (("roll1", 0.5), ("roll2", -0.5))
# The written hinges must reproduce the skeleton's joint to this (mm, and rotation entries).
_EXACT_TOLERANCE = 1e-9
_CHECK_ANGLES_DEG = (-30.0, 0.0, 30.0, 60.0, 90.0, 120.0)


def joint_angle_pose(finger: FingerSkeleton, joint: str, theta_rad: float) -> tuple[float, float]:
    """(mcp, pip) arguments of finger.part_poses that put ``joint`` at ``theta_rad``
    (the DIP is reached through the PIP it follows)."""
    if joint == "mcp":
        return theta_rad, 0.0
    if joint == "pip":
        return 0.0, theta_rad
    return 0.0, theta_rad / finger.dip_per_pip


def relative_pose(finger: FingerSkeleton, joint: str, theta_rad: float) -> np.ndarray:
    """Pose of the joint's distal part in its proximal part's frame, from the skeleton."""
    a, b = JOINT_SEGMENTS[joint]
    poses = finger.part_poses(*joint_angle_pose(finger, joint, theta_rad))
    return np.linalg.inv(poses[a]) @ poses[b]


def thumb_relative_pose(thumb: ThumbSkeleton, joint: str, theta_rad: float) -> np.ndarray:
    """Pose of the thumb joint's distal part in its proximal part's frame, from the skeleton."""
    a, b = THUMB_JOINT_SEGMENTS[joint]
    poses = thumb.part_poses(**{f"{joint}_rad": theta_rad})
    return np.linalg.inv(poses[a]) @ poses[b]


@dataclass(frozen=True)
class RollingHinges:
    """Where one rolling joint's three hinges sit, in the distal part's frame (mm)."""

    finger: str
    joint: str
    radius_mm: float
    anchors_mm: dict[str, np.ndarray]  # helper name or "named" → hinge position
    rest: np.ndarray  # the distal part's neutral pose in the proximal part's frame

    def local_transform(self, theta_rad: float) -> np.ndarray:
        """The distal part's motion from rest that the hinges produce at a joint angle."""
        t = np.eye(4)
        for helper, ratio in HELPERS:
            t = t @ _turn_about(self.anchors_mm[helper], ratio * theta_rad)
        return t @ _turn_about(self.anchors_mm["named"], theta_rad)


def _turn_about(point_mm, angle_rad: float) -> np.ndarray:
    p = np.asarray(point_mm, dtype=float)
    return translate(*p) @ rot_z(angle_rad) @ translate(*(-p))


def _hinges(ray: str, joint: str, radius_mm: float, relative, centre_a_mm) -> RollingHinges:
    """The hinges of one rolling joint whose distal part B has its origin at its rolling centre.

    Args:
        relative: θ → B's pose in the frame of the proximal part A (the skeleton's motion).
        centre_a_mm: A's rolling centre in that same frame.

    Raises:
        ValueError: the skeleton's joint is not the equal-radii rolling joint modelled here.
    """
    rest = relative(0.0)
    centre_a = np.linalg.inv(rest) @ np.array([*centre_a_mm, 1.0])  # A's centre in B's frame
    line = -centre_a[:3]  # D: A's centre → B's centre
    palmar = np.array([-line[1], line[0], 0.0])  # D turned +90° about z (x toward y, palmar)
    anchors = {HELPERS[0][0]: palmar - line, HELPERS[1][0]: palmar, "named": np.zeros(3)}
    hinges = RollingHinges(ray, joint, radius_mm, anchors, rest)
    for deg in _CHECK_ANGLES_DEG:
        theta = math.radians(deg)
        want = np.linalg.inv(rest) @ relative(theta)
        if np.abs(hinges.local_transform(theta) - want).max() > _EXACT_TOLERANCE:
            raise ValueError(f"{ray} {joint}: the skeleton's joint is not an equal-radii rolling joint "
                             f"about z at {deg:g}°; rimcad.sim.hinges cannot model it")
    return hinges


def rolling_hinges(finger: FingerSkeleton, joint: str) -> RollingHinges:
    """The hinges of a finger's MCP, PIP or DIP, checked against the skeleton's own motion."""
    a, _ = JOINT_SEGMENTS[joint]
    centre = (finger.parts[a].distal_end.centre_x_mm, 0.0, 0.0)
    return _hinges(finger.name, joint, finger.radii_mm[joint], lambda t: relative_pose(finger, joint, t), centre)


def cmc_hinges(finger: FingerSkeleton) -> RollingHinges:
    """The hinges of a rolling CMC (Table 2: 4th, 5th): the metacarpal rolls on its seat in the
    carpal block, whose rolling centre lies one radius short of the metacarpal's origin at rest
    (both in the finger's DH frame 0)."""
    rc = finger.cmc_radius_mm
    return _hinges(finger.name, "cmc", rc, lambda t: finger.part_poses(0.0, 0.0, t)["metacarpal"],
                   (finger.carpal_offset_mm - rc, 0.0, 0.0))


def thumb_hinges(thumb: ThumbSkeleton, joint: str) -> RollingHinges:
    """The hinges of the thumb's MCP or IP, checked against the skeleton's own motion."""
    a, _ = THUMB_JOINT_SEGMENTS[joint]
    centre = (thumb.parts[a].distal_end.centre_x_mm, 0.0, 0.0)
    return _hinges(thumb.name, joint, thumb.radii_mm[joint], lambda t: thumb_relative_pose(thumb, joint, t), centre)
