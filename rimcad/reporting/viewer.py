"""The report's interactive 3D view: the assembly GLB's triangles, embedded in the page.

The viewer (``viewer.js`` beside this file, plain WebGL written for rimcad) reads them from
the page itself, so it works from a file on disk with no network, and no browser fetches the GLB
(Chromium refuses to fetch from file:// pages anyway). The triangles are the GLB's, each
node's mesh placed by its transform, in mm (the GLB is in metres, as glTF expects).
"""

from __future__ import annotations

import base64
import json
from importlib import resources
from pathlib import Path

import numpy as np

from rimcad.units import M_PER_MM


def glb_triangles(glb: Path) -> tuple[np.ndarray, np.ndarray, list[dict]]:
    """(positions n × 3 float32 mm, triangle indices m × 3 uint32, per part: name, colour,
    first index and index count), in the GLB's node order."""
    import trimesh

    scene = trimesh.load(glb, file_type="glb", force="scene")
    positions, triangles, parts = [], [], []
    offset = first = 0
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        mesh = scene.geometry[geom_name]
        v = np.asarray(mesh.vertices, float) @ transform[:3, :3].T + transform[:3, 3]
        faces = np.asarray(mesh.faces, np.int64)
        colour = mesh.visual.face_colors[0][:3] if len(faces) else np.array([200, 200, 200])
        positions.append(v / M_PER_MM)  # the glTF's metres back to the page's millimetres
        triangles.append(faces + offset)
        parts.append({"name": node, "colour": [int(c) for c in colour], "first": first, "count": int(faces.size)})
        offset += len(v)
        first += faces.size
    return (np.vstack(positions).astype(np.float32), np.vstack(triangles).astype(np.uint32), parts)


def viewer_html(glb: Path) -> str:
    """The canvas, the embedded triangles and the viewer's script."""
    positions, triangles, parts = glb_triangles(glb)
    script = resources.files("rimcad.reporting").joinpath("viewer.js").read_text(encoding="utf-8")

    def b64(a: np.ndarray) -> str:
        text = base64.b64encode(a.astype(a.dtype.newbyteorder("<")).tobytes()).decode("ascii")
        return "\n".join(text[i:i + 120] for i in range(0, len(text), 120))

    return (f'<canvas id="viewer" width="900" height="640" data-state="loading"></canvas>\n'
            f'<script id="mesh-parts" type="application/json">{json.dumps(parts)}</script>\n'
            f'<script id="mesh-positions" type="application/octet-stream">\n{b64(positions)}\n</script>\n'
            f'<script id="mesh-triangles" type="application/octet-stream">\n{b64(triangles)}\n</script>\n'
            f'<script>\n{script}</script>\n')
