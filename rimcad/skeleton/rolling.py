"""Rolling-contact joints with equal radii (paper eq. 2): the line of centres turns theta/2
while the distal part turns theta, so the joint is two hinges 2r apart, theta/2 each."""

from __future__ import annotations

import numpy as np

from rimcad.skeleton.frames import rot_z, translate


def joint_transform(radius_mm: float, theta_rad: float) -> np.ndarray:
    """From the proximal part's rolling centre to the distal part's rolling centre."""
    return rot_z(theta_rad / 2) @ translate(2 * radius_mm) @ rot_z(theta_rad / 2)


def contact_point(radius_mm: float, theta_rad: float) -> np.ndarray:
    """Contact point in the proximal part's frame, origin at its rolling centre."""
    return np.array([radius_mm * np.cos(theta_rad / 2), radius_mm * np.sin(theta_rad / 2), 0.0])
