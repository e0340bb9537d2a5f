"""The house imports only downward: each module's imports (function-local ones too) go to its own
layer or a lower one, and no modules import each other round a circle.

The layers, bottom up, are the README's ("The house"): a room may use what lies under it and
never what lies over it, so a newcomer reads the rooms in this order and each makes sense with
only the ones before it.
"""

from __future__ import annotations

import ast
from importlib import resources
from pathlib import Path

PACKAGE = Path(str(resources.files("rimcad")))

LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("base", ("rimcad", "rimcad.__init__", "rimcad.data", "rimcad.errors", "rimcad.units", "rimcad.atomic", "rimcad.png",
              "rimcad.cache", "rimcad.store")),
    ("parameters", ("rimcad.params",)),
    ("skeleton", ("rimcad.skeleton",)),
    ("skins and mechanics", ("rimcad.skins", "rimcad.mechanics")),
    ("meshes", ("rimcad.mesh",)),
    ("margins", ("rimcad.margins",)),
    ("build folder", ("rimcad.folder", "rimcad.output_root")),
    ("CAD", ("rimcad.cad",)),
    ("molds", ("rimcad.molds",)),
    ("model", ("rimcad.sim",)),
    ("slicer", ("rimcad.slicer",)),
    ("outputs", ("rimcad.console", "rimcad.reporting", "rimcad.plates", "rimcad.bom", "rimcad.margins")),
    ("sizing", ("rimcad.sizing",)),
    ("pipeline", ("rimcad.graph", "rimcad.workers", "rimcad.build", "rimcad.check")),
    ("batch", ("rimcad.batch",)),
    ("command line", ("rimcad.cli", "rimcad.__main__")),
)


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        out[".".join(("rimcad", *(parts[:-1] if parts[-1] == "__init__" else parts)))] = path
    return out


def imports_of(path: Path, known: dict[str, Path]) -> set[str]:
    """The package's modules a file imports, anywhere in it (``from rimcad.a import b`` counts
    rimcad.a.b when b is a module, else rimcad.a)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == "rimcad")
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "rimcad":
            for a in node.names:
                full = f"{node.module}.{a.name}"
                out.add(full if full in known else node.module)
    return out


def layer_of(module: str) -> int:
    best = None
    for rank, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and (best is None or len(p) > len(best[1])):
                best = (rank, p)
    if best is None:
        raise KeyError(f"{module} is in no layer: add it to tests/test_layers.py's LAYERS and the README's house")
    return best[0]


def graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    known = modules(root)
    return {m: {i for i in imports_of(p, known) if i != m} for m, p in known.items()}


def uphill(g: dict[str, set[str]]) -> list[str]:
    return sorted(f"{m} ({LAYERS[layer_of(m)][0]}) imports {i} ({LAYERS[layer_of(i)][0]})"
                  for m, deps in g.items() for i in deps if layer_of(i) > layer_of(m))


def circles(g: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected sets of more than one module (Tarjan's algorithm). A package's
    ``__init__`` that re-exports its modules is an edge like any other."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g.get(v, ())):
            if w not in g:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            scc = []
            while True:
                w = stack.pop()
                on.discard(w)
                scc.append(w)
                if w == v:
                    break
            if len(scc) > 1:
                out.append(sorted(scc))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def test_every_module_is_in_a_layer():
    for m in modules():
        layer_of(m)


def test_no_module_imports_uphill():
    assert uphill(graph()) == []


def test_no_import_circle():
    assert circles(graph()) == []


def test_the_walk_finds_an_uphill_import_and_a_circle_put_back(tmp_path):
    """The checks fail on the defects they guard against: a function-local uphill import (the
    skeleton's clearance once took its pose grid from the meshes), and a circle within one layer
    (the pose grid importing the clearance check that imports it)."""
    import shutil

    root = tmp_path / "rimcad"
    shutil.copytree(PACKAGE, root, ignore=shutil.ignore_patterns("__pycache__"))
    clearance = root / "skeleton" / "clearance.py"
    clearance.write_text(clearance.read_text(encoding="utf-8")
                         + "\n\ndef _grid():\n    from rimcad.mesh.interference import check_interference\n",
                         encoding="utf-8")
    poses = root / "skeleton" / "poses.py"
    poses.write_text(poses.read_text(encoding="utf-8")
                     + "\n\ndef _check():\n    from rimcad.skeleton.clearance import check_clearance\n",
                     encoding="utf-8")
    g = graph(root)
    assert uphill(g) == ["rimcad.skeleton.clearance (skeleton) imports rimcad.mesh.interference (meshes)"]
    assert circles(g) == [["rimcad.mesh.interference", "rimcad.skeleton.clearance", "rimcad.skeleton.poses"]]

