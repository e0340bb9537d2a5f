"""Draw one part and write its files: the unit of work a build worker runs."""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

import trimesh

from rimcad.atomic import atomic_path
from rimcad.cad.export import WRITERS
from rimcad.cad.part import make_part
from rimcad.params.schema import MeshSpec
from rimcad.skeleton.parts import PartGeometry


def build_part(part: PartGeometry, mesh: MeshSpec, files: dict[str, Path]) -> dict:
    """Make the solid, write each format atomically, and report what the manifest needs."""
    t0 = time.perf_counter()
    solid = make_part(part)
    t_solid = time.perf_counter() - t0
    digests, written = {}, {}
    for fmt, path in files.items():
        with atomic_path(path) as tmp:
            written[fmt] = WRITERS[fmt](solid, tmp, part.name, mesh)
            digests[fmt] = hashlib.sha256(tmp.read_bytes()).hexdigest()
    stl = trimesh.load_mesh(files["stl"], file_type="stl") if "stl" in files else None
    return {
        "volume_mm3": solid.Volume(),
        "watertight": bool(stl.is_watertight) if stl is not None else None,
        "triangles": int(len(stl.faces)) if stl is not None else None,
        "sha256": digests,
        "brep": written.get("step"),
        "seconds": {"solid": t_solid, "total": time.perf_counter() - t0},
    }
