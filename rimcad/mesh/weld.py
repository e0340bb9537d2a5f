"""Welding a tessellation into one closed, indexed mesh without sliver facets.

OCCT meshes each B-rep face on its own; where a face boundary has a very short edge (the kink
of a swept tendon channel, for one) the faces' nodes can land a few nanometres apart, and a
reader that merges only identical positions sees a crack. Welding nodes closer than
:data:`WELD_TOLERANCE_MM` (far below the chordal tolerance) closes it.

Tiny B-rep faces (where a channel grazes a flat side) and mesh booleans (the molds) also leave
sliver facets, a few micrometres high. A slicer or repair tool recomputes each facet's normal
from the vertices an STL stores in single precision; on a facet that low the rounding turns the
normal, and admesh "fixes" it. :func:`remove_slivers` takes them out by local moves that keep
the mesh closed and its surface within :data:`SLIVER_HEIGHT_MM` of where it was; the STL's
normals are then computed from the single-precision vertices it stores (:func:`stl_bytes`).
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
from scipy.spatial import cKDTree
from trimesh.triangles import closest_point

WELD_TOLERANCE_MM = 1e-4

# The lowest facet the build writes, twice the 1 µm the STLs were first found wanting. A reader
# recomputes a facet's normal from its single-precision vertices with a relative error of about
# 6e-8 × (edge length / height): on a 30 mm needle 2 µm high that is admesh's 1e-3, the
# difference at which it "fixes" the normal.
SLIVER_HEIGHT_MM = 0.002

# The most one move may sweep. Mold pieces share faces (the parting surface), and the mold check
# allows them no more than 0.01 mm³ of overlap (molds.checks.OVERLAP_MIN_MM3): a collapse that
# tilts a large facet of such a face by a micrometre would use it up, this bound keeps each move
# to a tenth of it.
SWEPT_MM3 = 1e-3


def weld(vertices: np.ndarray, faces: np.ndarray, tolerance: float = WELD_TOLERANCE_MM):
    """Merge vertices within ``tolerance``, drop triangles that collapse, drop unused vertices.

    Deterministic: each cluster is represented by its lowest-index vertex.
    """
    v = np.asarray(vertices, dtype=float)
    f = np.asarray(faces, dtype=np.int64)
    parent = np.arange(len(v))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in sorted(cKDTree(v).query_pairs(tolerance)):
        ri, rj = root(i), root(j)
        if ri != rj:
            parent[max(ri, rj)] = min(ri, rj)
    rep = np.array([root(i) for i in range(len(v))])
    f = rep[f]
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    return _compact(v, f[keep])


def _compact(v: np.ndarray, f: np.ndarray):
    used, inverse = np.unique(f, return_inverse=True)
    return v[used], inverse.reshape(-1, 3)


def facet_heights(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each triangle's smallest altitude (twice its area over its longest edge), in mm."""
    t = np.asarray(vertices, dtype=float)[np.asarray(faces)]
    edges = np.stack([t[:, 1] - t[:, 0], t[:, 2] - t[:, 1], t[:, 0] - t[:, 2]], axis=1)
    longest = np.linalg.norm(edges, axis=2).max(axis=1)
    area2 = np.linalg.norm(np.cross(edges[:, 0], -edges[:, 2]), axis=1)
    return np.divide(area2, longest, out=np.zeros_like(area2), where=longest > 0)


def _tetra(v: np.ndarray, a, b, c, d) -> float:
    """The volume between the two ways of spanning four points by two triangles."""
    return abs(float(np.dot(v[b] - v[a], np.cross(v[c] - v[a], v[d] - v[a])))) / 6


def _normal(p: np.ndarray) -> np.ndarray:
    return np.cross(p[1] - p[0], p[2] - p[0])


def remove_slivers(vertices: np.ndarray, faces: np.ndarray, min_height_mm: float = SLIVER_HEIGHT_MM,
                   max_passes: int = 50):
    """A closed, consistently wound mesh with no facet lower than ``min_height_mm``, where local
    moves can reach it (a facet still too low is left for the validity check to report).

    A sliver's longest edge is flipped with the neighbour across it when that raises the lower
    of the pair (a cap: one vertex almost on the opposite edge); otherwise one of its edges,
    shortest first, collapses into one end when the vertex that goes lies within the bar of
    the surface that replaces it (a needle, or a point of a finely divided curve that the mesh
    does not need). Either move keeps every edge shared by two facets in opposite directions,
    so the mesh stays closed, moves the surface by less than the bar and sweeps no more than
    :data:`SWEPT_MM3`. Deterministic: slivers are taken lowest first, ties by index.
    """
    v = np.asarray(vertices, dtype=float).copy()
    f = np.asarray(faces, dtype=np.int64).copy()
    for _ in range(max_passes):
        h = facet_heights(v, f)
        low = np.flatnonzero(h < min_height_mm)
        if not len(low):
            break
        f, changed = _one_pass(v, f, h, low[np.lexsort((low, h[low]))], min_height_mm)
        if not changed:
            break
    return _compact(v, f)


def _one_pass(v: np.ndarray, f: np.ndarray, h: np.ndarray, order: np.ndarray, min_height_mm: float):
    """One move per sliver whose neighbourhood no earlier move of this pass has touched (so the
    adjacency built at the start stays true where it is used)."""
    half = {}
    around = defaultdict(list)
    for i, (a, b, c) in enumerate(f.tolist()):
        half[(a, b)], half[(b, c)], half[(c, a)] = i, i, i
        for x in (a, b, c):
            around[x].append(i)
    alive = np.ones(len(f), dtype=bool)
    touched: set[int] = set()
    changed = False
    for i in order.tolist():
        tri = f[i].tolist()
        if touched.intersection(tri):
            continue
        lengths = [float(np.linalg.norm(v[tri[(k + 1) % 3]] - v[tri[k]])) for k in range(3)]
        done = _flip(v, f, h, half, around, touched, i, int(np.argmax(lengths)))
        for k in sorted(range(3), key=lambda k: (lengths[k], k)):
            if done:
                break
            done = _collapse(v, f, alive, half, around, touched, tri[k], tri[(k + 1) % 3], min_height_mm)
        changed |= done
    return f[alive], changed


def _flip(v, f, h, half, around, touched, i, k) -> bool:
    """Flip edge k of face i = (a, b, p) with its neighbour (b, a, c): the faces become
    (p, a, c) and (p, c, b), the pair's outline and winding unchanged."""
    a, b = int(f[i][k]), int(f[i][(k + 1) % 3])
    p = int(f[i][(k + 2) % 3])
    j = half.get((b, a))
    if j is None:
        return False
    c = next(int(x) for x in f[j] if x != a and x != b)
    if c == p or (p, c) in half or (c, p) in half or c in touched:
        return False
    new = np.array([[p, a, c], [p, c, b]])
    if facet_heights(v, new).min() <= h[i] or _tetra(v, a, b, p, c) > SWEPT_MM3:
        return False
    ref = _normal(v[f[j]])
    if any(np.dot(_normal(v[t]), ref) <= 0 for t in new):
        return False
    f[i], f[j] = new
    touched.update(int(x) for face in (*around[a], *around[b], *around[p], *around[c]) for x in f[face])
    touched.update((a, b, p, c))
    return True


def _collapse(v, f, alive, half, around, touched, a, p, min_height_mm) -> bool:
    """Merge the ends of edge (a, p) into one of them, the two facets on the edge gone, when the
    vanished vertex lies within ``min_height_mm`` of the facets that replace its own."""
    on_edge = [half.get((a, p)), half.get((p, a))]
    if None in on_edge:
        return False
    apexes = {int(x) for t in on_edge for x in f[t] if x != a and x != p}
    ring = {x: {int(y) for t in around[x] if alive[t] for y in f[t]} - {x} for x in (a, p)}
    if ring[a] & ring[p] != apexes or touched & (ring[a] | ring[p]):
        return False
    for keep, gone in ((min(a, p), max(a, p)), (max(a, p), min(a, p))):
        moved = [t for t in around[gone] if alive[t] and t not in on_edge]
        after = np.array([np.where(f[t] == gone, keep, f[t]) for t in moved])
        if not all(np.dot(_normal(v[n]), _normal(v[f[t]])) > 0 for t, n in zip(moved, after)):
            continue
        nearest = closest_point(v[after], np.repeat(v[gone][None], len(after), axis=0))
        if np.linalg.norm(nearest - v[gone], axis=1).min() > min_height_mm:
            continue
        swept = sum(_tetra(v, *(x for x in f[t] if x != gone), gone, keep) for t in moved)
        if swept > SWEPT_MM3:
            continue
        for t, n in zip(moved, after):
            f[t] = n
        alive[on_edge] = False
        touched.update(ring[a] | ring[p] | {a, p})
        return True
    return False


def stl_bytes(vertices: np.ndarray, faces: np.ndarray) -> bytes:
    """A closed mesh as binary STL, free of slivers, each facet's normal the one its stored
    (single-precision) vertices give, so a reader that recomputes it finds nothing to repair."""
    import trimesh

    v = np.asarray(vertices, dtype=np.float32).astype(float)
    v, f = remove_slivers(v, faces)
    return trimesh.Trimesh(v, f, process=False).export(file_type="stl")
