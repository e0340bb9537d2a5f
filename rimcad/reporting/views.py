"""What the report's pictures show, and the skeleton's paths traced over them.

Every mesh is a file the build wrote (the parts' and the casts' STL), placed by the skeleton's
own frames; every traced path is the skeleton's (fingertips by its forward kinematics over
Table 6's ranges, tendons and Nitinol wires by their waypoints), projected by the picture's
own camera, so a line lies where the part it describes is drawn.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rimcad.reporting import raster
from rimcad.skeleton import Skeleton

# Design choices, display only: picture widths (px), how far apart a mold set is drawn (mm,
# as the README's figure), how many poses trace each edge of a range of motion.
HAND_WIDTH_PX = 640
RAY_WIDTH_PX = 560
MOLD_WIDTH_PX = 560
EXPLODE_MM = 45.0
ENVELOPE_STEPS = 24
FLEXED_WASH = 0.55  # the fully flexed pose drawn this much toward white, behind the neutral one

# The hand frame: x distal, y palmar, z = x × y (toward the thumb on a right hand).
HAND_VIEWS = (raster.View("dorsal", right=(0, 0, -1), up=(1, 0, 0)),
              raster.View("palmar", right=(0, 0, 1), up=(1, 0, 0)),
              raster.View("side", right=(1, 0, 0), up=(0, -1, 0)))
HAND_CAPTIONS = {"dorsal": "seen from the back of the hand, fingers up",
                 "palmar": "seen from the palm, fingers up",
                 "side": "seen from the little finger's side, fingers to the right, back of the hand up"}
# Tendon colours by what the tendon does (its name's last word).
TENDON_COLOURS = {"flexion": "#c0392b", "lumbrical": "#2471a3", "opposition": "#7d3c98", "adduction": "#d35400",
                  "abduction": "#16a085"}
WIRE_COLOUR = "#555555"


@dataclass
class Trace:
    """A path over a picture, in its pixels."""

    points_px: np.ndarray
    colour: str
    label: str
    dashed: bool = False
    closed: bool = False


@dataclass
class Picture:
    name: str  # the file is report/<name>.png
    title: str
    caption: str
    rgb: np.ndarray
    traces: list[Trace] = field(default_factory=list)
    image: str | None = None  # draw another picture's file (the same view, other traces)
    projection: raster.Projection | None = None  # hand frame → this picture's pixels

    @property
    def file(self) -> str:
        return f"report/{self.image or self.name}.png"


class Meshes:
    """The build's meshes, read once: triangles in each part's own frame, by artifact name."""

    def __init__(self, out_dir: Path, artifacts: list[dict]):
        self.out_dir = out_dir
        self.entries = {a["name"]: a for a in artifacts}
        self._cache: dict[str, np.ndarray] = {}

    def triangles(self, name: str) -> np.ndarray:
        if name not in self._cache:
            from rimcad.mesh.validity import load_stl

            self._cache[name] = load_stl(self.out_dir / self.entries[name]["files"]["stl"]).triangles
        return self._cache[name]


def _scene(meshes: Meshes, placed: list[tuple[str, np.ndarray, tuple]]):
    """(name, 4×4 frame, RGB) → the triangles, colours and ids the rasteriser takes."""
    tris, cols, ids = [], [], []
    for i, (name, frame, colour) in enumerate(placed):
        t = meshes.triangles(name).reshape(-1, 3)
        t = (t @ frame[:3, :3].T + frame[:3, 3]).reshape(-1, 3, 3)
        if np.linalg.det(frame[:3, :3]) < 0:  # a mirroring frame turns the winding inside out
            t = t[:, ::-1]
        tris.append(t)
        cols.append(np.tile(np.asarray(colour, float), (len(t), 1)))
        ids.append(np.full(len(t), i))
    return np.vstack(tris), np.vstack(cols), np.concatenate(ids)


def _wash(colour, amount: float) -> tuple:
    return tuple(c + (255 - c) * amount for c in colour)


def hand_pictures(skeleton: Skeleton, meshes: Meshes) -> list[Picture]:
    """The assembled hand in the neutral pose: dorsal, palmar, side."""
    from rimcad.mesh.assembly import part_colours

    colours = part_colours(skeleton)
    tris, cols, ids = _scene(meshes, [(n, f, colours[n]) for n, f in skeleton.frames().items()])
    out = []
    for view in HAND_VIEWS:
        proj = raster.fit(view, tris.reshape(-1, 3), HAND_WIDTH_PX)
        out.append(Picture(f"hand_{view.name}", f"The hand, {view.name}", HAND_CAPTIONS[view.name],
                           raster.draw(tris, cols, ids, proj), projection=proj))
    return out


def _range_edge(a_rad, b_rad, steps: int) -> list[tuple[float, float]]:
    """The edge of a two-joint range, walked round: the first joint flexes with the second
    straight, then the second flexes, the first comes back, the second comes back."""
    (a0, a1), (b0, b1) = a_rad, b_rad
    s = np.linspace(0.0, 1.0, steps)
    return ([(a0 + (a1 - a0) * t, b0) for t in s] + [(a1, b0 + (b1 - b0) * t) for t in s]
            + [(a1 - (a1 - a0) * t, b1) for t in s] + [(a0, b1 - (b1 - b0) * t) for t in s])


def _finger_envelope(f, steps: int) -> tuple[np.ndarray, list[tuple[float, float]]]:
    """The fingertip's path round the edge of its (MCP, PIP) range, DIP following. In the hand frame."""
    mcp, pip = np.radians(f.rom_deg["mcp"]), np.radians(f.rom_deg["pip"])
    poses = _range_edge(mcp, pip, steps)
    return f.in_hand(np.array([f.tip(m, p) for m, p in poses])), [(mcp[0], pip[0]), (mcp[1], pip[1])]


def _thumb_envelope(t, steps: int) -> tuple[np.ndarray, list]:
    """The thumb's tip round the edge of its (MCP, IP) range, the ball joint neutral."""
    mcp, ip = np.radians(t.rom_deg["mcp"]), np.radians(t.rom_deg["ip"])
    zero = (0.0, 0.0, 0.0)
    poses = _range_edge(mcp, ip, steps)
    return t.in_hand(np.array([t.tip(zero, m, i) for m, i in poses])), [(mcp[0], ip[0]), (mcp[1], ip[1])]


def rom_pictures(skeleton: Skeleton, meshes: Meshes) -> list[Picture]:
    """Each ray seen side on, neutral and (washed out) fully flexed, with its fingertip's
    envelope over Table 6's ranges."""
    from rimcad.mesh.assembly import part_colours

    colours = part_colours(skeleton)
    out = []
    rays = [*skeleton.fingers.values(), skeleton.thumb]
    for ray in rays:
        thumb = ray is skeleton.thumb
        envelope, (rest, full) = (_thumb_envelope if thumb else _finger_envelope)(ray, ENVELOPE_STEPS)
        if thumb:
            poses = [skeleton.frames(thumb_pose=((0.0, 0.0, 0.0), *full)), skeleton.frames()]
        else:
            poses = [skeleton.frames(finger_pose=(*full, 0.0)), skeleton.frames()]
        names = [p.name for p in ray.parts.values()]
        # A part the pose does not move (the metacarpal) is drawn once, not twice in one place.
        placed = [(n, poses[0][n], _wash(colours[n], FLEXED_WASH)) for n in names
                  if not np.allclose(poses[0][n], poses[1][n])]
        placed += [(n, poses[1][n], colours[n]) for n in names]
        tris, cols, ids = _scene(meshes, placed)
        base = ray.base
        view = raster.View(ray.name, right=tuple(base[:3, 0]), up=tuple(-base[:3, 1]))
        proj = raster.fit(view, np.vstack([tris.reshape(-1, 3), envelope]), RAY_WIDTH_PX)
        reach = float(np.max(np.linalg.norm(envelope - envelope[0], axis=1)))
        joints = "MCP and IP" if thumb else "MCP and PIP (DIP following, ⅔ of the PIP)"
        ranges = ", ".join(f"{j.upper()} {lo:g}–{hi:g}°" for j, (lo, hi) in ray.rom_deg.items())
        pic = Picture(f"rom_{ray.name}", f"{ray.name}: range of motion",
                      f"Side on, neutral and (pale) fully flexed; the red line is the fingertip's path round the "
                      f"edge of its range, {joints} over {ranges} (Table 6), by the skeleton's forward kinematics; "
                      f"the tip moves up to {reach:.0f} mm from where it rests.",
                      raster.draw(tris, cols, ids, proj))
        pic.traces.append(Trace(proj(envelope), "#c0392b", "fingertip envelope", closed=True))
        out.append(pic)
    return out


def tendon_pictures(skeleton: Skeleton, hand: list[Picture]) -> list[Picture]:
    """Every tendon's path, exit in the carpal block to its anchor, and every Nitinol wire
    (dashed), over the palmar and side pictures of the hand (neutral pose)."""
    wires = skeleton.nitinol_wires()
    out = []
    for pic in (p for p in hand if p.name in ("hand_palmar", "hand_side")):
        proj = pic.projection
        traces = [Trace(proj(skeleton.tendon_path(t)), TENDON_COLOURS[t.split("_", 1)[1]], t)
                  for t in skeleton.tendon_routes()]
        traces += [Trace(proj(w.path_mm), WIRE_COLOUR, w.name, dashed=True) for w in wires.values()]
        view = pic.name.split("_", 1)[1]
        out.append(Picture(f"tendons_{view}", f"Tendon routing, {view}",
                           f"{HAND_CAPTIONS[view].capitalize()}. Tendons from their exits in the carpal block to their "
                           f"anchors: flexion red, lumbrical blue, the thumb's opposition purple, adduction orange, "
                           f"abduction green; Nitinol return wires dashed grey.", pic.rgb, traces, image=pic.name))
    return out


def _hex_rgb(colour: str) -> tuple[int, int, int]:
    return tuple(int(colour[i:i + 2], 16) for i in (1, 3, 5))


def mold_sets(meshes: Meshes, artifacts: list[dict]) -> list[Picture]:
    """Each skin with its mold set, every piece moved along its pull (the README's figure)."""
    from rimcad.molds.render import COLOURS, explode_offset_mm

    view = raster.oblique("mold", azimuth_deg=-62.0, elevation_deg=38.0, up=(0.0, 1.0, 0.0))
    out = []
    for skin in (a for a in artifacts if a.get("kind") == "skin"):
        pieces = [a for a in artifacts if a.get("kind") == "mold" and a.get("casts") == skin["name"]]
        placed = [(skin["name"], np.eye(4), _hex_rgb(COLOURS["skin"]))]
        for p in pieces:
            frame = np.eye(4)
            frame[:3, 3] = explode_offset_mm(p, EXPLODE_MM)
            placed.append((p["name"], frame, _hex_rgb(COLOURS[p["role"]])))
        tris, cols, ids = _scene(meshes, placed)
        proj = raster.fit(view, tris.reshape(-1, 3), MOLD_WIDTH_PX, max_height=600)
        roles = ", ".join(f"{p['role']} (pull {_pull(p['pull'])})" for p in pieces)
        out.append(Picture(f"mold_{skin['name']}", f"{skin['name']}: mold set, exploded",
                           f"The skin (salmon) and its pieces, each moved {EXPLODE_MM:g} mm along its pull "
                           f"(a core twice as far): {roles}. The palmar axis is up.",
                           raster.draw(tris, cols, ids, proj)))
    return out


def _pull(v) -> str:
    axes = "xyz"
    i = int(np.argmax(np.abs(v)))
    return f"{'+' if v[i] > 0 else '−'}{axes[i]}" if math.isclose(abs(v[i]), 1.0, abs_tol=1e-6) else str(list(v))
