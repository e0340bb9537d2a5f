"""Make one skin and its mold set and write their files: the unit of work a build worker runs."""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

import manifold3d
import numpy as np

from rimcad.atomic import atomic_path
from rimcad.mesh.weld import stl_bytes as mesh_stl_bytes
from rimcad.molds.checks import cavity
from rimcad.skins.sleeve import SleeveGeometry
from rimcad.molds.pieces import Piece, sleeve_mold, sleeve_skin
from rimcad.params.schema import MeshSpec, MoldSpec


def stl_bytes(solid: manifold3d.Manifold) -> bytes:
    m = solid.to_mesh()
    return mesh_stl_bytes(np.asarray(m.vert_properties, dtype=float)[:, :3], np.asarray(m.tri_verts))


def _facets(stl: bytes) -> int:
    """The facet count a binary STL declares (after its 80-byte header): the file's triangles,
    which the sliver clean-up may make fewer than the Manifold's."""
    return int.from_bytes(stl[80:84], "little")


def _write(path: Path, data: bytes) -> str:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return hashlib.sha256(data).hexdigest()


def make_cast(geom, mold: MoldSpec) -> tuple[manifold3d.Manifold, list[Piece]]:
    if isinstance(geom, SleeveGeometry):
        skin, outer = sleeve_skin(geom)
        return skin, sleeve_mold(geom, mold, outer)
    from rimcad.molds.palm_mold import palm_cast

    return palm_cast(geom, mold)


def build_cast(geom, mold: MoldSpec, mesh: MeshSpec, skin_files: dict[str, Path],
               mold_files: dict[str, Path]) -> dict:
    """The skin (STL from the mesh the molds are cut with; STEP from the B-rep where there is
    one) and every mold piece (STL), each written atomically."""
    t0 = time.perf_counter()
    skin, pieces = make_cast(geom, mold)
    out: dict = {"skin": {"sha256": {}}, "pieces": {}}
    if "step" in skin_files:
        from rimcad.cad.export import write_step
        from rimcad.cad.skin import make_sleeve

        solid = make_sleeve(geom)
        with atomic_path(skin_files["step"]) as tmp:
            out["skin"]["brep"] = write_step(solid, tmp, geom.name, mesh)
            out["skin"]["sha256"]["step"] = hashlib.sha256(tmp.read_bytes()).hexdigest()
        out["skin"]["volume_mm3"] = solid.Volume()
    else:
        out["skin"]["volume_mm3"] = skin.volume()
    data = stl_bytes(skin)
    out["skin"]["sha256"]["stl"] = _write(skin_files["stl"], data)
    out["skin"]["triangles"] = _facets(data)
    out["skin"]["watertight"] = skin.status() == manifold3d.Error.NoError
    volume, overfill = cavity(skin, {p.name: (p.solid, p.pull) for p in pieces}, [f for p in pieces if p.role == "palmar" for f in p.feeders])
    out["skin"]["overfill_mm3"] = overfill
    for p in pieces:
        data = stl_bytes(p.solid)
        out["pieces"][p.name] = {
            "role": p.role, "pull": list(p.pull), "volume_mm3": p.solid.volume(), "triangles": _facets(data),
            "watertight": p.solid.status() == manifold3d.Error.NoError,
            "sha256": {"stl": _write(mold_files[p.name], data)},
            "feeders": [{"kind": f.kind, "start": list(f.start), "end": list(f.end), "diameter_mm": f.diameter_mm}
                        for f in p.feeders]}
    if geom.kind == "palm":
        from rimcad.molds.palm_mold import pocket_volume, seal_volume

        out["skin"]["air_pocket_mm3"] = pocket_volume(geom)
        out["skin"]["seal_mm3"] = seal_volume(geom)
    out["seconds"] = time.perf_counter() - t0
    return out
