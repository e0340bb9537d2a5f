"""The build's graph of artifacts (rimcad.graph): an edit to a package's code changes the keys of
exactly the artifacts that run it, and a rebuild after one remakes exactly those."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest
from conftest import ROOT

from rimcad import graph
from rimcad.cache import _modules

PACKAGE = Path(str(resources.files("rimcad")))

# What each package's code is run by, as the design means it (README, "The house"): an edit in the
# package must remake these artifacts and no other. Data tables count as their package's code.
# The pipeline's own modules (build, check, cli, graph, workers, output_root) remake nothing:
# they decide what is made, and a worker only unpacks a task for the module that makes it.
EXPECTED: dict[str, set[str]] = {
    "rimcad": {"assembly", "bom", "casts", "glb", "model", "parts", "plates", "report", "slicing"},
    "atomic": {"assembly", "bom", "casts", "model", "parts", "plates", "report", "slicing"},
    "errors": {"assembly", "bom", "casts", "glb", "model", "parts", "plates", "report", "slicing"},
    "units": {"glb", "model", "report"},
    "png": {"model", "report"},
    "cache": {"plates", "report"},
    "data": {"assembly", "bom", "casts", "glb", "model", "parts", "plates", "report"},
    "params": {"assembly", "bom", "casts", "glb", "model", "parts", "plates", "report"},
    "skeleton": {"bom", "casts", "glb", "model", "parts", "plates", "report"},
    "skins": {"casts", "model"},
    "mechanics": {"model", "report"},
    "mesh": {"assembly", "casts", "glb", "model", "parts", "plates", "report"},
    "margins": set(),
    "folder": {"casts", "model", "plates", "report"},
    "cad": {"assembly", "casts", "parts"},
    "molds": {"casts", "report"},
    "sim": {"model"},
    "slicer": {"bom", "plates", "report", "slicing"},
    "console": {"report"},
    "reporting": {"report"},
    "plates": {"plates"},
    "bom": {"bom"},
    "sizing": set(),
    "output_root": set(),
    "workers": set(),
    "graph": set(),
    "build": set(),
    "check": set(),
    "cli": set(),
    "__main__": set(),
    "store": set(),  # a store holds what the artifacts made; no artifact's code reads it
    "batch": set(),
}


def _package(module: str) -> str:
    return module.split(".")[1] if "." in module else module


def _edit(path: Path) -> str:
    old = path.read_text(encoding="utf-8")
    path.write_text(old + "\n# an edit\n", encoding="utf-8")
    return old


def changed_keys(root: Path) -> dict[str, set[str]]:
    """Per package: the artifacts whose code key changes when any one of its modules (or, for
    rimcad.data, one of its tables) is edited in the copy at ``root``."""
    base = {n: graph.code_key(n, root=root) for n in graph.order()}
    known = _modules(root)
    out: dict[str, set[str]] = {}
    files = [(m, p) for m, p in known.items()] + [("rimcad.data", p) for p in sorted((root / "data").glob("*.csv"))]
    for module, path in files:
        old = _edit(path)
        try:
            now = {n: graph.code_key(n, root=root) for n in graph.order()}
        finally:
            path.write_text(old, encoding="utf-8")
        out.setdefault(_package(module), set()).update(n for n in now if now[n] != base[n])
    return out


@pytest.fixture()
def copy(tmp_path) -> Path:
    dst = tmp_path / "rimcad"
    shutil.copytree(PACKAGE, dst, ignore=shutil.ignore_patterns("__pycache__"))
    return dst


def test_order_puts_each_artifact_after_what_it_reads():
    order = graph.order()
    assert sorted(order) == sorted(a.name for a in graph.ARTIFACTS)
    for a in graph.ARTIFACTS:
        assert all(order.index(r) < order.index(a.name) for r in a.reads), a.name
    loop = (graph.Artifact("a", ("b",), (), (), ""), graph.Artifact("b", ("a",), (), (), ""))
    with pytest.raises(ValueError, match="circle"):
        graph.order(loop)


def test_an_edit_to_each_package_changes_exactly_the_keys_of_what_runs_it(copy):
    """Every package of the house is in the table, and its edit reaches exactly its row: the
    model's key follows the skins' geometry (once a stale-model hole), and no edit to the
    report's or the model's code touches a part."""
    found = changed_keys(copy)
    assert set(found) == set(EXPECTED), "a package was added or removed: give it a row"
    wrong = {p: (sorted(found[p]), sorted(EXPECTED[p])) for p in EXPECTED if found[p] != EXPECTED[p]}
    assert not wrong, wrong


def test_the_table_fails_on_a_dependency_put_in_or_left_out(copy, monkeypatch):
    """The two defects it guards: a module of the model that comes to import the CAD code (the
    model would then rebuild on every CAD edit), and the model's code typed in by hand as its
    mechanics alone (the hole once open: it reads the skins' geometry too)."""
    mjcf = copy / "sim" / "mjcf.py"
    mjcf.write_text(mjcf.read_text(encoding="utf-8") + "\n\ndef _step():\n    from rimcad.cad.export import x\n",
                    encoding="utf-8")
    assert "model" in changed_keys(copy)["cad"]
    monkeypatch.setitem(graph.BY_NAME, "model", graph.Artifact("model", ("parts", "casts"), ("*",),
                                                               ("rimcad.mechanics",), ""))
    assert "model" not in changed_keys(copy)["skins"]


def test_a_rebuild_after_an_edit_to_the_models_code_remakes_the_model_only(build_copy, tmp_path):
    """End to end on a built hand: with one comment added to the model's code (a copy of the
    package on PYTHONPATH), `rimcad build` remakes the model and nothing else, and the model's
    files come out the same."""
    src = tmp_path / "src"
    shutil.copytree(PACKAGE, src / "rimcad", ignore=shutil.ignore_patterns("__pycache__"))
    _edit(src / "rimcad" / "sim" / "objects.py")
    folder = build_copy
    root = folder.parents[1]
    before = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
    code = ("import json, sys, rimcad; from rimcad.build import build; "
            "r = build(sys.argv[1], root=sys.argv[2], jobs=1); print(rimcad.__file__); print(json.dumps(r.made))")
    proc = subprocess.run([sys.executable, "-c", code, str(ROOT / "params" / "rim_hand.yaml"), str(root)],
                          capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(src)}, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    *_, where, made = proc.stdout.strip().splitlines()
    assert Path(where).is_relative_to(src)  # the edited copy ran
    assert json.loads(made) == ["model"]
    after = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
    old, new = ({a["name"]: a for a in m["artifacts"]} for m in (before, after))
    assert old["rim_hand_mjcf"]["cache_key"] != new["rim_hand_mjcf"]["cache_key"]
    assert old["rim_hand_mjcf"]["sha256"] == new["rim_hand_mjcf"]["sha256"]
    assert {n: a.get("cache_key") for n, a in old.items() if n != "rim_hand_mjcf"} == \
           {n: a.get("cache_key") for n, a in new.items() if n != "rim_hand_mjcf"}
