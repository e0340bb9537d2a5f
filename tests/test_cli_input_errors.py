"""End to end: bad input to `rimcad build PARAMS --out DIR` exits 2 with one message on stderr,
no traceback, and leaves DIR exactly as it was.

Every input here fails validation before any CAD work, so no part is built.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from bad_inputs import BAD_INPUT_IDS, BAD_INPUTS, DEFAULT_PARAMS, BadInput

# Every message is bounded (rimcad.errors): a few lines of a terminal, whatever the input.
MESSAGE_LIMIT = 1200

# A guard against a hang, not a timing: what shows that validation stopped the build is that
# nothing was written. The slowest refusal (a hand too short, found by searching the scaled
# hands' limit) takes about 18 s alone, and the suite runs two workers on two cores.
TIMEOUT_S = 180
# Cases also run against an --out folder that does not exist yet: one per stage of validation.
FRESH_OUT_CASES = ("unknown-key", "ratio-given-in-cm", "channel-leaves-thin-wall", "malformed-yaml",
                   "missing-file", "name-300-characters")
SENTINEL_MANIFEST = b'{"hand": "rim_hand", "sentinel": "from an earlier build"}\n'
OLD_MTIME_NS = 1_600_000_000 * 10**9  # set on every prepared entry, so a rewrite shows


def run_rimcad(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """`python -m rimcad ARGS` with text output (undecodable bytes replaced, never an error)."""
    proc = subprocess.run([sys.executable, "-m", "rimcad", *args], cwd=cwd, capture_output=True,
                          timeout=TIMEOUT_S)
    return subprocess.CompletedProcess(proc.args, proc.returncode,
                                       proc.stdout.decode("utf-8", "replace"),
                                       proc.stderr.decode("utf-8", "replace"))


def listing(root: Path) -> dict[str, tuple[str, int, int]] | None:
    """Every entry under root (root included): relative path -> (kind, size, mtime_ns).
    None if root does not exist."""
    if not root.exists():
        return None
    out = {}
    for path in [root, *sorted(root.rglob("*"))]:
        st = path.lstat()
        kind = "dir" if path.is_dir() else "file"
        out[str(path.relative_to(root))] = (kind, st.st_size if kind == "file" else 0, st.st_mtime_ns)
    return out


def populate_out(out: Path) -> dict[str, bytes]:
    """An --out folder holding an earlier build's manifest and other files, all with an old mtime.
    Returns the files' bytes."""
    files = {
        "out/rim_hand/manifest.json": SENTINEL_MANIFEST,
        "out/rim_hand/parts/index_proximal.stl": b"solid sentinel\nendsolid sentinel\n",
        "notes.txt": b"not rimcad's\n",
    }
    for rel, content in files.items():
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_bytes(content)
    for path in sorted([out, *out.rglob("*")], key=lambda p: len(p.parts), reverse=True):
        os.utime(path, ns=(OLD_MTIME_NS, OLD_MTIME_NS))  # deepest first: parents keep the old mtime
    return files


@pytest.fixture
def cwd(tmp_path) -> Path:
    """An empty working folder: the default output root, which must stay empty too."""
    path = tmp_path / "cwd"
    path.mkdir()
    return path


def assert_one_error_message(proc: subprocess.CompletedProcess) -> str:
    """Exit 2, nothing on stdout, no traceback anywhere, exactly one 'rimcad: error:' line on
    stderr and it is the last line. Returns that line."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stdout
    assert "Traceback" not in proc.stderr
    assert proc.stdout.strip() == ""
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("rimcad: error:")]
    assert len(errors) == 1, proc.stderr
    assert lines[-1] == errors[0], proc.stderr
    return errors[0]


def assert_input_error(proc: subprocess.CompletedProcess, case: BadInput, params: Path) -> None:
    """The contract for a bad parameter file: one single-line message naming file and key."""
    message = assert_one_error_message(proc)
    assert proc.stderr.strip() == message, "only the message, nothing else on stderr"
    assert str(params) in message
    if case.key is not None:
        assert f"key '{case.key}'" in message
    if case.got is not None:
        assert f"(got {case.quoted()})" in message
    for text in case.says:
        assert text in message
    assert "allowed: " in message
    assert len(message) <= MESSAGE_LIMIT, len(message)
    assert "SECRET" not in message, "another file's contents"


# --- bad parameter files ----------------------------------------------------------------------

@pytest.mark.parametrize("case", BAD_INPUTS, ids=BAD_INPUT_IDS)
def test_bad_params_leave_existing_out_untouched(case: BadInput, tmp_path, cwd):
    """--out holds an earlier build: exit 2, one message, and every file's bytes and mtime and
    the folder listing are unchanged."""
    params = case.make(tmp_path / "params")
    out = tmp_path / "build"
    files = populate_out(out)
    before = listing(out)

    proc = run_rimcad("build", str(params), "--out", str(out), cwd=cwd)

    assert_input_error(proc, case, params)
    assert listing(out) == before
    for rel, content in files.items():
        assert (out / rel).read_bytes() == content, rel
    assert list(cwd.iterdir()) == [], "nothing written to the working folder"


@pytest.mark.parametrize("case", [c for c in BAD_INPUTS if c.id in FRESH_OUT_CASES],
                         ids=[i for i in BAD_INPUT_IDS if i in FRESH_OUT_CASES])
def test_bad_params_do_not_create_out(case: BadInput, tmp_path, cwd):
    """--out does not exist yet: exit 2, one message, and it still does not exist."""
    params = case.make(tmp_path / "params")
    out = tmp_path / "build"

    proc = run_rimcad("build", str(params), "--out", str(out), cwd=cwd)

    assert_input_error(proc, case, params)
    assert not out.exists()
    assert list(cwd.iterdir()) == []


def test_fresh_out_cases_exist():
    """The representative subset names real cases (a typo would silently skip them)."""
    assert set(FRESH_OUT_CASES) <= set(BAD_INPUT_IDS)


# --- bad arguments ----------------------------------------------------------------------------

BAD_ARGUMENTS = [
    # (id, extra arguments, text the message must quote)
    ("jobs-zero", ["--jobs", "0"], "--jobs"),
    ("jobs-not-an-integer", ["--jobs", "abc"], "'abc'"),
    ("unknown-flag", ["--colour", "red"], "--colour"),
    ("side-unknown", ["--side", "both"], "'both'"),
    ("hand-length-not-a-number", ["--hand-length", "long"], "'long'"),
    ("hand-breadth-in-cm", ["--hand-breadth", "7.8"], "--hand-breadth"),
]


@pytest.mark.parametrize("out_exists", [False, True], ids=["fresh-out", "existing-out"])
@pytest.mark.parametrize("extra, quoted", [a[1:] for a in BAD_ARGUMENTS], ids=[a[0] for a in BAD_ARGUMENTS])
def test_bad_arguments(extra, quoted, out_exists, tmp_path, cwd):
    """With the valid default file but a bad argument: exit 2, one message quoting the bad
    argument, no traceback, nothing written."""
    out = tmp_path / "build"
    if out_exists:
        populate_out(out)
    before = listing(out)

    proc = run_rimcad("build", str(DEFAULT_PARAMS), "--out", str(out), *extra, cwd=cwd)

    message = assert_one_error_message(proc)
    assert quoted in message
    assert listing(out) == before
    assert list(cwd.iterdir()) == []
