"""STEP and STL writers, deterministic to the byte: the same solid gives the same file.

Formats are a registry (format → writer), as trimesh keeps its exporters.
"""

from __future__ import annotations

import re
from pathlib import Path

import cadquery as cq
import numpy as np
import trimesh
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepTools import BRepTools
from OCP.IFSelect import IFSelect_RetDone
from OCP.Interface import Interface_Static
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

from rimcad.mesh.weld import weld
from rimcad.params.schema import MeshSpec

# STEP's FILE_NAME carries a time stamp and OCCT numbers each PRODUCT per process; a fixed
# stamp and the part's own name keep two builds of one hand identical.
FIXED_STAMP = "2000-01-01T00:00:00"
_STAMP = re.compile(r"(FILE_NAME\('[^']*',)'[^']*'")
_PRODUCT = re.compile(r"PRODUCT\('[^']*',\s*'[^']*'")


def write_step(solid: cq.Solid, path: Path, name: str, mesh: MeshSpec) -> None:
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer = STEPControl_Writer()
    writer.Transfer(solid.wrapped, STEPControl_AsIs)
    if writer.Write(str(path)) != IFSelect_RetDone:
        raise RuntimeError(f"STEP export of {name} failed")
    text = path.read_text(encoding="utf-8")
    text = _STAMP.sub(lambda m: f"{m.group(1)}'{FIXED_STAMP}'", text, count=1)
    text = _PRODUCT.sub(f"PRODUCT('{name}','{name}'", text, count=1)
    path.write_text(text, encoding="utf-8")


def triangulate(solid: cq.Solid, mesh: MeshSpec) -> tuple[np.ndarray, np.ndarray]:
    """Welded triangle mesh of a solid, in mm.

    The deflection is absolute (not relative to the part's size), the tessellation cached on
    the shape is cleared first so an earlier one at another tolerance is not reused, and the
    mesher runs serially so the triangles come out in the same order every time.
    """
    BRepTools.Clean_s(solid.wrapped)
    BRepMesh_IncrementalMesh(solid.wrapped, mesh.tolerance_mm, False, mesh.angular_tolerance_rad, False)
    verts, tris = solid.tessellate(mesh.tolerance_mm, mesh.angular_tolerance_rad)
    v = np.array([(p.x, p.y, p.z) for p in verts], dtype=float)
    return weld(v, np.array(tris, dtype=np.int64))


def write_stl(solid: cq.Solid, path: Path, name: str, mesh: MeshSpec) -> None:
    v, f = triangulate(solid, mesh)
    path.write_bytes(trimesh.Trimesh(v, f, process=False).export(file_type="stl"))


WRITERS = {"step": write_step, "stl": write_stl}
