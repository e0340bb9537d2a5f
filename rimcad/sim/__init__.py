"""The MuJoCo model of the hand and its simulation checks.

- :mod:`rimcad.sim.scheme`: how a rolling joint becomes MuJoCo joints; the MJCF names.
- :mod:`rimcad.sim.mjcf`: ``write_sim(build_dir)`` writes ``sim/rim_hand.xml`` and ``sim/scene.xml``.
- :mod:`rimcad.sim.checks`: ``run_checks(build_dir)`` simulates the written model against the skeleton.
"""

from __future__ import annotations

from pathlib import Path

from rimcad.sim.mjcf import write_sim


def run_checks(build_dir: Path, experiments: bool = True):
    """The simulation checks of a build folder (see :mod:`rimcad.sim.checks`); without the
    palm experiments if not ``experiments``."""
    from rimcad.sim.checks import run_checks as _run

    return _run(build_dir, experiments)


__all__ = ["run_checks", "write_sim"]
