"""Shared fixtures: the default hand is built once per test run.

The suite runs on pytest-xdist's workers (pyproject's addopts); they share that one build."""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_PARAMS = ROOT / "params" / "rim_hand.yaml"

# Slicing every plate costs about a minute of CPU a cold build: the suite's other builds and the
# commands its tests run (inherited by their subprocesses) leave it off, and the session build,
# which the slicer's tests read, slices (rimcad.slicer.PROGRAM_ENV).
os.environ["RIMCAD_SLICER"] = ""


@contextlib.contextmanager
def slicing_on():
    """The slicer as a user has it (prusa-slicer on the PATH, if installed) for this block."""
    os.environ.pop("RIMCAD_SLICER", None)
    try:
        yield
    finally:
        os.environ["RIMCAD_SLICER"] = ""


@pytest.fixture(scope="session")
def default_spec():
    from rimcad.params import load_hand

    return load_hand(DEFAULT_PARAMS)


@pytest.fixture(scope="session")
def skeleton(default_spec):
    from rimcad.skeleton import build_skeleton

    return build_skeleton(default_spec)


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    """A cold build of the default hand (every part made by worker processes), read-only to
    the tests. Under pytest-xdist the first worker to ask makes it in the run's shared temp
    folder while the others wait on a lock; each of them then gets it through a no-op
    rebuild, which finds every artifact in place and touches nothing."""
    from rimcad.build import build

    shared = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        shared = shared.parent  # the run's folder, above each worker's own
    with open(shared / "build.lock", "w") as lock, slicing_on():
        fcntl.flock(lock, fcntl.LOCK_EX)
        return build(DEFAULT_PARAMS, root=shared / "build", jobs=2)


@pytest.fixture
def build_copy(built, tmp_path):
    """A private copy of the session build (and its molds), to damage or rebuild."""
    dst = tmp_path / "out" / built.spec.name
    shutil.copytree(built.out_dir, dst)
    shutil.copytree(built.molds_dir, tmp_path / "molds" / built.spec.name)
    return dst
