"""Per-user hands: a few measurements in, a whole parameter set out (issue 6).

A person is described by what a ruler measures (README, "Sizing a hand to a person"):

- ``hand_length_mm``: wrist crease to the middle fingertip, hand flat, fingers straight;
- ``hand_breadth_mm``: across the metacarpal heads, from the index knuckle's radial side to the
  little knuckle's ulnar side;
- optionally ``finger_length_mm`` per finger and ``thumb_length_mm``: from the knuckle (the MCP
  joint line, where the digit bends) to its tip.

Each is matched on the base hand, never typed in, over its skin as a person's hand is measured
over theirs (:func:`measure`): the wrist crease is the carpal block's wrist face (design choice:
the block stands for the carpal rows, and the distal wrist crease lies over their proximal
edge), the breadth spans the index's and the little finger's skin sleeves where they start at
the knuckles, a finger's length is its MCP rolling contact to its sleeve's tip (Table 1's three
lengths, the sleeve's fit and tip wall added). The base hand's own measurements therefore give
scale factors of exactly 1 and the base hand itself.

The rules (:data:`RULES`, one line per parameter, with the reason): anatomical lengths scale,
lengthwise by the hand length and across by the breadth; each finger by its own length if
measured, else all by the middle finger's, so Table 1's proportions hold; rolling radii (and the
section heights they bound, h ≤ 2r) follow the finger segments. Sections and radii grow with a
hand but never shrink below the base's, whose walls are already at their minimum (see
:data:`RULES`' comment). Across the hand, a narrower hand than the base's layout closes the gaps
between neighbouring rays, each down to the floor the skeleton's clearance check
(:mod:`rimcad.skeleton.clearance`) allows at this hand's lengths (:func:`gap_floors`). Stock
hardware does not scale: the Nitinol wire and its bore, crimp sleeves, tendon and channel,
bearing, shaft and screws, nor the print's minimum wall and the alignment tongue, which the
printer sets. A hand that breaks any rule of :mod:`rimcad.params.rules`,
:mod:`rimcad.skeleton.walls` or the clearance check, or whose mold pieces do not fit the
printer's bed (:func:`molds_fit_the_bed`), is refused, and the refusal names the
measurement to change and the limit it crosses (found by bisection on those same rules, or for
the breadth read off the gaps' floors, so the guard rails are the design's own and never a
second copy of them).
"""

from __future__ import annotations

import dataclasses
import fnmatch
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rimcad.errors import InputError
from rimcad.params.load import _Reader, dump_hand, load_hand, parse_hand
from rimcad.params.schema import FINGERS, SIDES, HandSpec
from rimcad.skeleton.finger import build_finger
from rimcad.skeleton.frames import apply
from rimcad.skeleton.thumb import build_thumb

USER_KEYS = ("base", "measurements")
USER_OPTIONAL = ("name", "side")
MEASUREMENT_KEYS = ("hand_length_mm", "hand_breadth_mm")
MEASUREMENT_OPTIONAL = ("finger_length_mm", "thumb_length_mm")
# Plausibility bounds, to catch a unit slip (cm for mm) before any rule is tried; design choice,
# wide around the adult range (README: ANSUR II 5th-percentile women to 95th-percentile men).
# Within them, the design's own rules set the real limits.
PLAUSIBLE_MM = {"hand_length_mm": (100.0, 300.0), "hand_breadth_mm": (40.0, 150.0),
                "finger_length_mm": (30.0, 150.0), "thumb_length_mm": (25.0, 120.0)}
# The measurement a limit is reported for is found to this (mm); the limit is rounded to 0.1 mm
# toward the side the design can make.
LIMIT_RESOLUTION_MM = 0.05

# factor: "length" (palm and carpals, lengthwise), "breadth" (across), "radii" (the middle
# finger's), "finger" (the finger the key names), "thumb", "fixed"; "section_*" is that factor
# but never below 1: cross-sections, rolling radii and the features placed in them grow with a
# hand but do not shrink below the base's, whose walls already sit at their minimum around the
# stock hardware (the paper's hand keeps 1.22 mm between the little middle phalanx's Nitinol
# bore and flexion anchor against print.min_wall_mm = 1.2; scaled 1 % shorter, it fails).
# "gaps" (the rays' lateral layout, base_mm's z): a broader hand spreads every ray with the
# breadth; a narrower one closes the gaps between neighbouring rays, each no further than the
# skeleton's clearance check (rimcad.skeleton.clearance) lets it at this hand's lengths (see
# gap_floors). The sections themselves do not shrink: the coupling pair's anchors sit 0.25 mm
# from the little distal phalanx's sides and 1.2 mm from the index distal's crimp pocket, so a
# proportionally narrower finger loses its walls before the palm gains much (README, "Limits").
# Lists give one factor per component (x along the hand, y palmar, z across).
RULES: tuple[tuple[str, str | tuple[str, ...], str], ...] = (
    ("joints.*.rolling_radius_mm", "section_radii", "a joint's size follows its segments' (segment = r + body + r)"),
    ("joints.*.coupling_radius_mm", "section_radii", "eq. (1): inner radii in proportion to the outer ones"),
    ("joints.*.rom_deg", "fixed", "angles (Table 6)"),
    ("fingers.*.proximal_length_mm", "finger", "Table 1 proportions within the finger"),
    ("fingers.*.middle_length_mm", "finger", "Table 1 proportions within the finger"),
    ("fingers.*.distal_length_mm", "finger", "Table 1 proportions within the finger"),
    ("fingers.*.metacarpal_length_mm", "length", "the palm's length"),
    ("fingers.*.carpal_offset_mm", "length", "the carpals' length (Table 5 link 2)"),
    ("fingers.*.base_mm", ("length", "section_breadth", "gaps"), "the rays' layout: along, the arch, and "
     "across: the gaps between rays close for a narrower hand down to each pair's clearance"),
    ("fingers.*.splay_deg", "fixed", "angles"),
    ("fingers.*.roll_deg", "fixed", "angles (the carpal arch, section 2.1.2)"),
    ("fingers.*.cmc.joint", "fixed", "the joint type (Table 2)"),
    ("fingers.*.cmc.rolling_radius_mm", "section_length", "the CMC joint's size follows the metacarpal base"),
    ("fingers.*.cmc.rom_deg", "fixed", "angles (Table 2)"),
    ("fingers.*.width_mm.*", "section_breadth", "sections across the hand"),
    ("fingers.*.height_mm.base", "section_length", "bounded by the CMC rolling circle (h ≤ 2r)"),
    ("fingers.*.height_mm.*", "section_radii", "bounded by the rolling circle (h ≤ 2r)"),
    ("thumb.metacarpal_length_mm", "length", "the thenar metacarpal lies in the palm"),
    ("thumb.proximal_length_mm", "thumb", "the thumb's own length"),
    ("thumb.distal_length_mm", "thumb", "the thumb's own length"),
    ("thumb.joints.*.rolling_radius_mm", "section_thumb", "a joint's size follows its segments'"),
    ("thumb.joints.*.rom_deg", "fixed", "angles"),
    ("thumb.cmc.centre_mm", "index_seat", "the thumb's seat is the stock bearing's size: it keeps its overlap "
     "with the index seat (one carpal block), so it moves with that seat's radial and palmar edges"),
    ("thumb.cmc.*_deg", "fixed", "angles; the bearing's tilt is the stock bearing's"),
    ("thumb.cmc.bearing_*", "fixed", "a stock spherical bearing"),
    ("thumb.cmc.shaft_*", "fixed", "a stock shaft tube and its fit"),
    ("thumb.cmc.base_gap_mm", "fixed", "set by the stock bearing's tilt"),
    ("thumb.width_mm.*", "section_breadth", "sections across the hand"),
    ("thumb.height_mm.base", "fixed", "holds the stock shaft"),
    ("thumb.height_mm.*", "section_thumb", "bounded by the thumb's rolling circles (h ≤ 2r)"),
    ("palm.carpal_depth_mm", "length", "the carpals' length"),
    ("palm.carpal_width_mm", "section_breadth", "the carpals' breadth"),
    ("palm.carpal_height_mm", "section_length", "as the metacarpal bases it meets"),
    ("palm.mount_*", "fixed", "stock M2 screws"),
    ("palm.wrist_flat_mm", "length", "the seats' stagger along the hand, which the rays' bases set"),
    ("nitinol.mcp_pair_spacing_mm", "fixed", "two stock crimp sleeves side by side and a wall"),
    ("nitinol.*", "fixed", "stock wire, bore fit and crimp sleeves"),
    ("tendon.exit_setback_mm", "section_radii", "clears the rolling contact, which scales with r"),
    ("tendon.lumbrical_lateral_mm", "section_breadth", "placed across the section"),
    ("tendon.coupling_lateral_mm", "section_breadth", "placed across the section"),
    ("tendon.*", "fixed", "stock line, its channel, anchor run and stopper knot"),
    ("actuator.routing_length_mm", "fixed", "where the servo pack sits, not the hand's size"),
    ("actuator.*", "fixed", "stock servo and spool"),
    ("alignment.*", "fixed", "print-limited tongue and clearance"),
    ("print.bed_mm", "fixed", "the printer's bed, not the hand's size"),
    ("print.infill_percent.*", "fixed", "a slicer setting, not the hand's size"),
    ("print.*", "fixed", "the printer's material and minimum wall"),
    ("skin.*", "fixed", "material"),
    ("mesh.*", "fixed", "export tolerances"),
)


def rule_for(key: str) -> tuple[str | tuple[str, ...], str]:
    """The scaling rule of one parameter key path (first match in :data:`RULES`)."""
    for pattern, factor, why in RULES:
        if fnmatch.fnmatchcase(key, pattern):
            return factor, why
    raise KeyError(f"no scaling rule for {key!r}: add one to rimcad.params.scale.RULES")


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


# -- measuring a hand on its skeleton -------------------------------------------------------

def measure(spec: HandSpec) -> dict[str, object]:
    """The measurements a person would take, on a hand's skin over its skeleton (neutral pose,
    right-hand layout: a mirror changes no length). Keys as :class:`Measurements`'.

    The person's hand is measured over its skin, so the built hand is measured over its own
    (rimcad.molds.layout, the sleeves cast in Ecoflex): the hand length from the wrist face to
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
    """A digit's skin sleeve as the build lays it out (rimcad.molds.layout.sleeves), and its
    frame (the proximal phalanx's) in the ray's base frame."""
    from rimcad.molds.layout import build_sleeve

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


# -- the factors ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Factors:
    length: float
    breadth: float
    radii: float
    fingers: dict[str, float]
    thumb: float
    # Each gap between neighbouring rays (index-middle, middle-ring, ring-little) as a fraction
    # of the base's; None: every gap with the breadth (a broader hand, or the base's own).
    gaps: tuple[float, ...] | None = None

    def of(self, factor: str, key: str) -> float:
        if factor.startswith("section_"):
            return max(1.0, self.of(factor.removeprefix("section_"), key))
        if factor == "finger":
            return self.fingers[key.split(".")[1]]
        return 1.0 if factor == "fixed" else getattr(self, factor)


def factors(base: HandSpec, m: Measurements, base_m: dict | None = None) -> Factors:
    """Scale factors that give ``m`` exactly (each measurement is affine in its own factor, the
    others held: solved from two evaluations)."""
    b = base_m or measure(base)
    bf = b["finger_length_mm"]
    if m.finger_length_mm or m.thumb_length_mm is not None:
        # A digit's length is affine in its own factor (its segments scale, its skin does not).
        two = measure(parse_hand(scaled_tree(base, Factors(1.0, 1.0, 1.0, {f: 2.0 for f in FINGERS}, 2.0)),
                                 base.source, check=False))

    def solve(target: float, one: float, at_two: float) -> float:
        return 1.0 + (target - one) / (at_two - one)

    digit = {f: solve(v, bf[f], two["finger_length_mm"][f]) for f, v in m.finger_length_mm.items()}
    if "middle" in digit:
        middle = digit["middle"]
    elif m.hand_length_mm is not None:
        middle = m.hand_length_mm / b["hand_length_mm"]  # the whole hand in proportion
    else:
        middle = 1.0
    fingers = {f: digit.get(f, middle) for f in FINGERS}
    thumb = (solve(m.thumb_length_mm, b["thumb_length_mm"], two["thumb_length_mm"])
             if m.thumb_length_mm is not None else middle)
    f = Factors(length=1.0, breadth=1.0, radii=middle, fingers=fingers, thumb=thumb)
    if m.hand_length_mm is not None:
        f = _solve(base, f, "length", "hand_length_mm", m.hand_length_mm)
    elif "middle" in m.finger_length_mm:
        f = dataclasses.replace(f, length=middle)
    if m.hand_breadth_mm is not None:
        f = _solve_breadth(base, f, m.hand_breadth_mm)
    return f


# Bounds of a gap's search (design choice: no gap closes past half the base's) and its
# resolution as a fraction of the gap (0.004 of an 18 mm gap is 0.07 mm).
GAP_SEARCH = (0.5, 1.0)
GAP_RESOLUTION = 0.004
_FLOORS: dict[tuple, "GapFloors"] = {}


class NarrowError(InputError):
    """A breadth below the narrowest the design makes at this hand's lengths (``narrowest_mm``)."""

    def __init__(self, narrowest_mm: float, message: str, **kw):
        super().__init__(message, **kw)
        self.narrowest_mm = narrowest_mm


@dataclass(frozen=True)
class GapFloors:
    """How far each gap between neighbouring rays may close at one hand's lengths."""

    rays: tuple[str, ...]  # the fingers across the hand, index to little
    floors: tuple[float, ...]  # per gap, the least fraction of the base's gap that keeps clear
    held: frozenset  # pairs of rays (frozensets) already at their clearance in the base layout
    binding: tuple[str, ...]  # per gap, where it stops: the two parts that come too close, and the pose


def gap_floors(base: HandSpec, f: Factors, narrow: bool = True) -> GapFloors:
    """Each gap's floor at this hand's lengths, gap by gap from the index side (the earlier ones
    at their floors), by the skeleton's clearance check (the rays' parts, and the thumb, which
    moves with the index, over the mesh check's pose grid).

    A gap whose rays do not clear at the base's spacing (at the base's own length, ring–little:
    its hulls are coarser than the meshes `rimcad check` passes, 0.02 mm apart at MCP 90°,
    PIP 45°, the 5th CMC at 44°) is held: it never closes, and it opens with the longer of its
    two fingers (or the palm), which sets how far the flexed rays swing toward each other.
    With ``narrow`` the others' floors are searched (the least fraction of the base's gap that
    still clears); without, they are 1 (a broader hand spreads them with the breadth)."""
    from rimcad.skeleton import build_skeleton
    from rimcad.skeleton.clearance import ClearanceError, check_clearance

    key = (base.sha256(), f.length, f.radii, tuple(sorted(f.fingers.items())), f.thumb, narrow)
    if key in _FLOORS:
        return _FLOORS[key]
    rays = tuple(n for n in FINGERS if n in base.fingers)
    pairs = [frozenset(p) for p in zip(rays[:-1], rays[1:])]
    gaps = [1.0] * len(pairs)
    why: list[str] = []

    def clear(trial: list[float], k: int, held: frozenset) -> str | None:
        """None if gap k's rays (and the thumb against the far side) clear; else the failure."""
        only = {pairs[k]} | {frozenset(("thumb", r)) for r in rays[k + 1:]}
        # A rule the hand breaks whatever its gaps (a finger too short) is not a clearance: it
        # propagates, and the refusal names that measurement.
        spec = parse_hand(scaled_tree(base, dataclasses.replace(f, breadth=1.0, gaps=tuple(trial))), base.source)
        try:
            check_clearance(build_skeleton(spec, walls=False), only=only - held)
        except ClearanceError as exc:
            return f"{exc.parts[0]} / {exc.parts[1]} at {exc.where}"
        return None

    held = frozenset()
    for k in range(len(pairs)):
        fail = clear(gaps, k, held)
        if fail is not None:
            held |= {pairs[k]}
            gaps[k] = max(1.0, f.length, f.fingers[rays[k]], f.fingers[rays[k + 1]])
            why.append(f"held, clashing even at the base's spacing ({fail})")
            continue
        if not narrow:
            why.append("spreads with the breadth")
            continue
        lo, hi = GAP_SEARCH
        gaps[k] = lo
        fail_lo = clear(gaps, k, held)
        if fail_lo is None:
            why.append(f"at the search's bound, {lo:g} of the base's")
            continue
        nearest = fail_lo
        while hi - lo > GAP_RESOLUTION:
            mid = (lo + hi) / 2
            gaps[k] = mid
            fail = clear(gaps, k, held)
            if fail is None:
                hi = mid
            else:
                lo, nearest = mid, fail
        gaps[k] = hi
        why.append(nearest)
    out = GapFloors(rays, tuple(gaps), held, tuple(why))
    _FLOORS[key] = out
    return out


def _with_gaps(f: Factors, b: float, fl: GapFloors) -> Factors:
    """The factors at breadth factor ``b``: every gap with it, none below its floor."""
    gaps = tuple(max(b, g) for g in fl.floors)
    if b >= 1.0 and not fl.held:
        return dataclasses.replace(f, breadth=b, gaps=None)  # every gap with the breadth, as z × b
    return dataclasses.replace(f, breadth=b, gaps=gaps)


def at_breadth(base: HandSpec, f: Factors, b: float) -> Factors:
    """The factors the breadth's solve gives at breadth factor ``b`` (``f`` from the lengths):
    every gap with the breadth for a hand broader than its lengths, else each gap with it and
    none below its floor (searched for ``b`` below 1). The breadth in mm rises monotonically with
    ``b``, so this is the sizing's map from a breadth to a hand, parameterised by the factor
    the solve's bisection finds: a sweep over hands samples ``b`` without paying for a
    bisection per hand."""
    if b >= max(1.0, f.length, *f.fingers.values()):
        return dataclasses.replace(f, breadth=b, gaps=None)
    return _with_gaps(f, b, gap_floors(base, f, narrow=b < 1.0))


def _solve_breadth(base: HandSpec, f: Factors, target: float) -> Factors:
    """The breadth factor that gives ``target`` (mm). The breadth rises monotonically with the
    factor (piecewise linearly: a gap at its floor stops), so it is solved by bisection; the
    base's own breadth gives exactly 1. A hand broader than its lengths (every gap opening at
    least as much as the longest finger) needs no clearance search: every gap spreads with it."""
    spread = _solve(base, f, "breadth", "hand_breadth_mm", target)  # affine while no gap stops
    if spread.breadth >= max(1.0, f.length, *f.fingers.values()):
        return spread

    def at(b: float) -> float:
        return measure(parse_hand(scaled_tree(base, at_breadth(base, f, b)), base.source, check=False))["hand_breadth_mm"]

    one = at(1.0)
    if target == one:
        return at_breadth(base, f, 1.0)
    if target < one:
        return _solve_narrow(base, f, target)
    lo, hi = 1.0, 2.0
    while at(hi) < target:
        lo, hi = hi, hi * 2
    for _ in range(80):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if at(mid) < target else (lo, mid)
        if hi - lo < 1e-13:
            break
    return at_breadth(base, f, hi)


def _solve_narrow(base: HandSpec, f: Factors, target: float) -> Factors:
    """A narrower hand than the base layout at this length: every gap closes with the breadth
    factor b, each no further than its floor; the breadth is monotone in b, solved by
    bisection. Refused below the narrowest (every gap at its floor)."""
    fl = gap_floors(base, f)

    def trial(b: float) -> Factors:
        return at_breadth(base, f, b)

    def at(b: float) -> float:
        return measure(parse_hand(scaled_tree(base, trial(b)), base.source, check=False))["hand_breadth_mm"]

    narrowest = at(0.0)
    if target < narrowest - 1e-9:
        gaps = "; ".join(f"{a}–{b} {'' if frozenset((a, b)) in fl.held else f'to {g:.0%}, '}{why}" for (a, b), g, why in
                         zip(zip(fl.rays[:-1], fl.rays[1:]), fl.floors, fl.binding))
        raise NarrowError(narrowest, f"at this length the sections do not shrink and each "
                         f"gap between the rays closes only until two parts come within "
                         f"alignment.clearance_mm = {base.alignment.clearance_mm:g} over the range of motion "
                         f"({gaps})", key="fingers.*.base_mm",
                         allowed=f"a hand breadth of at least {math.ceil(narrowest * 10) / 10:g} mm")
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if at(mid) < target else (lo, mid)
        if hi - lo < 1e-12:
            break
    return trial(hi)


def _solve(base: HandSpec, f: Factors, name: str, measurement: str, target: float) -> Factors:
    """The factor ``name`` that gives ``target``: the measurement is affine in it on each side
    of 1 (sections stop shrinking there), so two evaluations on the target's side solve it."""
    def at(s: float) -> float:
        trial = parse_hand(scaled_tree(base, dataclasses.replace(f, **{name: s})), base.source, check=False)
        return measure(trial)[measurement]

    one = at(1.0)
    other = 2.0 if target >= one else 0.5
    return dataclasses.replace(f, **{name: 1.0 + (target - one) * (other - 1.0) / (at(other) - one)})


# -- the scaled parameter set ---------------------------------------------------------------

def scaled_tree(base: HandSpec, f: Factors, name: str | None = None, side: str | None = None) -> dict:
    """The base's parameter tree with every value scaled by its rule."""
    tree = dump_hand(base)

    def walk(node: dict, path: str) -> None:
        for k, v in node.items():
            key = f"{path}.{k}" if path else k
            if key in ("name", "side"):
                continue
            if isinstance(v, dict):
                walk(v, key)
                continue
            factor, _ = rule_for(key)
            if factor == "index_seat":
                continue  # below, once the index seat is scaled
            if isinstance(factor, tuple):
                node[k] = [x * (1.0 if c == "gaps" else f.of(c, key)) for x, c in zip(v, factor)]
            elif factor != "fixed":
                node[k] = v * f.of(factor, key)

    walk(tree, "")
    old, new = dump_hand(base), tree
    _lay_out_gaps(old["fingers"], new["fingers"], f)
    i0, i1 = old["fingers"]["index"]["base_mm"], new["fingers"]["index"]["base_mm"]
    grow = {1: (new["palm"]["carpal_height_mm"] - old["palm"]["carpal_height_mm"]) / 2,
            2: (new["palm"]["carpal_width_mm"] - old["palm"]["carpal_width_mm"]) / 2}
    c = old["thumb"]["cmc"]["centre_mm"]
    new["thumb"]["cmc"]["centre_mm"] = [c[0] * f.of("length", ""),
                                        *(i1[k] + (c[k] - i0[k]) + grow[k] for k in (1, 2))]
    if name is not None:
        tree["name"] = name
    if side is not None:
        tree["side"] = side
    return tree


def _lay_out_gaps(old: dict, new: dict, f: Factors) -> None:
    """The rays' lateral places (base_mm's z): with the breadth for a broader hand; a narrower
    one keeps the middle ray where it is and closes each gap by its own factor."""
    rays = [n for n in FINGERS if n in old]
    z = [old[n]["base_mm"][2] for n in rays]
    if f.gaps is None:
        for n, zk in zip(rays, z):
            new[n]["base_mm"][2] = zk * f.breadth
        return
    anchor = rays.index("middle") if "middle" in rays else 0
    out = list(z)
    for k in range(anchor - 1, -1, -1):
        out[k] = out[k + 1] + (z[k] - z[k + 1]) * f.gaps[k]
    for k in range(anchor, len(rays) - 1):
        out[k + 1] = out[k] - (z[k] - z[k + 1]) * f.gaps[k]
    for n, zk in zip(rays, out):
        new[n]["base_mm"][2] = zk


def _make(base: HandSpec, m: Measurements, name: str, side: str, source: str, base_m: dict) -> HandSpec:
    return validated(base, factors(base, m, base_m), name, side, source)


def validated(base: HandSpec, f: Factors, name: str, side: str, source: str | None = None) -> HandSpec:
    """The base scaled by ``f``, checked by every rule the sizing holds a hand to (raises
    InputError naming the rule it breaks)."""
    from rimcad.skeleton import build_skeleton  # the minimum-wall rules live with the layout

    spec = parse_hand(scaled_tree(base, f, name, side), source or base.source)
    skeleton = build_skeleton(spec)
    if f.gaps is not None:  # the rays closed up: they must still clear each other
        from rimcad.skeleton.clearance import check_clearance

        check_clearance(skeleton, skip=gap_floors(base, dataclasses.replace(f, breadth=1.0, gaps=None), False).held)
    molds_fit_the_bed(skeleton)
    return spec


def molds_fit_the_bed(skeleton) -> None:
    """Every mold piece lies on the printer's bed (``print.bed_mm``) as the print plates lay it
    (rimcad.plates.layout, the build's own rule, on the pieces the build makes): the palm's
    mold grows with the hand's length and breadth, and a hand whose mold cannot be printed is
    refused here, before anything is built, rather than at the plates after every part is made.
    (The printed parts are far smaller: the carpal block, the largest, is 22 mm wide at the
    base's breadth.)"""
    from rimcad.molds.artifact import make_cast
    from rimcad.molds.plan import geometries
    from rimcad.plates import PrintItem, layout

    spec = skeleton.spec
    items, meshes = [], {}
    for geom in geometries(skeleton):
        for piece in make_cast(geom, spec.skin.mold)[1]:
            mesh = piece.solid.to_mesh()
            meshes[piece.name] = (np.asarray(mesh.vert_properties, dtype=float)[:, :3], np.asarray(mesh.tri_verts))
            items.append(PrintItem(piece.name, "molds", Path(piece.name), "", tuple(piece.pull)))
    layout(items, spec.bed_mm, meshes, spec.source)


def scale_hand(base: HandSpec, m: Measurements, name: str, side: str | None = None, source: str | None = None,
               where: str = "measurements.") -> HandSpec:
    """The base hand sized to ``m``, validated by every rule, or a refusal in the measurement's
    terms.

    Args:
        base: the validated base parameter set.
        m: the measurements; those not given are the base's own.
        name: the new hand's name (its output folder).
        side: "left" or "right" (default the base's).
        source: the file named in errors (default the base's).
        where: how a measurement is named in errors: ``measurements.`` + key for a file, or
            ``--`` for command-line flags.

    Raises:
        InputError: a measurement outside plausible bounds, or a hand the design cannot make.
    """
    source = source or base.source
    side = side or base.side
    given = m.given()
    for key, value in given.items():
        lo, hi = PLAUSIBLE_MM[key.split(".")[0]]
        if not lo <= value <= hi:
            raise InputError("out of range for a human hand", file=source, key=_label(key, where), value=value,
                             allowed=f"{lo:g} to {hi:g} mm")
    base_m = measure(base)
    try:
        return _make(base, m, name, side, source, base_m)
    except InputError as exc:
        raise _refusal(base, m, name, side, source, base_m, exc, where) from None


def _label(key: str, where: str) -> str:
    if where == "--":
        return "--" + key.removesuffix("_mm").replace("_", "-")
    return where + key


def _base_value(base_m: dict, key: str) -> float:
    if key.startswith("finger_length_mm."):
        return base_m["finger_length_mm"][key.split(".")[1]]
    return base_m[key]


def _refusal(base, m, name, side, source, base_m, exc: InputError, where: str) -> InputError:
    """The measurement that, alone moved back toward the base's value, makes the hand buildable,
    and the limit it crosses (bisection on the design's own rules). If no one measurement does
    it with the others as given, the first that is out of bounds on its own (the others at the
    base's) is named."""
    failure = {"exc": exc}

    def ok(mm: Measurements) -> bool:
        try:
            _make(base, mm, name, side, source, base_m)
            return True
        except InputError as e:
            failure["exc"] = e
            return False

    given = m.given()
    if isinstance(exc, NarrowError):  # the narrowest breadth at these lengths is known exactly
        others = " with the other measurements as given" if len(given) > 1 else ""
        limit = math.ceil(exc.narrowest_mm * 10) / 10
        return InputError(f"the design cannot make a hand this narrow: {_bare(exc)}", file=source,
                          key=_label("hand_breadth_mm", where), value=m.hand_breadth_mm,
                          allowed=f"≥ {limit:g} mm{others}")
    contexts = [(m, " with the other measurements as given" if len(given) > 1 else "")]
    if len(given) > 1:
        contexts.append((None, " with the other measurements at the base hand's"))
    for context, others in contexts:
        for key, value in given.items():
            mm = context or Measurements().with_value(key, value)
            home = _base_value(base_m, key)
            lo, hi = PLAUSIBLE_MM[key.split(".")[0]]
            # The base's own value first, then past it (the narrowest breadth grows with length).
            probes = [min(hi, max(lo, home + t * (home - value))) for t in (0.0, 0.25, 1.0)]
            good = next((p for p in probes if p != value and ok(mm.with_value(key, p))), None)
            if good is None or (context is None and ok(mm)):
                continue
            bad, nearest = value, failure["exc"] if context is None else exc
            while abs(good - bad) > LIMIT_RESOLUTION_MM:
                mid = (bad + good) / 2
                if ok(mm.with_value(key, mid)):
                    good = mid
                else:
                    bad, nearest = mid, failure["exc"]
            reason = _bare(nearest)  # the rule that binds at the limit
            small = value < good
            limit = math.ceil(good * 10) / 10 if small else math.floor(good * 10) / 10
            what = {"hand_breadth_mm": ("narrow", "broad")}.get(key, ("short", "long"))[0 if small else 1]
            return InputError(f"the design cannot make a hand this {what}: {reason}", file=source,
                              key=_label(key, where), value=value,
                              allowed=f"{'≥' if small else '≤'} {limit:g} mm{others}")
    key = next(iter(given), "hand_length_mm")
    return InputError(f"the design cannot make this hand: {_bare(exc)}", file=source, key=_label(key, where),
                      value=given.get(key), allowed="measurements nearer the base hand's (" + ", ".join(
                          f"{k} {_base_value(base_m, k):.1f}" for k in given) + ")")


def _bare(exc: InputError) -> str:
    """An internal rule's failure, told without its file: what, the key, its value, the limit."""
    text = str(exc)
    head = ": ".join(p for p in (exc.file, f"key '{exc.key}'" if exc.key else None) if p)
    text = text[len(head) + 2:] if head and text.startswith(head) else text
    tail = ""
    if exc.value is not None:
        tail += f" (got {exc.value:g})" if isinstance(exc.value, float) else f" (got {exc.value!r})"
    if exc.allowed:
        tail += f"; allowed: {exc.allowed}"
    what = text[:-len(tail)] if tail and text.endswith(tail) else text
    value = f" = {exc.value:.4g}" if isinstance(exc.value, float) else ""
    needs = f", where {exc.allowed}" if exc.allowed else ""
    return f"{what} [{exc.key}{value}{needs}]" if exc.key else what


# -- user files and flags -------------------------------------------------------------------

def is_user_file(tree: object) -> bool:
    return isinstance(tree, dict) and "base" in tree and "measurements" in tree


def load_user_hand(tree: dict, file: str) -> HandSpec:
    """A user file: ``base`` (a parameter file, relative to this one), ``measurements``, and
    optionally ``side`` and ``name`` (default: the file's name)."""
    r = _Reader(file)
    top = r.mapping(tree, "", USER_KEYS, USER_OPTIONAL)
    base_rel = r.text(top, "base", "")
    base_path = (Path(file).parent / base_rel)
    if not base_path.is_file():
        r.fail("base", "the base parameter file does not exist", base_rel,
               f"a parameter file, relative to {file}, e.g. rim_hand.yaml")
    base = load_hand(base_path, allow_user=False)
    side = r.text(top, "side", "", SIDES) if "side" in top else base.side
    name = r.text(top, "name", "") if "name" in top else Path(file).stem
    if not all(c.isalnum() or c in "_-" for c in name):
        r.fail("name" if "name" in top else "", "must be letters, digits, '_' or '-' (it names the output folder)",
               name, "e.g. my_hand (a file name like my_hand.yaml)")
    mnode = r.mapping(top["measurements"], "measurements", MEASUREMENT_KEYS, MEASUREMENT_OPTIONAL)
    values = {k: r.length(mnode, k, "measurements") for k in MEASUREMENT_KEYS + ("thumb_length_mm",) if k in mnode}
    fingers = {}
    if "finger_length_mm" in mnode:
        fnode = r.mapping(mnode["finger_length_mm"], "measurements.finger_length_mm", (), FINGERS)
        fingers = {f: r.length(fnode, f, "measurements.finger_length_mm") for f in fnode}
    return scale_hand(base, Measurements(finger_length_mm=fingers, **values), name, side, file)


def apply_flags(spec: HandSpec, hand_length_mm: float | None, hand_breadth_mm: float | None,
                side: str | None) -> HandSpec:
    """``rimcad build PARAMS --hand-length --hand-breadth --side``: ``spec`` sized and sided.
    The name says what changed (``rim_hand_L172_B78_left``); the base's own values change
    nothing, not even the name."""
    base_m = measure(spec)
    parts = [spec.name]
    for flag, value, key in (("L", hand_length_mm, "hand_length_mm"), ("B", hand_breadth_mm, "hand_breadth_mm")):
        if value is not None and value != base_m[key]:
            parts.append(f"{flag}{value:g}".replace(".", "p"))
    if side is not None and side != spec.side:
        parts.append(side)
    if len(parts) == 1:
        return spec
    m = Measurements(hand_length_mm=hand_length_mm, hand_breadth_mm=hand_breadth_mm)
    return scale_hand(spec, m, "_".join(parts), side, spec.source, where="--")


# -- consequences ---------------------------------------------------------------------------

@dataclass(frozen=True)
class WireReport:
    """A joint type's Nitinol return at this hand's size (Tables 3-4's method), and the fix
    when its life falls short of section 2.2.2's 10,000 cycles."""

    life: object  # rimcad.mechanics.nitinol.WireLife
    wires: int
    warning: str | None


def wire_reports(spec: HandSpec) -> list[WireReport]:
    from rimcad.mechanics import nitinol

    out = []
    for joint, life in nitinol.hand_wire_lives(spec).items():
        warning = None
        if life.life_cycles < nitinol.FATIGUE_LIFE_BAR_CYCLES:
            d, rho = life.diameter_mm, life.bend_radius_mm
            thin = nitinol.max_diameter_for_life_mm(joint, rho)
            n, d_n = nitinol.equal_torque_bundle(joint, d, rho)
            bundle = nitinol.wire_life(joint, d_n, rho)
            warning = (f"{joint.upper()} Nitinol life {life.life_cycles:,.0f} cycles is below "
                       f"{nitinol.FATIGUE_LIFE_BAR_CYCLES:,} (ρ {rho:.1f} mm, ε {life.strain_a2:.2%}): use a thinner "
                       f"wire, ≤ {thin:.3f} mm (return torque × {(thin / d) ** 4:.2f}), or for the same torque a "
                       f"bundle of {n} × {d_n:.3f} mm wires in place of each {d:g} mm wire "
                       f"({bundle.life_cycles:,.0f} cycles)")
        out.append(WireReport(life, nitinol.WIRES_PER_JOINT[joint], warning))
    return out
