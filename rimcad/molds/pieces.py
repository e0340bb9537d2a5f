"""Mold sets as manifold3d solids, built from the skin's own triangles.

A piece's cavity is cut with the very mesh the skin is written from, so the faces it casts lie
on the skin's surface exactly and the checks (overlap, cavity volume, pull) measure the design,
not two tessellations' disagreement. Pieces are triangle meshes (STL); they have no B-rep.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import manifold3d
import numpy as np

from rimcad.skins.sleeve import Feeder, SleeveGeometry
from rimcad.params.schema import MoldSpec

CIRCLE_SEGMENTS = 48
# Feeders start this far inside the skin, so the channel opens cleanly onto its surface.
FEEDER_OVERLAP_MM = 0.5


@dataclass
class Piece:
    name: str  # {skin}_mold_{role}
    role: str  # dorsal, palmar, core, pocket_core
    solid: manifold3d.Manifold
    pull: tuple[float, float, float]
    feeders: list[Feeder] = field(default_factory=list)


def from_arrays(vertices: np.ndarray, faces: np.ndarray) -> manifold3d.Manifold:
    """A closed triangle mesh as a Manifold, its faces turned outward if they came inward."""
    mesh = manifold3d.Mesh(vert_properties=np.asarray(vertices, dtype=np.float32),
                           tri_verts=np.asarray(faces, dtype=np.uint32))
    try:  # manifold3d 4 raises on a mesh that is not manifold; earlier releases return a status
        solid = manifold3d.Manifold(mesh)
    except manifold3d.ManifoldError as exc:
        raise RuntimeError(f"mesh not closed: {exc}") from None
    if solid.status() != manifold3d.Error.NoError:
        raise RuntimeError(f"mesh not closed: {solid.status()}")
    if solid.volume() < 0 or _signed_volume(vertices, faces) < 0:
        solid = manifold3d.Manifold(manifold3d.Mesh(vert_properties=np.asarray(vertices, dtype=np.float32),
                                                    tri_verts=np.asarray(faces[:, ::-1], dtype=np.uint32)))
    return solid


def _signed_volume(v: np.ndarray, f: np.ndarray) -> float:
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def loft(stations: list[tuple[float, tuple[tuple[float, float], ...]]]) -> manifold3d.Manifold:
    """Ruled loft of convex (z, y) polygons at increasing x, closed by flat end caps."""
    n = len(stations[0][1])
    verts = np.array([(x, y, z) for x, poly in stations for z, y in poly], dtype=float)
    faces = []
    for i in range(len(stations) - 1):
        for k in range(n):
            a, b = i * n + k, i * n + (k + 1) % n
            c, d = a + n, b + n
            faces += [(a, b, d), (a, d, c)]
    last = (len(stations) - 1) * n
    faces += [(0, k + 1, k) for k in range(1, n - 1)]
    faces += [(last, last + k, last + k + 1) for k in range(1, n - 1)]
    return from_arrays(verts, np.array(faces))


def rectangle(a: float, b: float) -> tuple[tuple[float, float], ...]:
    return ((a, -b), (a, b), (-a, b), (-a, -b))


def box(lo, hi) -> manifold3d.Manifold:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return manifold3d.Manifold.cube(tuple(hi - lo)).translate(tuple(lo))


def rod(a, b, diameter: float, diameter_end: float | None = None) -> manifold3d.Manifold:
    """A cylinder (or cone) from point ``a`` to point ``b``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    length = float(np.linalg.norm(d))
    r0 = diameter / 2
    r1 = r0 if diameter_end is None else diameter_end / 2
    cyl = manifold3d.Manifold.cylinder(length, r0, r1, CIRCLE_SEGMENTS)
    z = d / length
    x = np.cross([0.0, 0.0, 1.0], z) if abs(z[2]) < 0.9 else np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.column_stack([x, y, z, a])
    return cyl.transform(m)


def feeder_solid(f: Feeder) -> manifold3d.Manifold:
    return rod(f.start, f.end, f.diameter_mm)


def union(solids: list[manifold3d.Manifold]) -> manifold3d.Manifold:
    return manifold3d.Manifold.batch_boolean(solids, manifold3d.OpType.Add) if solids else manifold3d.Manifold()


def sleeve_skin(geom: SleeveGeometry) -> tuple[manifold3d.Manifold, manifold3d.Manifold]:
    """The skin and the region its outer surface encloses (skin and cavity together)."""
    outer = loft(list(geom.outer))
    through = [(geom.x0 - 1.0, rectangle(*geom.cavity[0][1:]))] + [(x, rectangle(a, b)) for x, a, b in geom.cavity]
    return outer - loft(through), outer


def sleeve_mold(geom: SleeveGeometry, m: MoldSpec, outer: manifold3d.Manifold) -> list[Piece]:
    """Two shells parted on y = 0 (the sleeve's widest line) and a core that forms the cavity
    and the open end's face, pulled out proximally. Cast standing on the collar, tip up: the
    silicone enters low through a runner in the parting plane and rises; the tip, the last to
    fill, is vented. Every channel lies in the parting plane, so both shells lift off its rod."""
    w = m.wall_mm
    e = geom.extents()
    x0, x_end = geom.x0, geom.outer[-1][0]
    poly0 = np.array(geom.outer[0][1])
    z0, yd0, yv0 = float(np.abs(poly0[:, 0]).max()), float(-poly0[:, 1].min()), float(poly0[:, 1].max())
    xb0, xb1 = x0 - m.collar_mm, x_end + w
    # Across the parting face: cavity, wall, the runner, wall, the bolts and keys, wall.
    hole = max(m.bolt_diameter_mm, m.key_diameter_mm + 2 * m.key_clearance_mm)
    z_runner = e["z"] + w + m.sprue_diameter_mm / 2
    z_line = z_runner + m.sprue_diameter_mm / 2 + w / 2 + hole / 2
    zb = z_line + hole / 2 + w / 2
    yb0, yb1 = -(e["dorsal"] + w), e["palmar"] + w
    half = w / 2
    collar = box((xb0, -(yd0 + half), -(z0 + half)), (x0, yv0 + half, z0 + half))
    # Bottom fill: down the runner, in at the sleeve's widest point just above the open end.
    x_gate = x0 + m.sprue_diameter_mm / 2 + 0.5
    a_gate = float(np.interp(x_gate, [x for x, _ in geom.outer], [max(z for z, _ in p) for _, p in geom.outer]))
    feeders = [Feeder("sprue", (xb1 + 1.0, 0.0, z_runner), (x_gate, 0.0, z_runner), m.sprue_diameter_mm),
               Feeder("sprue", (x_gate, 0.0, z_runner + m.sprue_diameter_mm / 2),
                      (x_gate, 0.0, a_gate - FEEDER_OVERLAP_MM), m.sprue_diameter_mm),
               Feeder("vent", (x_end - FEEDER_OVERLAP_MM, 0.0, 0.0), (xb1 + 1.0, 0.0, 0.0), m.vent_diameter_mm)]
    channels = union([feeder_solid(f) for f in feeders])
    xs = (xb0 + hole / 2 + half, xb1 - hole / 2 - half)
    bolts = union([rod((x, yb0 - 1, s * z_line), (x, yb1 + 1, s * z_line), m.bolt_diameter_mm)
                   for x in xs for s in (-1, 1)])
    # Keys on the palmar shell's parting face, into the dorsal shell; three, one off the
    # symmetry line, so the shells go together one way only.
    key_at = [((xb0 + xb1) / 2, z_line), ((xb0 + xb1) / 2, -z_line), ((xb0 + 3 * xb1) / 4, z_line)]
    keys = union([_key(x, z, m.key_diameter_mm, m.key_height_mm) for x, z in key_at])
    sockets = union([_key(x, z, m.key_diameter_mm + 2 * m.key_clearance_mm, m.key_height_mm + m.key_clearance_mm)
                     for x, z in key_at])
    taken = union([outer, collar, bolts, channels])
    dorsal = box((xb0, yb0, -zb), (xb1, 0.0, zb)) - taken - sockets
    palmar = union([box((xb0, 0.0, -zb), (xb1, yb1, zb)), keys]) - taken
    first = geom.cavity[0]
    core_loft = loft([(xb0 + half, rectangle(first[1], first[2]))] + [(x, rectangle(a, b)) for x, a, b in geom.cavity])
    core = union([collar, core_loft])
    name = geom.name
    return [Piece(f"{name}_mold_dorsal", "dorsal", dorsal, (0.0, -1.0, 0.0), feeders),
            Piece(f"{name}_mold_palmar", "palmar", palmar, (0.0, 1.0, 0.0), feeders),
            Piece(f"{name}_mold_core", "core", core, (-1.0, 0.0, 0.0))]


def _key(x: float, z: float, diameter: float, height: float) -> manifold3d.Manifold:
    """A cone standing on the parting plane y = 0, pointing dorsally (−y)."""
    return rod((x, 0.001, z), (x, -height, z), diameter, diameter / 2)
