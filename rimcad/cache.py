"""What an artifact's cache key says of the code that makes it.

The source of the modules an artifact runs and of every rimcad module they import, followed
from their import statements (function-local ones too) rather than listed by hand: a list typed
in goes stale (the model's once left out the skins' geometry, which it reads from
``rimcad.molds``, so an edit there kept an old model). Read as files, without importing them
(importing rimcad.cad would load the CAD kernel, rimcad.sim MuJoCo).
"""

from __future__ import annotations

import hashlib
import re
from functools import lru_cache
from importlib import resources
from pathlib import Path

# ``from rimcad.a.b import c, d`` (parenthesised over lines or not); the project has no other
# form of import of its own modules (no relative or dynamic ones; a test holds it to that).
_FROM = re.compile(r"^[ \t]*from[ \t]+(rimcad(?:\.\w+)*)[ \t]+import[ \t]+(\([^)]*\)|[^\n]*)", re.M)


def _modules(root: Path) -> dict[str, Path]:
    """Every module of the package under ``root`` by its dotted name (a package by its
    ``__init__.py``)."""
    out = {}
    for path in root.rglob("*.py"):
        parts = path.relative_to(root).with_suffix("").parts
        out[".".join(("rimcad", *(parts[:-1] if parts[-1] == "__init__" else parts)))] = path
    return out


def imports(source: str) -> set[str]:
    """The rimcad modules a source file imports: each ``from`` module, and each name imported
    from it that is itself a module (``from rimcad.molds import palm_mold``)."""
    out = set()
    for module, names in _FROM.findall(source):
        out.add(module)
        # (A word of a comment among the names can only add a module that does not exist.)
        out.update(f"{module}.{name}" for name in re.findall(r"\w+", names) if name != "as")
    return out


def _given(known: dict[str, Path], module: str) -> list[str]:
    """A module named by an artifact: itself, or, a package, it and every module in it."""
    if module not in known:
        raise KeyError(f"no module {module} in the package")
    if known[module].name != "__init__.py":
        return [module]
    return [m for m in known if m == module or m.rsplit(".", 1)[0] == module]


@lru_cache(maxsize=None)
def _imports_of(path: str, mtime_ns: int) -> frozenset[str]:
    """:func:`imports` of a file, read once per process while it is unchanged."""
    return frozenset(imports(Path(path).read_text(encoding="utf-8")))


def closure(*modules: str, root: Path | None = None) -> dict[str, Path]:
    """Every source file the modules run, by module name: a package given here stands for all
    its modules; then, transitively, every rimcad module they import (a package imported stands
    for its ``__init__.py``), and every package above a module run (importing rimcad.a.b runs
    rimcad/__init__.py and rimcad/a/__init__.py first)."""
    known = _modules(Path(root) if root is not None else Path(str(resources.files("rimcad"))))
    todo = [m for given in modules for m in _given(known, given)]
    found: dict[str, Path] = {}
    while todo:
        module = todo.pop()
        if module in found or module not in known:
            continue  # seen, or a name imported from a module rather than a module
        found[module] = known[module]
        todo += sorted(_imports_of(str(known[module]), known[module].stat().st_mtime_ns))
        todo += [module.rsplit(".", k)[0] for k in range(1, module.count(".") + 1)]
    return found


@lru_cache(maxsize=None)
def _cached(modules: tuple[str, ...]) -> str:
    return code_digest(*modules, root=None, cached=False)


def code_digest(*modules: str, root: Path | None = None, cached: bool = True) -> str:
    """A hash of the source of :func:`closure`'s files, names and bytes, and of the files that
    are not Python beside a package's ``__init__.py`` in it (rimcad/data's tables and the
    slicer's profile, the report's viewer.js): code reads them as it reads its own source.
    Cached per process for the installed package (its files do not change while a build runs)."""
    if cached and root is None:
        return _cached(modules)
    h = hashlib.sha256()
    for module, path in sorted(closure(*modules, root=root).items()):
        h.update(module.encode())
        h.update(path.read_bytes())
        if path.name == "__init__.py":
            for data in sorted(p for p in path.parent.iterdir() if p.is_file() and p.suffix not in (".py", ".pyc")):
                h.update(data.name.encode())
                h.update(data.read_bytes())
    return h.hexdigest()


def file_sha256(path: Path) -> str | None:
    """The file's sha256, or None when it is not there."""
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except FileNotFoundError:
        return None


def reusable(entry: dict | None, key: str, folder: Path, formats: tuple[str, ...] | None = None,
             key_field: str = "cache_key") -> bool:
    """A previous build's artifact (its manifest entry) can stand for this build's: it was made
    under this key and every file it lists (or those of ``formats``) still has the hash it
    recorded. An entry that lists no file stands for nothing."""
    if not entry or entry.get(key_field) != key:
        return False
    files = {fmt: rel for fmt, rel in entry.get("files", {}).items() if formats is None or fmt in formats}
    if not files or (formats is not None and set(files) != set(formats)):
        return False
    return all(file_sha256(Path(folder) / rel) == entry.get("sha256", {}).get(fmt) for fmt, rel in files.items())
