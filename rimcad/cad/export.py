"""STEP and STL writers, deterministic to the byte: the same solid gives the same file.

Formats are a registry (format → writer), as trimesh keeps its exporters.
"""

from __future__ import annotations

import re
from pathlib import Path

import cadquery as cq
import numpy as np
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepTools import BRepTools
from OCP.IFSelect import IFSelect_RetDone
from OCP.Interface import Interface_Static
from OCP.ShapeCustom import ShapeCustom
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

from rimcad.cad.readback import brep_measures
from rimcad.mesh.weld import stl_bytes, weld
from rimcad.params.schema import MeshSpec

# STEP's FILE_NAME carries a time stamp and OCCT numbers each PRODUCT per process; a fixed
# stamp and the part's own name keep two builds of one hand identical.
FIXED_STAMP = "2000-01-01T00:00:00"
_STAMP = re.compile(r"(FILE_NAME\('[^']*',)'[^']*'")
_PRODUCT = re.compile(r"PRODUCT\('[^']*',\s*'[^']*'")
# An assembly occurrence, the whole entity: OCCT wraps its line where its id's digits put the
# 72nd column, so a renumbered id must not keep the old id's line breaks.
_NAUO = re.compile(r"NEXT_ASSEMBLY_USAGE_OCCURRENCE\('\d+'([^;]*);")


_ENTITY = re.compile(r"^#(\d+) = ", re.M)
_REF = re.compile(r"#(\d+)")
_STYLE_GROUP = "MECHANICAL_DESIGN_GEOMETRIC_PRESENTATION_REPRESENTATION("


def fixed_header(text: str) -> str:
    """A STEP file's text made reproducible: the time stamp fixed, assembly occurrence ids
    numbered in order of appearance (OCCT counts them per process), and colour styles in a
    canonical order (OCCT writes them in the order of a hash map keyed by memory address)."""
    text = _STAMP.sub(lambda m: f"{m.group(1)}'{FIXED_STAMP}'", text, count=1)
    counter = iter(range(1, 1 << 30))
    # Renumbered and written on one line (the 2nd assembly a process writes counts on from the
    # 1st's ids, and would otherwise differ from the 1st in its line breaks alone).
    text = _NAUO.sub(lambda m: f"NEXT_ASSEMBLY_USAGE_OCCURRENCE('{next(counter)}'{_one_line(m.group(1))};", text)
    return _sorted_styles(text)


def _one_line(entity_text: str) -> str:
    return re.sub(r"\n *", "", entity_text)


def _sorted_styles(text: str) -> str:
    """Sort the trailing colour-style groups by the shape each one styles, and renumber them.

    Each group is one presentation representation followed by its styled item and the chain of
    entities down to the colour; nothing outside the groups refers into them.
    """
    start = text.find(f"= {_STYLE_GROUP}")
    if start < 0:
        return text
    start = text.rfind("\n", 0, start) + 1
    end = text.index("ENDSEC;", start)
    body = text[start:end]
    cuts = [m.start() for m in _ENTITY.finditer(body)] + [len(body)]
    entities = [body[a:b] for a, b in zip(cuts[:-1], cuts[1:])]
    groups: list[list[str]] = []
    for e in entities:
        if _STYLE_GROUP in e or not groups:
            groups.append([])
        groups[-1].append(e)

    def target(group: list[str]) -> int:
        styled = next(e for e in group if "STYLED_ITEM(" in e)
        return int(_REF.findall(styled.split("=", 1)[1])[-1])

    groups.sort(key=target)
    ordered = [e for g in groups for e in g]
    first = min(int(_ENTITY.match(e).group(1)) for e in ordered)
    renumber = {int(_ENTITY.match(e).group(1)): first + i for i, e in enumerate(ordered)}

    def fix(m: re.Match) -> str:
        return f"#{renumber.get(int(m.group(1)), int(m.group(1)))}"

    return text[:start] + "".join(_REF.sub(fix, e) for e in ordered) + text[end:]


def unambiguous_surfaces(shape):
    """The shape with every face on a surface of revolution carried by an exact (rational)
    B-spline patch spanning that face alone.

    A tendon channel's rounded corner is a piece of a sphere made by turning the whole profile
    circle about an axis through its centre; each of the two circles that bound it is the same
    curve half a turn further on. A STEP file carries only the surface and the edges, so a
    reader rebuilding the face's parameter range can take the rest of the sphere instead: OCCT's
    own reader did on 14 of the 20 parts (a 90° corner of π/4 mm² read back as 3π/4, each part
    π/6 or π/2 mm³ larger than written). On a patch that covers the face only, the edges bound
    one region and the file reads back as the solid.
    """
    return ShapeCustom.ConvertToBSpline_s(shape, False, True, False)  # revolutions only


def write_step(solid: cq.Solid, path: Path, name: str, mesh: MeshSpec) -> dict:
    """Write the solid as STEP; returns its :func:`brep_measures`, the reference its read-back
    is checked against."""
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    shape = unambiguous_surfaces(solid.wrapped)
    writer = STEPControl_Writer()
    writer.Transfer(shape, STEPControl_AsIs)
    if writer.Write(str(path)) != IFSelect_RetDone:
        raise RuntimeError(f"STEP export of {name} failed")
    text = fixed_header(path.read_text(encoding="utf-8"))
    text = _PRODUCT.sub(f"PRODUCT('{name}','{name}'", text, count=1)
    path.write_text(text, encoding="utf-8")
    return brep_measures(shape)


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
    path.write_bytes(stl_bytes(*triangulate(solid, mesh)))


WRITERS = {"step": write_step, "stl": write_stl}
