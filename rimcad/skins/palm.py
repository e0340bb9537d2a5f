"""The palm skin's layout: a pad over the palmar faces of the carpal block and the five
metacarpals (the thenar is the pad over the thumb's), with an air pocket inside. Pure numpy.

The pad lies between two height fields over the palm plane (y palmar, in the hand frame):
its inner face follows the skeleton's palmar envelope plus the fit, bridging the gaps between
rays as a membrane; its outer face is the inner one smoothed plus the pad's thickness, thinning
to its rim. Both faces being height fields in y, the mold parts on the inner face's rim: the
skeleton-shaped dorsal piece pulls off dorsally, the cover palmarly, with no undercut.

The surfaces are sampled on a polar grid round the centre of the pad's outline (rings × rays),
so the outline is followed exactly at the rim. The air pocket is a flat slot from the wrist
edge (its floor a shallow vee), cast round a blade-shaped core that is pulled out through its
mouth; the pad is raised over the slot where needed to keep the pocket's wall, and the mouth is
sealed with silicone.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass

import numpy as np

from rimcad.errors import InputError
from rimcad.skeleton import Skeleton
from rimcad.skeleton.parts import PartGeometry

SMOOTHING_PASSES = 40  # the outer face: the inner one relaxed this many times
FILL_PASSES = 400  # the bridged gaps between rays: a membrane relaxed to convergence
DILATION = 1
RIDGE_NEIGHBOURS = 6
BUMP_SLOPE = 0.6  # the raised pad over the pocket falls off at this slope (about 31°)
# Design choice: the pocket's floor rises this steeply from its middle line to either side, so
# that when the mold is poured palm up a bubble caught under the core's blade runs out
# to its sides and up past them to the vents, instead of staying under a flat face.
POCKET_VEE_DEG = 5.0


@dataclass(frozen=True)
class PalmGeometry:
    name: str
    frame: tuple[tuple[float, ...], ...]  # the hand frame itself
    centre: tuple[float, float]  # (x, z) of the polar grid
    directions: tuple[tuple[float, float], ...]  # unit (x, z) per ray of the grid
    radius: tuple[float, ...]  # outline's distance along each ray
    rings: int
    inner: tuple[tuple[float, ...], ...]  # y of the inner face: centre row, then ring by ring
    outer: tuple[tuple[float, ...], ...]  # y of the outer face
    rim_inset: tuple[float, ...]  # the outer face's rim is this much inside the inner one's: draft
    pocket: tuple[tuple[float, float, float], tuple[float, float, float]]  # slot box (lo, hi), hand frame
    seal_x: float  # the sealed plug fills the slot up to here
    fit_mm: float
    # Within its box, the slot narrows away from its mouth by this draft on every face (the
    # core's, so its blade pulls free), and its floor is a shallow vee (POCKET_VEE_DEG).
    pocket_draft_deg: float
    pocket_vee_deg: float
    kind: str = "palm"
    ray: str = "palm"

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(asdict(self), sort_keys=True).encode()).hexdigest()

    def points(self, rho: float | np.ndarray, inset: np.ndarray | None = None) -> np.ndarray:
        """(x, z) of the grid ring at fraction ``rho`` of the outline (one row per ray)."""
        u, r = np.asarray(self.directions), np.asarray(self.radius)
        reach = r * rho - (0.0 if inset is None else inset)
        return np.asarray(self.centre) + u * reach[:, None]

    def grid(self) -> np.ndarray:
        """(x, z) of every grid point, ring by ring from the centre: (rings + 1, rays, 2), the
        rows of :attr:`inner` and :attr:`outer`."""
        return np.array([self.points(r) for r in np.arange(self.rings + 1) / self.rings])


def _pieces(part: PartGeometry) -> list[tuple]:
    """A part's bounding volume as convex slabs: (x0, x1, (y_lo, y_hi, z_lo, z_hi) at x0 and at
    x1), linear between; the body in three (its rolling ends beyond 0 and L) and each lug's box."""
    def reach(end):
        return max(b.radius_mm for b in end.bands) if end else 0.0

    def sym(w, h):
        return (-h / 2, h / 2, -w / 2, w / 2)

    L = part.length_mm
    lo, hi = -reach(part.proximal_end), L + reach(part.distal_end)
    (w0, w1), (h0, h1) = part.width_mm, part.height_mm
    out = [(0.0, L, sym(w0, h0), sym(w1, h1))]
    if lo < 0:
        out.append((lo, 0.0, sym(w0, h0), sym(w0, h0)))
    if hi > L:
        out.append((L, hi, sym(w1, h1), sym(w1, h1)))
    for lug in part.lugs:
        x0, x1, *section = lug.box()
        out.append((x0, x1, tuple(section), tuple(section)))
    return out


def palmar_envelope(xz: np.ndarray, placed: list[tuple[np.ndarray, PartGeometry]]) -> np.ndarray:
    """The palmar-most y of any part above each (x, z) (NaN where the vertical line misses
    them all): the line clipped by each convex slab's six half-spaces, in the part's frame."""
    best = np.full(len(xz), -np.inf)
    for frame, part in placed:
        r, o = frame[:3, :3], frame[:3, 3]
        q0 = (np.column_stack([xz[:, 0], np.zeros(len(xz)), xz[:, 1]]) - o) @ r  # t = 0, local
        d = r.T @ np.array([0.0, 1.0, 0.0])
        for x0, x1, s0, s1 in _pieces(part):
            k = [(b - a) / (x1 - x0) for a, b in zip(s0, s1)]
            # bound(x) = s0 + k (x − x0); each constraint a·q + c ≤ 0 becomes α + β t ≤ 0.
            rows = [((1, 0, 0), -x1), ((-1, 0, 0), x0),
                    ((-k[1], 1, 0), -(s0[1] - k[1] * x0)), ((k[0], -1, 0), s0[0] - k[0] * x0),
                    ((-k[3], 0, 1), -(s0[3] - k[3] * x0)), ((k[2], 0, -1), s0[2] - k[2] * x0)]
            t_lo, t_hi = np.full(len(xz), -np.inf), np.full(len(xz), np.inf)
            ok = np.ones(len(xz), bool)
            for a, c in rows:
                a = np.asarray(a, float)
                alpha, beta = q0 @ a + c, float(a @ d)
                if abs(beta) < 1e-12:
                    ok &= alpha <= 0
                elif beta > 0:
                    t_hi = np.minimum(t_hi, -alpha / beta)
                else:
                    t_lo = np.maximum(t_lo, -alpha / beta)
            hit = ok & (t_lo <= t_hi)
            best = np.where(hit, np.maximum(best, t_hi), best)
    return np.where(np.isfinite(best), best, np.nan)


def _ridges(placed: list[tuple[np.ndarray, PartGeometry]], per_edge: int = 8) -> np.ndarray:
    """Points along every edge of every slab, in the hand frame."""
    t = np.linspace(0, 1, per_edge)[:, None]
    out = []
    for frame, part in placed:
        local = []
        for x0, x1, s0, s1 in _pieces(part):
            # Corner index bits: end (4), y bound (2), z bound (1); an edge joins two corners
            # that differ in one bit.
            c = np.array([(x, y, z) for x, s in ((x0, s0), (x1, s1)) for y in s[:2] for z in s[2:]])
            local += [c[i] + t * (c[j] - c[i]) for i in range(8) for j in range(i + 1, 8)
                      if bin(i ^ j).count("1") == 1]
        pts = np.vstack(local)
        out.append(pts @ frame[:3, :3].T + frame[:3, 3])
    return np.vstack(out)


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull, counter-clockwise in (x, z) (monotone chain)."""
    pts = sorted(map(tuple, np.round(points, 9)))

    def turn(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and turn(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


def _ray_exit(c: np.ndarray, u: np.ndarray, poly: np.ndarray) -> tuple[float, np.ndarray]:
    """Distance along ``u`` from ``c`` to a convex polygon's boundary, and the edge's outward normal."""
    best, normal = np.inf, None
    for p, q in zip(poly, np.roll(poly, -1, axis=0)):
        e = q - p
        m = np.array([[u[0], -e[0]], [u[1], -e[1]]])
        if abs(np.linalg.det(m)) < 1e-12:
            continue
        t, s = np.linalg.solve(m, p - c)
        if t > 0 and -1e-9 <= s <= 1 + 1e-9 and t < best:
            n = np.array([e[1], -e[0]])
            best, normal = t, n / np.linalg.norm(n)
    return float(best), normal


def _neighbours_mean(field: np.ndarray) -> np.ndarray:
    """Mean of each grid value's neighbours: along its ring either side and the rings in and out
    (the centre row's neighbours are all of ring 1)."""
    out = np.empty_like(field)
    ring = field[1:]
    inner = np.vstack([np.full((1, field.shape[1]), field[0].mean()), ring[:-1]])
    outer = np.vstack([ring[1:], ring[-1:]])
    out[1:] = (np.roll(ring, 1, axis=1) + np.roll(ring, -1, axis=1) + inner + outer) / 4
    out[0] = field[1].mean()
    return out


def _relax(field: np.ndarray, fixed: np.ndarray, passes: int) -> np.ndarray:
    f = field.copy()
    for _ in range(passes):
        f = np.where(fixed, f, _neighbours_mean(f))
    return f


def _smoothstep(t: np.ndarray) -> np.ndarray:
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3 - 2 * t)


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Each point's (rows of ``p``) distance to the segment from ``a`` to ``b``."""
    e = b - a
    t = np.clip(((p - a) @ e) / (e @ e), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * e), axis=1)


def palm_parts(skeleton: Skeleton) -> list[tuple[np.ndarray, PartGeometry]]:
    """The parts under the pad, placed in the hand: every carpal seat and the five metacarpals."""
    frames = skeleton.frames()
    placed = [(np.asarray(frame), seat) for _, frame, seat in skeleton.carpal.seats]
    placed += [(frames[f.parts["metacarpal"].name], f.parts["metacarpal"]) for f in skeleton.fingers.values()]
    placed.append((frames[skeleton.thumb.parts["metacarpal"].name], skeleton.thumb.parts["metacarpal"]))
    return placed


def _outline(skeleton: Skeleton, margin: float, gap: float) -> np.ndarray:
    """The pad's outline in (x, z): the hull of the palm's parts seen from the palm, each ray cut
    ``gap`` short of its MCP rolling centre, grown by ``margin``."""
    frames = skeleton.frames()
    pts = []
    for frame, part in palm_parts(skeleton):
        lo = -max((b.radius_mm for b in part.proximal_end.bands), default=0.0) if part.proximal_end else 0.0
        hi = part.length_mm - gap if part.segment == "metacarpal" else part.length_mm
        for x in (lo, hi):
            for z in (-part.half_width(x), part.half_width(x)):
                for y in (-part.half_height(x), part.half_height(x)):
                    p = frame @ np.array([x, y, z, 1.0])
                    pts.append((p[0], p[2]))
    del frames
    pts = np.array(pts)
    circle = [(margin * math.cos(a), margin * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)]
    return _hull(np.vstack([pts + c for c in circle]))


def build_palm(skeleton: Skeleton) -> PalmGeometry:
    spec = skeleton.spec
    p, m = spec.skin.palm, spec.skin.mold
    poly = _outline(skeleton, p.margin_mm, p.distal_gap_mm)
    centre = poly.mean(axis=0)
    perimeter = float(np.sum(np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1)))
    n_rays = max(48, int(math.ceil(perimeter / p.grid_mm)))
    angles = np.linspace(0, 2 * math.pi, n_rays, endpoint=False)
    u = np.column_stack([np.cos(angles), np.sin(angles)])
    exits = [_ray_exit(centre, d, poly) for d in u]
    radius = np.array([e[0] for e in exits])
    normals = np.array([e[1] for e in exits])
    rings = max(8, int(math.ceil(radius.max() / p.grid_mm)))
    rho = np.arange(rings + 1) / rings
    xz = np.array([centre + u * (radius * r)[:, None] for r in rho])  # (rings + 1, rays, 2)
    xz[0] = centre
    env = palmar_envelope(xz.reshape(-1, 2), palm_parts(skeleton)).reshape(rings + 1, n_rays)
    # DILATION cells round each sample: a part's edge or corner between samples (a tilted box's
    # corner peaks between them) stays under the membrane.
    n = DILATION
    padded = np.nan_to_num(np.vstack([env[:1]] * n + [env] + [env[-1:]] * n), nan=-np.inf)
    dil = np.max(np.stack([np.roll(padded, s, axis=1)[n + k:rings + 1 + n + k]
                           for s in range(-n, n + 1) for k in range(-n, n + 1)]), axis=0)
    # Every slab's edges, sampled: the grid vertices round each sample are raised to it, so a
    # ridge or corner between samples stays under the membrane too.
    from scipy.spatial import cKDTree

    ridge = _ridges(palm_parts(skeleton))
    if len(ridge):
        flat = dil.reshape(-1).copy()
        _, idx = cKDTree(xz.reshape(-1, 2)).query(ridge[:, [0, 2]], k=RIDGE_NEIGHBOURS)
        for col in range(idx.shape[1]):
            np.maximum.at(flat, idx[:, col], ridge[:, 1])
        dil = flat.reshape(dil.shape)
        dil[0] = dil[0].max()  # the centre: one vertex
    known = np.isfinite(dil)
    if not known.any():
        raise InputError("no skeleton part lies under the palm skin", file=spec.source, key="skin.palm.margin_mm")
    start = np.where(known, dil, dil[known].mean())
    inner = _relax(start, known, FILL_PASSES) + p.fit_mm
    # Thickness: the full pad inside, thinning to the rim over rim_mm, except along the wrist
    # edge (where the pocket opens and the pad meets the wrist).
    pts = xz.reshape(-1, 2)
    d = np.full(len(pts), np.inf)
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        e = b - a
        outward = np.array([e[1], -e[0]]) / np.linalg.norm(e)
        if outward[0] < -0.7:  # faces the wrist
            continue
        d = np.minimum(d, segment_distance(pts, a, b))
    thick = (p.edge_mm + (p.thickness_mm - p.edge_mm) * _smoothstep(d / p.rim_mm)).reshape(inner.shape)
    outer = np.maximum(_relax(inner, np.zeros_like(known), SMOOTHING_PASSES) + thick, inner + p.edge_mm)
    # The pocket: a slot from outside the wrist edge, its floor a wall above the inner face
    # under it, its roof a wall below the outer face (raised where needed).
    q = p.pocket
    z0, z1 = q.centre_z_mm - q.width_mm / 2, q.centre_z_mm + q.width_mm / 2
    x_out = float(poly[:, 0].min()) - 1.0
    x_end = float(poly[:, 0].min()) + q.length_mm
    # The walls round the slot, and one cell more (the faces between samples are linear).
    reach = q.wall_mm + p.grid_mm
    under = (pts[:, 0] <= x_end + reach) & (pts[:, 1] >= z0 - reach) & (pts[:, 1] <= z1 + reach)
    if not under.any():
        raise InputError("the air pocket lies outside the palm skin", file=spec.source, key="skin.palm.pocket.centre_z_mm",
                         value=q.centre_z_mm)
    # The floor: a wall above the highest inner face under the slot, its middle line; from
    # there it rises in a shallow vee to either side (POCKET_VEE_DEG).
    floor = float(inner.reshape(-1)[under].max()) + q.wall_mm
    roof = floor + q.thickness_mm
    dx = np.maximum(pts[:, 0] - x_end - reach, 0.0)
    dz = np.maximum(np.maximum(z0 - reach - pts[:, 1], pts[:, 1] - z1 - reach), 0.0)
    bump = roof + q.wall_mm - BUMP_SLOPE * np.hypot(dx, dz)
    outer = np.maximum(outer, bump.reshape(outer.shape))
    # The mouth: where the slot leaves the pad, its farthest point along x; the seal fills to
    # seal_mm past it.
    mouth = max(_wrist_x(poly, z) for z in np.linspace(z0, z1, 9))
    height = outer[-1] - inner[-1]
    cos = np.abs(np.einsum("ij,ij->i", u, normals))
    inset = _drafted(xz[-1], u, inner[-1], outer[-1],
                     height * math.tan(math.radians(m.draft_deg)) / np.maximum(cos, 0.2), m.draft_deg)
    return PalmGeometry(
        name="palm_skin", frame=tuple(map(tuple, np.eye(4))), centre=tuple(np.round(centre, 9)),
        directions=tuple(map(tuple, np.round(u, 12))), radius=tuple(np.round(radius, 9)), rings=rings,
        inner=tuple(map(tuple, np.round(inner, 9))), outer=tuple(map(tuple, np.round(outer, 9))),
        rim_inset=tuple(np.round(inset, 9)),
        pocket=((x_out, floor, z0), (x_end, roof, z1)), seal_x=round(mouth + q.seal_mm, 9), fit_mm=p.fit_mm,
        pocket_draft_deg=m.core_draft_deg, pocket_vee_deg=POCKET_VEE_DEG)


def _rim_drafts(rim: np.ndarray, u: np.ndarray, y_in: np.ndarray, y_out: np.ndarray, inset: np.ndarray) -> np.ndarray:
    """The draft (degrees, along +y) of the pad's rim wall between each ray and the next: the
    wall from the inner face's rim up to the outer face's, drawn inset along the rays, its quad
    split either way (whichever way the mesh splits it), the lesser of the four triangles."""
    bottom = np.column_stack([rim[:, 0], y_in, rim[:, 1]])
    top_xz = rim - u * inset[:, None]
    top = np.column_stack([top_xz[:, 0], y_out, top_xz[:, 1]])
    bj, bk, tj, tk = bottom, np.roll(bottom, -1, axis=0), top, np.roll(top, -1, axis=0)
    centre = rim.mean(axis=0)
    worst = np.full(len(rim), 90.0)
    for a, b, c in ((bj, bk, tk), (bj, tk, tj), (bj, bk, tj), (bk, tk, tj)):
        n = np.cross(b - a, c - a)
        mid = (a + b + c) / 3
        out = mid[:, [0, 2]] - centre  # away from the pad's middle
        n *= np.sign(np.einsum("ij,ij->i", n[:, [0, 2]], out))[:, None]
        worst = np.minimum(worst, np.degrees(np.arcsin(n[:, 1] / np.linalg.norm(n, axis=1))))
    return worst


def _drafted(rim: np.ndarray, u: np.ndarray, y_in: np.ndarray, y_out: np.ndarray, inset: np.ndarray,
             draft_deg: float) -> np.ndarray:
    """The rim's insets, grown where a wall triangle between two rays has less than the draft:
    where the rim's height changes quickly along the outline, or a ray meets it obliquely, the
    inset that gives one ray the draft leaves the triangle beside it short of it."""
    inset = inset.copy()
    target = math.tan(math.radians(draft_deg))
    for _ in range(50):
        draft = _rim_drafts(rim, u, y_in, y_out, inset)
        short = draft < draft_deg
        if not short.any():
            break
        grow = np.ones(len(rim))
        factor = target / np.tan(np.radians(np.clip(draft, 0.05, None))) * 1.02
        for j in np.nonzero(short)[0]:  # both rays of the wall between them
            for i in (j, (j + 1) % len(rim)):
                grow[i] = max(grow[i], float(factor[j]))
        inset *= grow
    return inset


def _wrist_x(poly: np.ndarray, z: float) -> float:
    """The outline's least x at ``z`` (its wrist side)."""
    xs = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        if (a[1] - z) * (b[1] - z) <= 0 and a[1] != b[1]:
            xs.append(a[0] + (z - a[1]) / (b[1] - a[1]) * (b[0] - a[0]))
    return min(xs) if xs else float(poly[:, 0].min())
