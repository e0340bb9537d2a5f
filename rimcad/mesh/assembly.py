"""The assembled hand for viewers: every part's mesh placed by the skeleton in the neutral
pose, one named, coloured node per part, as a GLB (glTF binary, metres as glTF expects)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from rimcad.mesh.validity import load_stl
from rimcad.skeleton import Skeleton
from rimcad.units import M_PER_MM

# Design choice: one colour per kind of part, so a viewer tells them apart at a glance.
COLOURS = {"carpal": (196, 170, 120), "metacarpal": (214, 196, 160), "proximal": (230, 214, 180),
           "middle": (238, 224, 196), "distal": (246, 236, 214)}


def part_colours(skeleton: Skeleton) -> dict[str, tuple[int, int, int]]:
    """Every part its own colour: the kind's, a shade darker finger by finger. (Distinct
    colours also keep the assembly STEP reproducible: OCCT shares a repeated colour between
    parts in an order that changes from run to run.)"""
    colours = {skeleton.carpal.name: COLOURS["carpal"]}
    for i, f in enumerate((*skeleton.fingers.values(), skeleton.thumb)):
        for s, part in f.parts.items():
            colours[part.name] = tuple(max(0, c - 6 * i) for c in COLOURS[s])
    assert len(set(colours.values())) == len(colours)
    return colours


def glb_bytes(skeleton: Skeleton, stl_files: dict[str, Path]) -> bytes:
    scene = trimesh.Scene()
    frames = skeleton.frames()  # the neutral pose, mm
    colours = part_colours(skeleton)
    for name in frames:
        mesh = load_stl(stl_files[name])
        mesh.visual.face_colors = (*colours[name], 255)
        scale = np.diag([M_PER_MM, M_PER_MM, M_PER_MM, 1.0])
        scene.add_geometry(mesh, node_name=name, geom_name=name, transform=scale @ frames[name])
    return scene.export(file_type="glb")
