"""The report's interactive 3D view: the assembly GLB's triangles, embedded in the page.

The viewer (``viewer.js`` beside this file, plain WebGL written for rimcad) reads them from
the page itself, so it works from a file on disk with no network, and no browser fetches the GLB
(Chromium refuses to fetch from file:// pages anyway). The triangles are the GLB's, each
node's mesh placed by its transform, in mm (the GLB is in metres, as glTF expects), in its
material's colour; the skins translucent over the skeleton, as their material says.
"""

from __future__ import annotations

import base64
import json
from importlib import resources
from pathlib import Path

import numpy as np

from rimcad.mesh.gltf import linear_to_srgb, read_nodes
from rimcad.units import M_PER_MM


def glb_triangles(glb: Path) -> tuple[np.ndarray, np.ndarray, list[dict]]:
    """(positions n × 3 float32 mm, triangle indices m × 3 uint32, per node: name, colour
    (sRGB 0-255), alpha, first index and index count): the opaque nodes first, then the
    translucent ones (the skins), each group in the GLB's node order, as the viewer draws them."""
    nodes = read_nodes(glb.read_bytes())
    positions, triangles, parts = [], [], []
    offset = first = 0
    translucent = [n.material.get("alphaMode") == "BLEND" for n in nodes]
    for node, _ in sorted(zip(nodes, translucent), key=lambda pair: pair[1]):  # stable: node order kept
        v = node.vertices_m @ node.frame_m[:3, :3].T + node.frame_m[:3, 3]
        rgba = node.material.get("pbrMetallicRoughness", {}).get("baseColorFactor", [1.0, 1.0, 1.0, 1.0])
        alpha = rgba[3] if node.material.get("alphaMode") == "BLEND" else 1.0
        positions.append(v / M_PER_MM)  # the glTF's metres back to the page's millimetres
        triangles.append(node.faces + offset)
        parts.append({"name": node.name, "colour": [round(255 * linear_to_srgb(c)) for c in rgba[:3]],
                      "alpha": round(float(alpha), 4), "first": first, "count": int(node.faces.size)})
        offset += len(v)
        first += node.faces.size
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
