"""A hand measured as a person's is, over its skin: the hand's length and breadth, each
digit's length."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from rimcad.params.schema import HandSpec
from rimcad.skeleton.finger import build_finger
from rimcad.skeleton.frames import apply
from rimcad.skeleton.thumb import build_thumb
from rimcad.skins.sleeve import build_sleeve


@dataclass(frozen=True)
class Measurements:
    """What a person measured (mm); None: the base hand's own."""

    hand_length_mm: float | None = None
    hand_breadth_mm: float | None = None
    finger_length_mm: dict[str, float] = field(default_factory=dict)
    thumb_length_mm: float | None = None

    def given(self) -> dict[str, float]:
        """Each measurement given, by its key path under ``measurements``."""
        out = {k: getattr(self, k) for k in ("hand_length_mm", "hand_breadth_mm", "thumb_length_mm")
               if getattr(self, k) is not None}
        out.update({f"finger_length_mm.{f}": v for f, v in self.finger_length_mm.items()})
        return out

    def with_value(self, key: str, value: float) -> "Measurements":
        if key.startswith("finger_length_mm."):
            return dataclasses.replace(self, finger_length_mm={**self.finger_length_mm, key.split(".")[1]: value})
        return dataclasses.replace(self, **{key: value})


def measure(spec: HandSpec) -> dict[str, object]:
    """The measurements a person would take, on a hand's skin over its skeleton (neutral pose,
    right-hand layout: a mirror changes no length). Keys as :class:`Measurements`'.

    The person's hand is measured over its skin, so the built hand is measured over its own
    (rimcad.skins.sleeve, the sleeves cast in Ecoflex): the hand length from the wrist face to
    the middle sleeve's tip; the breadth across the index's and the little finger's knuckles,
    where each sleeve starts (just past the MCP, whose rolling surfaces stay bare) or the bare
    MCP section if that is wider; a digit from its MCP rolling contact to its sleeve's tip."""
    rays = {name: build_finger(spec, f) for name, f in spec.fingers.items()}
    skins = {name: _sleeve(spec, ray, ("proximal", "middle", "distal"), ("pip", "dip")) for name, ray in rays.items()}
    middle = rays["middle"]
    wrist = middle.seat_frame[:3, 3]  # the carpal block's wrist face on the middle ray
    length = float(middle.in_hand(_skin_tip(*skins["middle"]))[0] - wrist[0])
    zs = []
    for ray in rays.values():
        meta = ray.parts["metacarpal"]
        w, h = spec.fingers[ray.name].width_mm["mcp"], spec.fingers[ray.name].height_mm["mcp"]
        corners = [(meta.length_mm, y, z) for y in (-h / 2, h / 2) for z in (-w / 2, w / 2)]
        zs.append(apply(ray.base @ ray.part_poses()["metacarpal"], corners)[:, 2])
        sleeve, frame = skins[ray.name]
        x0, poly = sleeve.outer[0]
        zs.append(apply(ray.base @ frame, [(x0, y, z) for z, y in poly])[:, 2])
    breadth = float(np.max(np.concatenate(zs)) - np.min(np.concatenate(zs)))
    fingers = {name: _digit_length(ray.part_poses()["metacarpal"], ray.parts["metacarpal"].length_mm,
                                   ray.radii_mm["mcp"], _skin_tip(*skins[name])) for name, ray in rays.items()}
    thumb = build_thumb(spec)
    thumb_len = _digit_length(thumb.part_poses()["metacarpal"], thumb.parts["metacarpal"].length_mm,
                              thumb.radii_mm["mcp"], _skin_tip(*_sleeve(spec, thumb, ("proximal", "distal"), ("ip",))))
    return {"hand_length_mm": length, "hand_breadth_mm": breadth, "finger_length_mm": fingers,
            "thumb_length_mm": thumb_len}


def _sleeve(spec: HandSpec, ray, segs: tuple[str, ...], joints: tuple[str, ...]):
    """A digit's skin sleeve as the build lays it out (rimcad.skins.sleeve.sleeves), and its
    frame (the proximal phalanx's) in the ray's base frame."""
    poses = ray.part_poses()
    inv = np.linalg.inv(poses[segs[0]])
    spans = [(float((inv @ poses[s])[0, 3]) - ray.radii_mm[j], ray.radii_mm[j]) for s, j in zip(segs[1:], joints)]
    sleeve = build_sleeve(spec, ray.name, [ray.parts[s] for s in segs], [inv @ poses[s] for s in segs],
                          poses[segs[0]], spans)
    return sleeve, poses[segs[0]]


def _skin_tip(sleeve, frame: np.ndarray) -> np.ndarray:
    """The sleeve's tip (its cap's outer face, on the axis) in the ray's base frame."""
    return apply(frame, [(sleeve.outer[-1][0], 0.0, 0.0)])[0]


def _digit_length(meta_pose: np.ndarray, meta_length: float, mcp_radius: float, tip: np.ndarray) -> float:
    """MCP rolling contact (the knuckle's joint line) to the tip."""
    contact = apply(meta_pose, [meta_length + mcp_radius, 0.0, 0.0])
    return float(np.linalg.norm(np.asarray(tip) - contact))
