"""Welding a tessellation into one closed, indexed mesh.

OCCT meshes each B-rep face on its own; where a face boundary has a very short edge (the kink
of a swept tendon channel, for one) the faces' nodes can land a few nanometres apart, and a
reader that merges only identical positions sees a crack. Welding nodes closer than
:data:`WELD_TOLERANCE_MM` (far below the chordal tolerance) closes it.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

WELD_TOLERANCE_MM = 1e-4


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
    f = f[keep]
    used, inverse = np.unique(f, return_inverse=True)
    return v[used], inverse.reshape(-1, 3)
