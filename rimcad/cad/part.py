"""A printed part as a solid: the body from the outline, minus every feature's cutter."""

from __future__ import annotations

import cadquery as cq

from rimcad.cad.carpal import make_carpal
from rimcad.cad.features import cutters
from rimcad.cad.outline import body
from rimcad.skeleton.palm import CarpalGeometry
from rimcad.skeleton.parts import PartGeometry


def make_part(part: PartGeometry | CarpalGeometry) -> cq.Solid:
    """The part in its own frame (mm; the carpal block in the hand frame). Raises RuntimeError
    if the kernel returns anything but one valid solid."""
    if isinstance(part, CarpalGeometry):
        shape = make_carpal(part)
    else:
        shape = body(part).val()
        # One cut per feature: a single cut by many overlapping tools at once returned invalid
        # solids from OCCT 7.9, cutting them in turn does not.
        for tool in cutters(part):
            shape = shape.cut(tool)
    shape = shape.clean() if shape.clean().isValid() else shape
    solids = shape.Solids()
    if len(solids) != 1 or not solids[0].isValid():
        raise RuntimeError(f"{part.name}: the kernel produced {len(solids)} solid(s), valid={shape.isValid()}")
    return solids[0]
