"""The skeleton: every joint frame, rolling radius, part outline, tendon waypoint and Nitinol
path of the hand, in pure numpy. The CAD parts and the MJCF are both drawn from it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rimcad.params.schema import HandSpec
from rimcad.skeleton.finger import NITINOL_ROUTES, SEGMENTS, TENDON_ROUTES, FingerSkeleton, build_finger
from rimcad.skeleton.frames import apply
from rimcad.skeleton.mirror import mirror_skeleton
from rimcad.skeleton.palm import CarpalGeometry, build_carpal, check_seats_apart
from rimcad.skeleton.parts import PartGeometry
from rimcad.skeleton.thumb import CMC1_WIRES, THUMB_SEGMENTS, THUMB_TENDON_ROUTES, ThumbSkeleton, build_thumb
from rimcad.skeleton.walls import check_part

# Which joints each Nitinol wire returns (section 2.2.2), by the wire's name in its ray.
WIRE_JOINTS = {"pip_dip": ("pip", "dip"), "mcp_pos": ("mcp",), "mcp_neg": ("mcp",), "cmc_pos": ("cmc",),
               "cmc_neg": ("cmc",), "ip": ("ip",), "cmc1_pos": ("cmc",), "cmc1_neg": ("cmc",)}


@dataclass(frozen=True)
class Wire:
    """One Nitinol return wire: its centre line in the hand frame in the neutral pose, from the
    crimped end, through every part it runs in, to the free end (or the second crimp)."""

    name: str  # {ray}_{wire}: index_pip_dip, ring_cmc_pos, thumb_cmc1_neg
    joints: tuple[str, ...]  # the joints it returns
    path_mm: np.ndarray
    crimps: int  # 1: fixed-free; 2: crimped at both ends

    @property
    def length_mm(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.path_mm, axis=0), axis=1)))


@dataclass(frozen=True)
class Skeleton:
    spec: HandSpec
    fingers: dict[str, FingerSkeleton]
    thumb: ThumbSkeleton
    carpal: CarpalGeometry

    def finger_parts(self) -> list[PartGeometry]:
        """The rays' parts, finger by finger, proximal to distal."""
        return [f.parts[s] for f in self.fingers.values() for s in SEGMENTS]

    def thumb_parts(self) -> list[PartGeometry]:
        return [self.thumb.parts[s] for s in THUMB_SEGMENTS]

    def parts(self) -> list[PartGeometry | CarpalGeometry]:
        """Every printed part, in a fixed order: the carpal block, the finger rays, the thumb."""
        return [self.carpal, *self.finger_parts(), *self.thumb_parts()]

    def walled_parts(self) -> list[PartGeometry]:
        """The parts whose walls :func:`build_skeleton` checks (rimcad.skeleton.walls), in its
        order: each ray's parts and seat (the seats are the carpal block's), then the thenar guide."""
        return _walled(self.fingers, self.thumb)

    def frames(self, finger_pose=(0.0, 0.0, 0.0), thumb_pose=((0.0, 0.0, 0.0), 0.0, 0.0)) -> dict[str, np.ndarray]:
        """Every part's frame in the hand frame (mm).

        Args:
            finger_pose: (theta_MCP, theta_PIP, CMC fraction) for every finger, radians; DIP
                follows PIP, and a rolling CMC turns by that fraction of its own range.
            thumb_pose: ((CMC flexion, abduction, rotation), theta_MCP, theta_IP), radians.
        """
        mcp, pip, cmc = finger_pose
        out = {self.carpal.name: np.eye(4)}
        for f in self.fingers.values():
            angle = 0.0 if f.cmc_rom_deg is None else float(np.radians(f.cmc_rom_deg[0] + cmc * (f.cmc_rom_deg[1] - f.cmc_rom_deg[0])))
            for seg, t in f.part_poses(mcp, pip, angle).items():
                out[f.parts[seg].name] = f.base @ t
        for seg, t in self.thumb.part_poses(*thumb_pose).items():
            out[self.thumb.parts[seg].name] = self.thumb.base @ t
        return out

    def tendon_routes(self) -> dict[str, list[tuple[str, str]]]:
        """Every tendon ({ray}_{tendon}) as (part name, feature) from its exit channel in the
        carpal block to its anchor; a carpal feature is named ``{seat}:{feature}``."""
        routes = {}
        for f in self.fingers.values():
            for tendon, route in TENDON_ROUTES.items():
                routes[f"{f.name}_{tendon}"] = ([(self.carpal.name, f"{f.name}:{tendon}_exit")]
                                                + [(f.parts[seg].name, feat) for seg, feat in route])
        for tendon, route in THUMB_TENDON_ROUTES.items():
            routes[f"thumb_{tendon}"] = [(self.carpal.name, f"thenar:{feat}") if seg == "guide"
                                         else (self.thumb.parts[seg].name, feat) for seg, feat in route]
        return routes

    def placed_feature(self, frames: dict[str, np.ndarray], part: str, feature: str):
        """A feature's points in the hand frame with the parts at ``frames``, and the outward
        normals of the faces its two ends open on."""
        if part == self.carpal.name:
            seat_name, feature = feature.split(":")
            frame = self.carpal.frames()[seat_name]
            geometry = next(s for f, _, s in self.carpal.seats if f == seat_name)
        else:
            frame = frames[part]
            geometry = next(p for p in self.parts() if p.name == part)
        pts = geometry.feature(feature).array()
        normals = [frame[:3, :3] @ geometry.face_normal(p) for p in (pts[0], pts[-1])]
        return apply(frame, pts), normals

    def tendon_path(self, tendon: str, finger_pose=(0.0, 0.0, 0.0), thumb_pose=((0.0, 0.0, 0.0), 0.0, 0.0)):
        """A tendon's centre line in the hand frame, exit to anchor (channels and free spans)."""
        frames = self.frames(finger_pose, thumb_pose)
        return np.vstack([self.placed_feature(frames, part, feat)[0] for part, feat in self.tendon_routes()[tendon]])

    def nitinol_wires(self) -> dict[str, Wire]:
        """Every Nitinol return wire of the hand, neutral (section 2.2.2)."""
        frames = self.frames()
        wires = {}

        def chain(name, items, crimps):
            """Features in order along the wire; ``~feature`` is one laid out the other way."""
            pts = [self.placed_feature(frames, part, feat.lstrip("~"))[0] for part, feat in items]
            path = np.vstack([p[::-1] if feat.startswith("~") else p for p, (_, feat) in zip(pts, items)])
            key = name.split("_", 1)[1]
            wires[name] = Wire(name, WIRE_JOINTS[key], path, crimps)

        for f in self.fingers.values():
            for wire, route in NITINOL_ROUTES.items():
                chain(f"{f.name}_{wire}", [(f.parts[seg].name, feat) for seg, feat in route], 1)
            if f.cmc_rom_deg is not None:  # crimped in the metacarpal, sliding in the seat
                for key in ("pos", "neg"):
                    chain(f"{f.name}_cmc_{key}", [(f.parts["metacarpal"].name, f"nitinol_cmc_fixed_{key}"),
                                                  (self.carpal.name, f"{f.name}:nitinol_cmc_free_{key}")], 1)
        t = {seg: p.name for seg, p in self.thumb.parts.items()}
        for key in ("pos", "neg"):
            chain(f"thumb_mcp_{key}", [(t["proximal"], f"nitinol_fixed_{key}"), (t["metacarpal"], f"nitinol_free_{key}")], 1)
        chain("thumb_ip", [(t["proximal"], "nitinol_ip_fixed"), (t["distal"], "nitinol_ip_free")], 1)
        for wire in CMC1_WIRES:  # crimped at both ends, through the shaft's tube
            chain(f"thumb_{wire}", [(self.carpal.name, f"~thumb:nitinol_{wire}_pocket"),
                                    (self.carpal.name, f"~thumb:nitinol_{wire}"),
                                    (t["metacarpal"], f"nitinol_{wire}"), (t["metacarpal"], f"nitinol_{wire}_pocket")], 2)
        return wires


def _walled(fingers: dict[str, FingerSkeleton], thumb: ThumbSkeleton) -> list[PartGeometry]:
    return [p for ray in (*fingers.values(), thumb) for p in (*ray.parts.values(), ray.seat)] + [thumb.guide]


def build_skeleton(spec: HandSpec, walls: bool = True) -> Skeleton:
    """Lay out the hand; raises InputError when a feature breaks the minimum wall. A left hand
    is the right one laid out and checked, then mirrored (rimcad.skeleton.mirror). Without
    ``walls`` the wall checks are skipped: the scaling's gap search moves whole rays, which
    changes no wall, and checks the walls of the hand it makes once."""
    fingers = {name: build_finger(spec, f) for name, f in spec.fingers.items()}
    thumb = build_thumb(spec)
    if walls:
        for part in _walled(fingers, thumb):
            check_part(spec, part)
    carpal = build_carpal([(name, f.seat_frame, f.seat) for name, f in fingers.items()]
                          + [("thumb", thumb.seat_frame, thumb.seat), ("thenar", thumb.guide_frame, thumb.guide)],
                          spec.palm.wrist_flat_mm, spec.min_wall_mm)
    if walls:
        check_seats_apart(spec, carpal)
    skeleton = Skeleton(spec, fingers, thumb, carpal)
    return mirror_skeleton(skeleton) if spec.side == "left" else skeleton


__all__ = ["SEGMENTS", "THUMB_SEGMENTS", "ThumbSkeleton", "CarpalGeometry", "FingerSkeleton", "PartGeometry", "Skeleton",
           "Wire", "build_skeleton"]
