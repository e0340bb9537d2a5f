"""The code in an artifact's cache key is found from the imports, not typed in: an edit to any
module an artifact runs, however deep in its imports, changes its key, and an edit elsewhere
does not."""

from __future__ import annotations

import re
import shutil
from importlib import resources
from pathlib import Path

import pytest

from rimcad.cache import closure, code_digest, imports

PACKAGE = Path(str(resources.files("rimcad")))


@pytest.fixture()
def copy(tmp_path) -> Path:
    dst = tmp_path / "rimcad"
    shutil.copytree(PACKAGE, dst, ignore=shutil.ignore_patterns("__pycache__"))
    return dst


def _edit(root: Path, module: str) -> None:
    path = root.joinpath(*module.split(".")[1:]).with_suffix(".py")
    path.write_text(path.read_text(encoding="utf-8") + "\n# an edit\n", encoding="utf-8")


KEYS = {"model": ("rimcad.sim",), "casts": ("rimcad.molds.artifact",),
        "report": ("rimcad.reporting",)}


def _keys(root: Path) -> dict[str, str]:
    return {name: code_digest(*modules, root=root) for name, modules in KEYS.items()}


def test_the_models_key_follows_the_skins_geometry_code(copy):
    """The hole this closed: the model's skin pieces come from rimcad.skins.sleeve and
    rimcad.skins.palm, which its key once left out. An edit there changes the model's key and
    the casts'; an edit to the HTML report's page changes the report's key alone."""
    before = _keys(copy)
    _edit(copy, "rimcad.skins.palm")
    after = _keys(copy)
    assert after["model"] != before["model"] and after["casts"] != before["casts"]
    _edit(copy, "rimcad.reporting.page")
    again = _keys(copy)
    assert again["report"] != after["report"]
    assert (again["model"], again["casts"]) == (after["model"], after["casts"])


def test_a_function_local_import_counts():
    """rimcad.sim reaches the skins' geometry through its imports; the casts reach the CAD
    kernel's STEP writer through a function-local import in molds/artifact.py; an import
    inside a function, over several lines, with a comment and an alias, is read."""
    assert {"rimcad.skins.sleeve", "rimcad.skins.palm"} <= set(closure("rimcad.sim"))
    assert {"rimcad.cad.export", "rimcad.cad.skin"} <= set(closure("rimcad.molds.artifact"))
    source = 'def f():\n    from rimcad.skins import (\n        palm,  # a comment\n        sleeve as sl,\n    )\n'
    assert {"rimcad.skins", "rimcad.skins.palm", "rimcad.skins.sleeve"} <= imports(source)


def test_the_package_imports_its_own_modules_only_in_the_form_the_scan_reads():
    """No `import rimcad.x`, no relative import, no importlib: each would be an import the scan
    does not see, and a stale cache."""
    hidden = re.compile(r"^\s*(import\s+rimcad\b|from\s+\.)|import_module\(|__import__\(", re.M)
    found = [str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py") if hidden.search(p.read_text(encoding="utf-8"))]
    assert found == []
    with pytest.raises(KeyError, match="rimcad.nowhere"):
        closure("rimcad.nowhere")


def test_a_previous_artifact_stands_only_with_its_key_and_every_files_hash(tmp_path):
    from rimcad.cache import file_sha256, reusable

    (tmp_path / "a.stl").write_bytes(b"solid")
    (tmp_path / "a.step").write_bytes(b"ISO-10303-21;")
    entry = {"cache_key": "k", "files": {"stl": "a.stl", "step": "a.step"},
             "sha256": {"stl": file_sha256(tmp_path / "a.stl"), "step": file_sha256(tmp_path / "a.step")}}
    assert reusable(entry, "k", tmp_path)
    assert not reusable(entry, "other", tmp_path) and not reusable(None, "k", tmp_path)
    assert not reusable({**entry, "files": {}}, "k", tmp_path)  # lists nothing: stands for nothing
    (tmp_path / "a.step").write_bytes(b"edited")
    assert not reusable(entry, "k", tmp_path)
    assert reusable(entry, "k", tmp_path, formats=("stl",))  # the STL alone still stands
    assert not reusable(entry, "k", tmp_path, formats=("glb",))  # a format it does not list
    assert not reusable({**entry, "glb_cache_key": "g"}, "k", tmp_path, formats=("stl",), key_field="glb_cache_key")
    (tmp_path / "a.stl").unlink()
    assert not reusable(entry, "k", tmp_path, formats=("stl",))
