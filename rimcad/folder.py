"""The build folder: where each file lives, and reading its manifest back without trusting it.

This is the contract other tools rely on (DESIGN.md): an output root holds ``out/<hand>/`` and
``molds/<hand>/``; a hand's folder holds its manifest, the resolved parameters, ``parts/``,
``assembly/``, ``plates/``, ``sim/`` and the report. rimcad build writes it; rimcad check and
rimcad sim read it, from folders that may be damaged or hostile, so reading checks the
manifest's shape and that every path it names stays in the folder.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from rimcad.errors import shorten

OUT_DIR = "out"  # the output root's folder of hands: out/<hand>/
MOLDS_DIR = "molds"  # and of their mold sets and skins: molds/<hand>/
MANIFEST = "manifest.json"
PARAMS_FILE = "params.resolved.yaml"
PARTS_DIR = "parts"
ASSEMBLY_DIR = "assembly"
PLATES_DIR = "plates"
BOM_FILE = "bom.csv"
REPORT_FILE = "report.html"
SIM_DIR = "sim"
HAND_FILE = "rim_hand.xml"  # in sim/: the hand's MJCF; scene.xml includes it
SCENE_FILE = "scene.xml"
RENDER_DIR = "renders"  # what rimcad sim writes beside sim/: its pictures and its results
SIM_RESULTS = f"{RENDER_DIR}/sim_checks.json"


def output_dirs(root: str | Path | None, hand: str) -> tuple[Path, Path]:
    """A hand's folder and its molds' folder under the output root (default: here)."""
    base = Path(root) if root is not None else Path.cwd()
    return base / OUT_DIR / hand, base / MOLDS_DIR / hand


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


def check_files(folder: Path, name: str, entry: dict):
    """An artifact's files against the manifest's hashes, and its STL's validity. Returns the
    findings and the STL as a Manifold when the mesh is itself sound (it then takes part in the
    geometric checks even if it disagrees with the manifest, which is reported on its own)."""
    from rimcad.mesh.validity import Finding, check_mesh, load_stl, to_manifold  # as read_manifest

    out = []
    for fmt, rel in entry["files"].items():
        f = folder / rel
        if not f.is_file():
            out.append(Finding(name, f"{fmt} file present", False, f"{rel} is missing"))
            continue
        digest = hashlib.sha256(f.read_bytes()).hexdigest()
        out.append(Finding(name, f"{fmt} file unchanged", digest == entry.get("sha256", {}).get(fmt),
                           f"{rel} matches the manifest's sha256"))
    stl = folder / entry["files"].get("stl", "")
    if not stl.is_file():
        return out, None
    try:
        mesh = load_stl(stl)
    except Exception as exc:  # noqa: BLE001 -- a truncated or garbage file, whatever trimesh makes of it
        return out + [Finding(name, "stl readable", False, shorten(f"{entry['files']['stl']}: {exc}", DETAIL_CHARS))], None
    found = check_mesh(name, mesh, entry.get("volume_mm3"))
    sound = all(x.ok for x in found if x.check in ("watertight", "manifold3d accepts", "one shell"))
    return out + found, to_manifold(mesh) if sound else None
