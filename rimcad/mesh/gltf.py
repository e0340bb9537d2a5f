"""glTF 2.0 binary (GLB), written and read for the assembly: triangle meshes, one node and one
mesh per piece, metallic-roughness materials.

Written here rather than through trimesh's exporter so that every field the Khronos validator
looks at is ours to set: each bufferView's target (vertex or index data), the accessors' exact
bounds, one named material per piece, and nothing unused. The bytes are a pure function of
the pieces (fixed key order, no time stamp, no uuid), so the same parameters give the same GLB.

The reader reads what the writer writes (float positions, unsigned indices, TRS nodes, no
sparse accessors) and raises ``GltfError`` on anything else, so a check can report a broken
file instead of crashing on it.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

GLB_MAGIC = b"glTF"
GLB_VERSION = 2
JSON_CHUNK = 0x4E4F534A  # "JSON"
BIN_CHUNK = 0x004E4942  # "BIN\0"
# glTF's enumerations (the specification's tables 3.6.2 and 3.7.2.1).
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
FLOAT, UNSIGNED_SHORT, UNSIGNED_INT = 5126, 5123, 5125
COMPONENT_DTYPES = {FLOAT: np.dtype("<f4"), UNSIGNED_SHORT: np.dtype("<u2"), UNSIGNED_INT: np.dtype("<u4")}
TRIANGLES = 4


class GltfError(ValueError):
    """A GLB this module cannot read: what is wrong and where (a JSON pointer)."""


@dataclass(frozen=True)
class Material:
    """A metallic-roughness material. ``rgba`` is glTF's baseColorFactor: linear, not sRGB."""

    name: str
    rgba: tuple[float, float, float, float]
    metallic: float
    roughness: float
    translucent: bool = False  # alphaMode BLEND (the alpha is rgba's last)


@dataclass(frozen=True)
class Piece:
    """One node: a mesh in its own frame (metres) and the frame that places it (4 × 4, metres)."""

    name: str
    vertices_m: np.ndarray  # n × 3
    faces: np.ndarray  # m × 3 vertex indices, counter-clockwise seen from outside
    frame_m: np.ndarray  # 4 × 4 rigid transform, translation in metres
    material: Material


def srgb_to_linear(c: float) -> float:
    """An sRGB channel (0-1) as glTF's linear baseColorFactor wants it (IEC 61966-2-1)."""
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def linear_to_srgb(c: float) -> float:
    return 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055


def _trs(frame: np.ndarray) -> dict:
    """A rigid frame as glTF's translation and rotation (unit quaternion x y z w)."""
    frame = np.asarray(frame, float)
    rot = frame[:3, :3]
    if not np.allclose(rot @ rot.T, np.eye(3), atol=1e-9) or np.linalg.det(rot) < 0:
        raise ValueError("a node's frame must be a rotation and a translation (no scale, no mirror)")
    q = Rotation.from_matrix(rot).as_quat()
    q = q if q[3] >= 0 else -q  # q and -q are one rotation: the one with w ≥ 0, always
    out = {}
    if np.any(frame[:3, 3] != 0):
        out["translation"] = [float(x) for x in frame[:3, 3]]
    if np.any(q[:3] != 0):
        out["rotation"] = [float(x) for x in q / np.linalg.norm(q)]
    return out


def _material(m: Material) -> dict:
    out = {"name": m.name, "pbrMetallicRoughness": {"baseColorFactor": [float(c) for c in m.rgba],
                                                    "metallicFactor": float(m.metallic),
                                                    "roughnessFactor": float(m.roughness)}}
    if m.translucent:
        out["alphaMode"] = "BLEND"
    return out


def glb_bytes(pieces: list[Piece], scene_name: str, generator: str = "rimcad") -> bytes:
    """The GLB of ``pieces``: one root node ``scene_name`` holding one node per piece, in order.
    Equal materials are written once."""
    materials: list[Material] = []
    chunks: list[bytes] = []
    views, accessors, meshes, nodes = [], [], [], []
    offset = 0

    def add(data: np.ndarray, target: int, component: int, kind: str, bounds: bool) -> int:
        nonlocal offset
        raw = np.ascontiguousarray(data, COMPONENT_DTYPES[component]).tobytes()
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(raw), "target": target})
        pad = -len(raw) % 4  # every view starts on a 4-byte boundary, as float data must
        chunks.append(raw + b"\0" * pad)
        offset += len(raw) + pad
        accessor = {"bufferView": len(views) - 1, "componentType": component, "count": int(len(data)), "type": kind}
        if bounds:  # required for POSITION; the float32 values themselves, as the validator compares them
            typed = np.asarray(data, COMPONENT_DTYPES[component])
            accessor["min"] = [float(x) for x in typed.min(axis=0)]
            accessor["max"] = [float(x) for x in typed.max(axis=0)]
        accessors.append(accessor)
        return len(accessors) - 1

    for piece in pieces:
        faces = np.asarray(piece.faces, np.int64)
        vertices = np.asarray(piece.vertices_m, float)
        if faces.size == 0 or faces.min() < 0 or faces.max() >= len(vertices):
            raise ValueError(f"{piece.name}: faces index vertices that do not exist (or there are none)")
        used = np.unique(faces)  # only the vertices a triangle uses: the validator flags the rest
        remap = np.full(len(vertices), -1, np.int64)
        remap[used] = np.arange(len(used))
        index_type = UNSIGNED_SHORT if len(used) < 0xFFFF else UNSIGNED_INT  # 0xFFFF is reserved (restart)
        position = add(vertices[used], ARRAY_BUFFER, FLOAT, "VEC3", bounds=True)
        indices = add(remap[faces].reshape(-1), ELEMENT_ARRAY_BUFFER, index_type, "SCALAR", bounds=False)
        if piece.material not in materials:
            materials.append(piece.material)
        meshes.append({"name": piece.name, "primitives": [{"attributes": {"POSITION": position}, "indices": indices,
                                                          "material": materials.index(piece.material),
                                                          "mode": TRIANGLES}]})
        nodes.append({"name": piece.name, "mesh": len(meshes) - 1, **_trs(piece.frame_m)})
    nodes.insert(0, {"name": scene_name, "children": list(range(1, len(pieces) + 1))})
    binary = b"".join(chunks)
    document = {
        "asset": {"version": "2.0", "generator": generator},
        "scene": 0,
        "scenes": [{"name": scene_name, "nodes": [0]}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [_material(m) for m in materials],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(binary)}],
    }
    return pack_glb(document, binary)


def pack_glb(document: dict, binary: bytes) -> bytes:
    """A JSON document and its binary buffer as a GLB container (the specification's 4.4)."""
    text = json.dumps(document, separators=(",", ":"), ensure_ascii=True).encode("ascii")
    text += b" " * (-len(text) % 4)  # the JSON chunk is padded with spaces, the binary with zeros
    binary += b"\0" * (-len(binary) % 4)
    total = 12 + 8 + len(text) + 8 + len(binary)
    return (struct.pack("<4sII", GLB_MAGIC, GLB_VERSION, total) + struct.pack("<II", len(text), JSON_CHUNK) + text
            + struct.pack("<II", len(binary), BIN_CHUNK) + binary)


@dataclass
class ReadNode:
    """A node as read back: its name, where it puts its mesh (4 × 4, metres), the mesh's
    triangles (metres, in the node's frame) and its material's glTF dictionary."""

    name: str
    frame_m: np.ndarray
    vertices_m: np.ndarray
    faces: np.ndarray
    material: dict


def read_glb(data: bytes) -> tuple[dict, bytes]:
    """The GLB's JSON document and binary chunk."""
    if len(data) < 20:
        raise GltfError("shorter than a GLB header")
    magic, version, total = struct.unpack_from("<4sII", data)
    if magic != GLB_MAGIC or version != GLB_VERSION or total != len(data):
        raise GltfError(f"not a glTF 2 binary of {len(data)} bytes (magic {magic!r}, version {version}, length {total})")
    length, kind = struct.unpack_from("<II", data, 12)
    if kind != JSON_CHUNK or 20 + length > len(data):
        raise GltfError("the first chunk is not a JSON chunk inside the file")
    try:
        document = json.loads(data[20:20 + length])
    except ValueError as exc:
        raise GltfError(f"the JSON chunk does not parse: {exc}") from None
    binary = b""
    at = 20 + length
    if at + 8 <= len(data):
        blen, bkind = struct.unpack_from("<II", data, at)
        if bkind != BIN_CHUNK or at + 8 + blen > len(data):
            raise GltfError("the second chunk is not a binary chunk inside the file")
        binary = data[at + 8:at + 8 + blen]
    return document, binary


def _accessor(document: dict, binary: bytes, index: int) -> np.ndarray:
    pointer = f"/accessors/{index}"
    try:
        acc = document["accessors"][index]
        view = document["bufferViews"][acc["bufferView"]]
        dtype = COMPONENT_DTYPES[acc["componentType"]]
        width = {"SCALAR": 1, "VEC3": 3}[acc["type"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        size = acc["count"] * width * dtype.itemsize
    except (KeyError, IndexError, TypeError) as exc:
        raise GltfError(f"{pointer}: not a float VEC3 or unsigned SCALAR accessor on a bufferView ({exc!r})") from None
    if view.get("byteStride", dtype.itemsize * width) != dtype.itemsize * width:
        raise GltfError(f"{pointer}: interleaved data is not read here")
    if start + size > view.get("byteOffset", 0) + view["byteLength"] or start + size > len(binary):
        raise GltfError(f"{pointer}: {size} bytes at {start} run past its bufferView or the binary chunk")
    values = np.frombuffer(binary, dtype, acc["count"] * width, start)
    return values.reshape(-1, width) if width > 1 else values


def _frame(node: dict) -> np.ndarray:
    frame = np.eye(4)
    if "matrix" in node:
        return np.asarray(node["matrix"], float).reshape(4, 4).T  # column-major
    if "rotation" in node:
        frame[:3, :3] = Rotation.from_quat(node["rotation"]).as_matrix()
    frame[:3, :3] = frame[:3, :3] @ np.diag(node.get("scale", [1.0, 1.0, 1.0]))
    frame[:3, 3] = node.get("translation", [0.0, 0.0, 0.0])
    return frame


def read_nodes(data: bytes) -> list[ReadNode]:
    """Every node of the default scene that carries a mesh, depth first, placed in the scene."""
    document, binary = read_glb(data)
    out: list[ReadNode] = []
    try:
        nodes, meshes = document["nodes"], document.get("meshes", [])
        roots = document["scenes"][document.get("scene", 0)]["nodes"]
    except (KeyError, IndexError, TypeError) as exc:
        raise GltfError(f"no scene with nodes ({exc!r})") from None

    def walk(index: int, parent: np.ndarray, depth: int) -> None:
        if depth > len(nodes):
            raise GltfError(f"/nodes/{index}: the node hierarchy has a cycle")
        node = nodes[index]
        frame = parent @ _frame(node)
        if "mesh" in node:
            for k, prim in enumerate(meshes[node["mesh"]]["primitives"]):
                if prim.get("mode", TRIANGLES) != TRIANGLES or "indices" not in prim:
                    raise GltfError(f"/meshes/{node['mesh']}/primitives/{k}: not indexed triangles")
                vertices = _accessor(document, binary, prim["attributes"]["POSITION"])
                faces = _accessor(document, binary, prim["indices"]).astype(np.int64)
                if faces.size % 3 or (faces.size and faces.max() >= len(vertices)):
                    raise GltfError(f"/meshes/{node['mesh']}/primitives/{k}: indices that are not triangles "
                                    f"of its {len(vertices)} vertices")
                material = document.get("materials", [])[prim["material"]] if "material" in prim else {}
                out.append(ReadNode(node.get("name", f"node {index}"), frame, vertices.astype(float),
                                    faces.reshape(-1, 3), material))
        for child in node.get("children", []):
            walk(child, frame, depth + 1)

    try:
        for root in roots:
            walk(root, np.eye(4), 0)
    except (KeyError, IndexError, TypeError) as exc:
        raise GltfError(f"a node, mesh or material index that does not exist ({exc!r})") from None
    return out
