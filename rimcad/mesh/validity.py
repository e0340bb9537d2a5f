"""Mesh validity: closed, consistently wound, one shell, positive volume, accepted by manifold3d."""

from __future__ import annotations

from dataclasses import dataclass

import manifold3d
import numpy as np
import trimesh

# The STL's volume may differ from the B-rep's by the chordal error of the tessellation;
# 1 % is the bar set for the build (issue: four finger rays, item 7).
VOLUME_TOLERANCE = 0.01


@dataclass(frozen=True)
class Finding:
    artifact: str
    check: str
    ok: bool
    detail: str
    skipped: bool = False  # not run (a missing outside program): fails nothing, passes nothing


def load_stl(path) -> trimesh.Trimesh:
    # process=True merges identical vertices, so shared edges are recognised as such.
    return trimesh.load_mesh(path, file_type="stl", process=True)


def to_manifold(mesh: trimesh.Trimesh) -> manifold3d.Manifold:
    """The mesh as a Manifold. Raises ValueError naming manifold3d's reason when it refuses the
    mesh (manifold3d 4 raises on a mesh that is not manifold; earlier releases return a status)."""
    try:
        solid = manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.asarray(mesh.vertices, dtype=np.float32),
                                                    tri_verts=np.asarray(mesh.faces, dtype=np.uint32)))
    except manifold3d.ManifoldError as exc:
        raise ValueError(str(exc)) from None
    if solid.status() != manifold3d.Error.NoError:
        raise ValueError(str(solid.status()).split(".")[-1])
    return solid


def manifold_status(mesh: trimesh.Trimesh) -> str | None:
    """None when manifold3d accepts the mesh, else its reason."""
    if not len(mesh.faces):
        return "empty"
    try:
        to_manifold(mesh)
    except ValueError as exc:
        return str(exc)
    return None


def check_mesh(name: str, mesh: trimesh.Trimesh, expected_volume_mm3: float | None) -> list[Finding]:
    out = [Finding(name, "watertight", bool(mesh.is_watertight), f"{len(mesh.faces)} triangles"),
           Finding(name, "consistent winding", bool(mesh.is_winding_consistent), "")]
    shells = int(mesh.body_count) if len(mesh.faces) else 0  # vertex-connected pieces
    out.append(Finding(name, "one shell", shells == 1, f"{shells} shell(s)"))
    volume = float(mesh.volume) if len(mesh.faces) else 0.0
    out.append(Finding(name, "positive volume", volume > 0, f"{volume:.1f} mm³"))
    if expected_volume_mm3:
        err = abs(volume - expected_volume_mm3) / expected_volume_mm3
        out.append(Finding(name, "volume matches manifest", err <= VOLUME_TOLERANCE,
                           f"{volume:.1f} vs {expected_volume_mm3:.1f} mm³ ({err:.2%}, limit {VOLUME_TOLERANCE:.0%})"))
    refused = manifold_status(mesh)
    out.append(Finding(name, "manifold3d accepts", refused is None, refused or "NoError"))
    return out
