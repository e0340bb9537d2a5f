"""Section 4.4.2's contact area: the 65 mm × 120 mm cylinder gripped at the paper's 200 mA, and
the share of the hand's skin surface that touches it, the thumb's skin excluded as the paper
excludes it, soft palm against rigid (rimcad.sim.grip.rigid_palm).

Measured on the skin's surface, not by counting contact points: the outer surface of every
finger sleeve (the ruled loft between its stations' outer sections, rimcad.skins.sleeve) and of
the palm pad (its outer face over the polar grid, rimcad.skins.palm) is cut into small area
elements, each carried by the body of the skin piece it belongs to (a sleeve's by where its
joints cut it, the pad's by the moving metacarpal under it, as rimcad.sim.skin cuts the pieces),
and moved with that body into the gripped pose. An element touches when its centre lies within
:data:`CONTACT_GAP_MM` of the cylinder's surface or inside it: the model's skin pieces are rigid,
so where the silicone would give, they sink into the object instead, and the area that has sunk
is the area the silicone would have pressed flat. The pad's rim wall is part of the whole; the
fingertips' flat ends are not (1.6 cm² beside the default hand's 304 cm²).

The paper: rigid palm 4.9 ± 0.2 %, soft palm 13.8 ± 0.3 % (2.8 times). This model's pad is rigid
pieces on springs (rimcad.sim.skin), which cannot wrap round an object as silicone does, so the
row is a measurement: it reports both shares and their ratio beside the paper's, and fails only
where the soft palm loses the cylinder or a run goes unstable. A rigid palm that loses it (it
rolls off a small hand's rigid palm, palm-up) touches none of it at the end, and is reported so,
as the payload row reports a rigid palm that cannot hold the can.
"""

from __future__ import annotations

import numpy as np

from rimcad.folder import SCENE_FILE, SIM_DIR
from rimcad.mesh.validity import Finding
from rimcad.sim import grip, scheme
from rimcad.sim.build_folder import BuildFolder
from rimcad.sim.grasp_checks import in_palm
from rimcad.sim.objects import CYLINDER, object_named
from rimcad.sim.rays import load_mujoco
from rimcad.sim.skin import moving_metacarpals, palm_carrier, palm_pad, sleeve_outer_at, sleeve_segments
from rimcad.skins.sleeve import sleeves
from rimcad.units import M_PER_MM

# Design choice: an element within half a millimetre of the cylinder touches it. A numerical
# setting of the measurement (the elements' centres sample a faceted surface); the row also
# reports the shares at GAPS_SHOWN_MM, so a reader sees how much hangs on it.
CONTACT_GAP_MM = 0.5
GAPS_SHOWN_MM = (0.0, 0.5, 1.0)
# Each loft quad (station to station, vertex to vertex) and each pad grid cell is cut into this
# many strips each way (122,400 elements on the default hand). A numerical setting; measured on
# the default hand, soft / rigid palm at 0.5 mm: 9.22 / 6.53 % at 2, 9.46 / 6.72 % at 3,
# 9.39 / 6.85 % at 6, 9.38 / 6.87 % at 10 (README, "Simulation").
SUBDIVISIONS = 6
PAPER_PERCENT = {"rigid palm": 4.9, "soft palm": 13.8}


def _quads(grid: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Area elements of a surface given as rows of points (rows, columns, 3): each quad between
    neighbouring rows and columns, as the bilinear patch through its corners, cut into
    SUBDIVISIONS² pieces; their centres and areas (the area of each piece from the patch's
    tangents at its centre; exact for a planar quad). The columns wrap round when ``closed``."""
    if closed:
        grid = np.concatenate([grid, grid[:, :1]], axis=1)
    a, b, c, d = grid[:-1, :-1], grid[:-1, 1:], grid[1:, :-1], grid[1:, 1:]

    def at(u: float, v: float) -> np.ndarray:  # u across the rows, v along them
        return (1 - u) * (1 - v) * a + (1 - u) * v * b + u * (1 - v) * c + u * v * d

    h = 0.5 / SUBDIVISIONS
    centres, areas = [], []
    for u in (np.arange(SUBDIVISIONS) + 0.5) / SUBDIVISIONS:
        for v in (np.arange(SUBDIVISIONS) + 0.5) / SUBDIVISIONS:
            du, dv = at(u + h, v) - at(u - h, v), at(u, v + h) - at(u, v - h)
            centres.append(at(u, v).reshape(-1, 3))
            areas.append(np.linalg.norm(np.cross(du, dv), axis=-1).reshape(-1))
    return np.vstack(centres), np.concatenate(areas)


def skin_elements(skeleton, side: str) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(MJCF body, element centres in that body's frame (mm), element areas (mm²)) for the
    outer surface of every skin but the thumb's: each finger sleeve's loft, the palm pad's outer
    face and its rim wall."""
    out = []
    for sleeve in sleeves(skeleton):
        if sleeve.ray == skeleton.thumb.name:
            continue
        xs = sorted({x for x, _ in sleeve.outer} | set(sleeve.joints_x))
        rows = np.array([[(x, y, z) for z, y in sleeve_outer_at(sleeve, x)] for x in xs])
        centres, areas = _quads(rows, closed=True)
        pieces = sleeve_segments(skeleton, sleeve)
        piece = np.searchsorted([a for _, a, _, _ in pieces], centres[:, 0], side="right") - 1
        for k, (seg, _, _, to_body) in enumerate(pieces):
            pick = np.clip(piece, 0, len(pieces) - 1) == k
            out.append((scheme.body_name(side, sleeve.ray, seg), centres[pick] @ to_body[:3, :3].T + to_body[:3, 3],
                        areas[pick]))
    pad = palm_pad(skeleton)
    xz = pad.grid()  # (rings + 1, rays, 2): ring 0 is the centre, repeated
    xz[-1] = pad.points(1.0, np.asarray(pad.rim_inset))  # the outer face's rim, drawn in by the draft
    rows = np.concatenate([xz[..., :1], np.asarray(pad.outer)[..., None], xz[..., 1:]], axis=-1)
    face = _quads(rows, closed=True)
    # The rim wall: from the inner face's rim up to the outer face's.
    inner_rim = pad.points(1.0)
    wall = np.array([np.column_stack([inner_rim[:, 0], np.asarray(pad.inner)[-1], inner_rim[:, 1]]), rows[-1]])
    rim = _quads(wall, closed=True)
    centres, areas = np.vstack([face[0], rim[0]]), np.concatenate([face[1], rim[1]])
    movers = moving_metacarpals(skeleton)
    carriers = [palm_carrier(movers, c[[0, 2]]) for c in centres]
    for ray in sorted(set(r for r, _ in carriers)):
        pick = np.array([r == ray for r, _ in carriers])
        frame = next(f for r, f in carriers if r == ray)
        inv = np.linalg.inv(frame)
        body = scheme.palm_name(side) if ray == "palm" else scheme.body_name(side, ray, "metacarpal")
        out.append((body, centres[pick] @ inv[:3, :3].T + inv[:3, 3], areas[pick]))
    return out


def contact_share(model, qpos: np.ndarray, elements, gaps_mm=GAPS_SHOWN_MM) -> dict[float, float]:
    """The share of the elements' area within each gap of the cylinder's surface (or inside it),
    the hand and the cylinder in ``qpos``."""
    mj = load_mujoco()
    data = mj.MjData(model)
    data.qpos[:] = qpos
    mj.mj_kinematics(model, data)
    cyl = model.body(CYLINDER).id
    radius, half = model.geom(CYLINDER).size[:2] / M_PER_MM  # as simulated: scaled to the hand
    c, r_cyl = data.xpos[cyl] / M_PER_MM, data.xmat[cyl].reshape(3, 3)
    total, near = 0.0, {g: 0.0 for g in gaps_mm}
    for body, pts, areas in elements:
        b = model.body(body).id
        world = data.xpos[b] / M_PER_MM + pts @ data.xmat[b].reshape(3, 3).T
        local = (world - c) @ r_cyl  # the cylinder's frame: its axis along z
        radial = np.hypot(local[:, 0], local[:, 1]) - radius
        axial = np.abs(local[:, 2]) - half
        gap = np.where(axial <= 0, radial, np.hypot(np.maximum(radial, 0), axial))
        total += float(areas.sum())
        for g in gaps_mm:
            near[g] += float(areas[gap <= g].sum())
    return {g: near[g] / total for g in gaps_mm}


def check_contact_area(model, build: BuildFolder) -> list[Finding]:
    """The cylinder gripped palm-up at 200 mA by the soft palm and by the rigid one; the share of
    the skin's surface touching it in each, against the paper's (module docstring)."""
    spec = build.spec
    start = in_palm(model, spec.side, CYLINDER, turned=True)
    elements = skin_elements(build.skeleton, spec.side)
    runs = {"soft palm": model, "rigid palm": grip.rigid_palm(model, spec.side)}
    grips = {k: grip.power_grip(m, spec, held=CYLINDER, qpos=start, hold_gravity=None) for k, m in runs.items()}
    shares = {k: contact_share(runs[k], g.qpos, elements) for k, g in grips.items()}
    pct = {k: 100 * s[CONTACT_GAP_MM] for k, s in shares.items()}
    ratio = pct["soft palm"] / pct["rigid palm"] if pct["rigid palm"] else float("inf")
    lost = {k: g.hold_move_mm >= grip.MAX_MOVE_MM for k, g in grips.items()}
    ok = not lost["soft palm"] and all(g.finite and not g.warnings for g in grips.values())
    area = sum(float(a.sum()) for _, _, a in elements)
    cylinder = object_named(build.objects, CYLINDER)
    detail = (f"the {cylinder.diameter_mm:.1f} × {cylinder.height_mm:.1f} mm cylinder "
              f"gripped palm-up at {grips['soft palm'].force_n:.2f} N (the paper's 200 mA); of the skin's outer "
              f"surface, the thumb's excluded ({area / 100:.0f} cm²), within {CONTACT_GAP_MM:g} mm of the cylinder: "
              + ", ".join(f"{k} {pct[k]:.1f} % (the paper {PAPER_PERCENT[k]:g} %; at "
                          + "/".join(f"{g:g}" for g in GAPS_SHOWN_MM) + " mm "
                          + "/".join(f"{100 * shares[k][g]:.1f}" for g in GAPS_SHOWN_MM) + " %)" for k in runs)
              + f"; soft over rigid {ratio:.2f} (the paper 2.8; not reproduced by rigid skin pieces); the cylinder "
              f"moved " + ", ".join(f"{k} {g.hold_move_mm:.2f} mm" + (" (lost)" if lost[k] else "")
                                     for k, g in grips.items())
              + f" over the hold (limit {grip.MAX_MOVE_MM:g} mm)")
    return [Finding(f"{SIM_DIR}/{SCENE_FILE}", "contact area: the cylinder gripped, soft palm and rigid", ok, detail,
                    value=pct["soft palm"], unit="%",
                    figures={"soft palm %": pct["soft palm"], "rigid palm %": pct["rigid palm"],
                             **{f"paper {k} %": v for k, v in PAPER_PERCENT.items()},
                             "soft over rigid": ratio, "skin surface cm2": area / 100})]
