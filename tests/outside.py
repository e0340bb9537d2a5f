"""The outside programs some tests run on the build's files (Chromium, PrusaSlicer, admesh,
Node.js with the glTF validator). `bash .ci/tools` installs them all and CI runs it; where one
is missing the tests that need it skip, and the skip's reason names that script."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
INSTALL = "bash .ci/tools"
GLTF_VALIDATOR = ROOT / "tests" / "node" / "node_modules" / "gltf-validator"


def need(program: str) -> str:
    """The program's path, or skip the test with the command that installs it."""
    path = shutil.which(program)
    if path is None:
        pytest.skip(f"{program} is not installed: `{INSTALL}` installs it (CI runs it)")
    return path


def need_gltf_validator() -> Path:
    """Node.js and the Khronos glTF validator's package folder, or skip."""
    need("node")
    if not GLTF_VALIDATOR.is_dir():
        pytest.skip(f"the glTF validator is not installed in tests/node: `{INSTALL}` installs it (CI runs it)")
    return GLTF_VALIDATOR
