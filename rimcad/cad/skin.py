"""A sleeve skin as a B-rep: the same ruled loft of polygon sections that
:mod:`rimcad.skins.sleeve` lays out, less its cavity, for the STEP file (and its exact volume).
The molds are cut with the skin's triangle mesh (:mod:`rimcad.molds.pieces`), not this solid."""

from __future__ import annotations

import cadquery as cq

from rimcad.skins.sleeve import SleeveGeometry


def _loft(stations) -> cq.Solid:
    wires = [cq.Wire.makePolygon([cq.Vector(x, y, z) for z, y in poly], close=True) for x, poly in stations]
    return cq.Solid.makeLoft(wires, ruled=True)


def _rectangle(a: float, b: float):
    return ((a, -b), (a, b), (-a, b), (-a, -b))


def make_sleeve(geom: SleeveGeometry) -> cq.Solid:
    """The sleeve in its own frame (mm). Raises RuntimeError unless the kernel gives one valid solid."""
    outer = _loft(geom.outer)
    first = geom.cavity[0]
    through = [(geom.x0 - 1.0, _rectangle(first[1], first[2]))] + [(x, _rectangle(a, b)) for x, a, b in geom.cavity]
    shape = outer.cut(_loft(through))
    solids = shape.Solids()
    if len(solids) != 1 or not solids[0].isValid():
        raise RuntimeError(f"{geom.name}: the kernel produced {len(solids)} solid(s), valid={shape.isValid()}")
    return solids[0]
