"""Every README example runs as written, and the quick start matches what CI runs."""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
import sys

from conftest import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README, flags=re.S)


def test_quick_start_commands_are_the_ones_ci_runs():
    commands = [b.strip() for b in _blocks("sh")[:2]]
    build_cmd, test_cmd = commands
    assert build_cmd == "python3 -m venv .venv && .venv/bin/pip install -c constraints.txt . && .venv/bin/rimcad build"
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert test_cmd in ci  # CI runs the README's test command word for word


def test_usage_examples_run(tmp_path, built):
    """The `rimcad ...` lines of the README's examples, run in a fresh folder with params/. The
    default hand's output folder starts as the session's cold build (its cold build is tested
    there), so the example's own `rimcad build` of it rebuilds what the session left."""
    shutil.copytree(ROOT / "params", tmp_path / "params")
    shutil.copytree(built.out_dir, tmp_path / "build" / "out" / built.spec.name)
    shutil.copytree(built.molds_dir, tmp_path / "build" / "molds" / built.spec.name)
    lines = [line for block in _blocks("sh")[2:] for line in block.splitlines() if line.startswith("rimcad ")]
    assert lines, "the README shows no rimcad example"
    # The batch's examples build many hands, on clusters: tests/test_batch.py runs them as written.
    lines = [line for line in lines if not line.startswith("rimcad batch ")]
    for line in lines:
        args = shlex.split(line)[1:]
        proc = subprocess.run([sys.executable, "-m", "rimcad", *args], cwd=tmp_path, capture_output=True, text=True)
        assert proc.returncode == 0, f"{line}\n{proc.stdout}\n{proc.stderr}"
    assert (tmp_path / "build" / "out" / "rim_hand" / "manifest.json").is_file()
    # The build after rimcad sim shows the simulation's results in the report.
    report = (tmp_path / "build" / "out" / "rim_hand" / "report.html").read_text(encoding="utf-8")
    assert 'id="sim-results"' in report and 'id="sim-missing"' not in report
    # The sizing walkthrough's hand: a left hand, built from its scaled parameters.
    from rimcad.sizing import load_hand

    sized = tmp_path / "build" / "out" / "small_left_hand"
    manifest = json.loads((sized / "manifest.json").read_text(encoding="utf-8"))
    assert (manifest["hand"], manifest["side"]) == ("small_left_hand", "left")
    assert load_hand(sized / manifest["params_file"]) == load_hand(tmp_path / "params" / "small_left_hand.yaml")
    # Its mirrored parts are sound meshes (the whole `rimcad check` runs on the default build).
    from rimcad.mesh.validity import check_mesh, load_stl

    parts = [a for a in manifest["artifacts"] if a["kind"] == "part"]
    assert len(parts) == 20
    for a in parts:
        found = check_mesh(a["name"], load_stl(sized / a["files"]["stl"]), a["volume_mm3"])
        assert all(f.ok for f in found), [f for f in found if not f.ok]


def test_error_example_prints_what_the_readme_says(tmp_path):
    """The README's bad-input example: the same command gives the same message and exit 2."""
    block = next(b for b in _blocks("text") if b.startswith("$ rimcad"))
    first, *rest = block.strip().splitlines()
    expected = " ".join(line.strip() for line in rest)
    params = (ROOT / "params" / "rim_hand.yaml").read_text(encoding="utf-8")
    # The example's file: the paper's hand with the index PIP section 5 mm high.
    bad = re.sub(r"(  index:\n(?:    .*\n)*?    height_mm: \{base: 10\.0, mcp: 16\.0, pip: )11\.0", r"\g<1>5", params)
    assert bad != params
    (tmp_path / "my_hand.yaml").write_text(bad, encoding="utf-8")
    args = shlex.split(first[2:])[1:]
    proc = subprocess.run([sys.executable, "-m", "rimcad", *args], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip() == expected
    assert sorted(p.name for p in tmp_path.iterdir()) == ["my_hand.yaml"]


def test_new_parameter_example_is_one_declaration():
    """The developer notes' new parameter: its declaration (the README's Python block, run as
    written) is read from the YAML block, refused out of its bounds or missing with its key, its
    value and its bounds, dumped back, and has a scaling rule, with nothing else written."""
    import yaml

    from rimcad.errors import InputError
    from rimcad.params import load, schema, tree

    block = next(b for b in _blocks("python") if "param(" in b)
    names = {"dataclass": schema.dataclass, "param": schema.param}
    exec(block, names)  # noqa: S102 (the README's own text)
    cls = names["TendonSpec"]
    given = yaml.safe_load(next(b for b in _blocks("yaml") if "exit_chamfer_mm" in b))
    r = load._Reader("my_hand.yaml")
    spec = tree.read(r, cls, given["tendon"], "tendon", {})
    assert spec.exit_chamfer_mm == given["tendon"]["exit_chamfer_mm"]
    assert tree.dump(spec) == given["tendon"]
    for node, problem in (({"exit_chamfer_mm": 5}, "out of range (got 5); allowed: > 0 mm and ≤ 2 mm"),
                          ({}, "missing key")):
        try:
            tree.read(r, cls, node, "tendon", {})
        except InputError as exc:
            assert exc.key == "tendon.exit_chamfer_mm" and problem in str(exc), str(exc)
        else:
            raise AssertionError(f"{node} was read")
    assert [(key, p.scale) for key, p in tree.parameters(cls, "tendon")] == [("tendon.exit_chamfer_mm", "fixed")]
