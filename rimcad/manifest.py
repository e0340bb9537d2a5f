"""The build folder's manifest: its file name, and reading one back without trusting it.

rimcad build writes it; rimcad check and rimcad sim read it, from folders that may be damaged
or hostile, so reading checks its shape and that every path it names stays in the folder.
"""

from __future__ import annotations

import json
from pathlib import Path

from rimcad.errors import shorten

MANIFEST = "manifest.json"


# A failed row's detail, cut to this (a garbage file's error can quote megabytes of it).
DETAIL_CHARS = 160


def read_manifest(folder: Path) -> tuple[dict | None, list[dict], list]:
    """The manifest, its artifacts that have the shape a build writes, and a failed row for
    each problem: not JSON, not an object, no params_file inside the folder, an artifact that
    is not an object with a name, a kind and files inside the folder. (None, [], rows) when
    nothing can be checked against it."""
    from rimcad.mesh.validity import Finding  # here: the build imports this module, and never trimesh

    path = folder / MANIFEST
    try:
        manifest = json.loads(path.read_bytes().decode("utf-8"))
    except (OSError, ValueError) as exc:
        return None, [], [Finding("manifest", "manifest readable", False, shorten(f"{MANIFEST}: {exc}", DETAIL_CHARS))]
    if not isinstance(manifest, dict):
        return None, [], [Finding("manifest", "manifest readable", False, f"{MANIFEST} holds a {type(manifest).__name__}, "
                                                                       "not an object")]
    rows = []
    params = manifest.get("params_file")
    if not (isinstance(params, str) and inside_folder(params)):
        # Never read a file outside the folder ('params_file: /etc/passwd'), nor quote one.
        rows.append(Finding("manifest", "params_file inside the folder", False,
                            f"params_file is {shorten(repr(params), 80)}; a path relative to the folder expected"))
    entries = manifest.get("artifacts")
    if not isinstance(entries, list):
        rows.append(Finding("manifest", "artifacts listed", False,
                            f"artifacts is a {type(entries).__name__}, a list expected"))
        entries = []
    good = []
    for i, entry in enumerate(entries):
        why = _artifact_shape(entry)
        if why:
            rows.append(Finding("manifest", f"artifact {i} well formed", False, why))
        else:
            good.append(entry)
    if rows and any(r.check in ("params_file inside the folder", "artifacts listed") for r in rows):
        return None, [], rows
    return manifest, good, rows


def inside_folder(rel: str, up: int = 0) -> bool:
    """``rel`` is a relative path that stays inside the folder, or inside the folder ``up``
    levels above it (a build's molds are in molds/<hand>/, beside out/<hand>/)."""
    p = Path(rel)
    if not rel or p.is_absolute():
        return False
    depth = 0
    for i, part in enumerate(p.parts):
        depth += -1 if part == ".." else 0 if part == "." else 1
        if depth < -up or (part == ".." and i >= up):
            return False
    return True


def _artifact_shape(entry: object) -> str | None:
    """None when ``entry`` is an artifact as a build writes one, else what is wrong."""
    if not isinstance(entry, dict):
        return f"a {type(entry).__name__} ({shorten(repr(entry), 60)}), an object expected"
    for key in ("name", "kind"):
        if not isinstance(entry.get(key), str):
            return f"its {key} is {shorten(repr(entry.get(key)), 60)}, text expected"
    files = entry.get("files")
    if not isinstance(files, dict) or not all(isinstance(k, str) and isinstance(v, str) for k, v in files.items()):
        return f"{entry['name']}: its files are {shorten(repr(files), 60)}, a map of format to path expected"
    outside = [v for v in files.values() if not inside_folder(v, up=2)]  # the output root holds out/ and molds/
    if outside:
        return f"{entry['name']}: a file outside the folder ({shorten(repr(outside[0]), 60)})"
    if not isinstance(entry.get("sha256", {}), dict):
        return f"{entry['name']}: its sha256 is {shorten(repr(entry['sha256']), 60)}, a map expected"
    return None
