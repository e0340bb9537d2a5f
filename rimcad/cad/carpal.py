"""The carpal block: every ray's seat placed by its frame, merged, then every seat's features
cut (after the merge, so no seat's body fills a neighbour's channel), then its wrist end cut
flat at the skeleton's ``wrist_x_mm``."""

from __future__ import annotations

import cadquery as cq
import numpy as np
from OCP.gp import gp_Trsf

from rimcad.cad.features import cutters
from rimcad.cad.outline import body
from rimcad.skeleton.palm import CarpalGeometry


def _placed(shape: cq.Shape, frame: np.ndarray) -> cq.Shape:
    t = gp_Trsf()
    t.SetValues(*(float(v) for v in frame[:3].ravel()))
    return shape.moved(cq.Location(t))


def make_carpal(carpal: CarpalGeometry) -> cq.Shape:
    frames = carpal.frames()
    solid = None
    for finger, _, seat in carpal.seats:
        piece = _placed(body(seat).val(), frames[finger])
        solid = piece if solid is None else solid.fuse(piece)
    solid = solid.clean()
    for finger, _, seat in carpal.seats:
        for tool in cutters(seat):
            solid = solid.cut(_placed(tool, frames[finger]))
    bb = solid.BoundingBox()
    reach = 2 * max(bb.xlen, bb.ylen, bb.zlen)
    proximal = cq.Solid.makeBox(reach, 2 * reach, 2 * reach,
                                cq.Vector(carpal.wrist_x_mm - reach, bb.center.y - reach, bb.center.z - reach))
    return solid.cut(proximal).clean()
