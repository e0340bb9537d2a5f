"""STEP and STL writers, deterministic to the byte: the same solid gives the same file.

Formats are a registry (format → writer), as trimesh keeps its exporters.
"""

from __future__ import annotations

import re
from pathlib import Path

import cadquery as cq
from OCP.BRepTools import BRepTools
from OCP.IFSelect import IFSelect_RetDone
from OCP.Interface import Interface_Static
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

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


def write_stl(solid: cq.Solid, path: Path, name: str, mesh: MeshSpec) -> None:
    # Tolerances are absolute millimetres (relative=False); the cached tessellation is cleared
    # first so a previous export's mesh is not reused at another tolerance.
    BRepTools.Clean_s(solid.wrapped)
    solid.exportStl(str(path), mesh.tolerance_mm, mesh.angular_tolerance_rad, ascii=False, relative=False,
                    parallel=False)


WRITERS = {"step": write_step, "stl": write_stl}
