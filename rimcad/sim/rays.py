"""The rays as the simulation checks see them: each finger's and the thumb's named joints, their
ranges and chain from the skeleton, a tendon's length and moment arms along the skeleton's own
path (the reference the model is held to), and what a tendon's pull reads off the model."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from rimcad.params.schema import THUMB_JOINTS
from rimcad.sim import scheme
from rimcad.sim.state import equality_residuals_rad
from rimcad.skeleton.bodies import tendon_routes
from rimcad.units import M_PER_MM

EXCURSION_STEP_RAD = 1e-5  # central differences of the skeleton's path length


def load_mujoco():
    import mujoco

    return mujoco


@dataclass(frozen=True)
class Ray:
    """A finger or the thumb, seen by the checks: its named joints (short keys), their ranges
    from the skeleton, and its chain as a function of those angles."""

    name: str
    skel: object  # FingerSkeleton or ThumbSkeleton
    keys: tuple[str, ...]  # "cmc", "mcp", "pip" | "cmc_flexion", ..., "mcp", "ip"
    ranges_rad: dict[str, tuple[float, float]]
    drives: dict[str, str]  # tendon → the joint it is meant to drive (section 2.2.1)
    leaves: dict[str, tuple[str, ...]]  # tendon → joints it must leave alone
    shown: tuple[str, ...]  # every joint the pulls report (a DIP, which follows, included)

    @property
    def thumb(self) -> bool:
        return self.name == scheme.THUMB

    def args(self, q: dict[str, float]):
        if self.thumb:
            return (tuple(q.get(f"cmc_{a}", 0.0) for a, _ in scheme.CMC_AXES), q.get("mcp", 0.0), q.get("ip", 0.0))
        return q.get("mcp", 0.0), q.get("pip", 0.0), q.get("cmc", 0.0)

    def poses(self, q: dict[str, float]) -> dict[str, np.ndarray]:
        return self.skel.part_poses(*self.args(q))

    def tip_hand_mm(self, q: dict[str, float]) -> np.ndarray:
        return self.skel.in_hand(self.skel.tip(*self.args(q)))

    def joint(self, side: str, key: str) -> str:
        return scheme.joint_name(side, self.name, key)


def rays(skeleton) -> list[Ray]:
    out = []
    for f in skeleton.fingers.values():
        keys = (("cmc",) if f.cmc_rom_deg is not None else ()) + ("mcp", "pip")
        rng = {k: tuple(np.radians(f.cmc_rom_deg if k == "cmc" else f.rom_deg[k])) for k in keys}
        out.append(Ray(f.name, f, keys, rng, {"flexion": "pip", "lumbrical": "mcp"},
                       {"lumbrical": ("pip", "dip")}, keys + ("dip",)))
    t = skeleton.thumb
    keys = tuple(f"cmc_{a}" for a, _ in scheme.CMC_AXES) + THUMB_JOINTS
    rng = {f"cmc_{a}": (-math.radians(t.cmc_limits_deg[a]), math.radians(t.cmc_limits_deg[a])) for a, _ in scheme.CMC_AXES}
    rng.update({j: tuple(np.radians(t.rom_deg[j])) for j in THUMB_JOINTS})
    # The thumb's flexion tendon ends in the distal phalanx (IP), its lumbrical in the proximal
    # one (MCP); each thenar tendon must turn the CMC 1 as the skeleton's moment arms about the
    # ball joint say (:func:`thenar_reach`).
    out.append(Ray(t.name, t, keys, rng, {"flexion": "ip", "lumbrical": "mcp"}, {"lumbrical": ("ip",)}, keys))
    return out


def reference_length_mm(skeleton, ray: Ray, tendon: str, q: dict[str, float]) -> float:
    """The tendon's length along the skeleton's waypoints at a pose: its route
    (``Skeleton.tendon_routes``, channels in the carpal block included) placed by
    ``Skeleton.placed_feature`` with the ray's parts at that pose."""
    poses = ray.poses(q)
    frames = {ray.skel.parts[seg].name: ray.skel.base @ t for seg, t in poses.items()}
    pts = np.vstack([skeleton.placed_feature(frames, part, feat)[0]
                     for part, feat in tendon_routes(skeleton, ray.name)[tendon]])
    return float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))


def skeleton_moment_arm_m(skeleton, ray: Ray, tendon: str, key: str, q: dict[str, float]) -> float:
    """−d(path length)/dθ of the skeleton's tendon waypoints, in m (positive: pulling flexes)."""
    h = EXCURSION_STEP_RAD
    up, down = dict(q), dict(q)
    up[key] = q.get(key, 0.0) + h
    down[key] = q.get(key, 0.0) - h
    d = (reference_length_mm(skeleton, ray, tendon, up) - reference_length_mm(skeleton, ray, tendon, down)) / (2 * h)
    return -d * M_PER_MM


def joint_grid(ray: Ray, steps: int, cmc_steps: int) -> list[dict[str, float]]:
    """Poses over the ray's ranges: ``steps`` per flexion joint, ``cmc_steps`` per CMC rotation."""
    axes = [np.linspace(*ray.ranges_rad[k], cmc_steps if k.startswith("cmc") else steps) for k in ray.keys]
    return [dict(zip(ray.keys, map(float, combo))) for combo in itertools.product(*axes)]


def coupling_errors_deg(model, data, prefix: str) -> tuple[float, float]:
    """(largest rolling-helper error, DIP coupling error) in degrees, for names under ``prefix``."""
    res = equality_residuals_rad(model, data)
    rolling = [abs(v) for k, v in res.items() if k.startswith(prefix) and "_roll" in k]
    dip = [abs(v) for k, v in res.items() if k.startswith(prefix) and k.endswith("_coupling")]
    return math.degrees(max(rolling, default=0.0)), math.degrees(max(dip, default=0.0))


def tendon_jacobian(model, data, tendon_id: int) -> np.ndarray:
    """d(ten_length)/dq of one tendon as a dense row (nv). MuJoCo ≥ 3.3 keeps ten_J sparse, its
    row structure in mjModel (earlier versions: in mjData, or ten_J dense)."""
    J = np.asarray(data.ten_J)
    if J.ndim == 2:
        return J[tendon_id].copy()
    owner = model if hasattr(model, "ten_J_rowadr") else data
    adr, nnz = int(owner.ten_J_rowadr[tendon_id]), int(owner.ten_J_rownnz[tendon_id])
    row = np.zeros(model.nv)
    row[np.asarray(owner.ten_J_colind[adr:adr + nnz])] = J[adr:adr + nnz]
    return row


def in_palm_frame(model, data, side: str, point_world: np.ndarray) -> np.ndarray:
    """A world point in the hand frame (rh_palm's body frame), wherever the scene puts the hand."""
    palm = model.body(scheme.palm_name(side)).id
    return data.xmat[palm].reshape(3, 3).T @ (point_world - data.xpos[palm])


def ray_tendons(model, side: str, ray: Ray) -> list[str]:
    """The ray's tendons as the model names them (every actuated tendon under its prefix)."""
    pre = f"{scheme.prefix(side)}_{ray.name}_"
    return [model.tendon(i).name.removeprefix(pre) for i in range(model.ntendon) if model.tendon(i).name.startswith(pre)]
