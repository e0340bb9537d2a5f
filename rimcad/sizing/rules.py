"""Each parameter's scaling rule, and the base's parameter tree scaled by them."""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass

from rimcad.params.load import dump_hand
from rimcad.params.schema import FINGERS, HandSpec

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
    raise KeyError(f"no scaling rule for {key!r}: add one to rimcad.sizing.rules.RULES")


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
