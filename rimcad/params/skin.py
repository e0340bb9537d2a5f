"""The ``skin`` section: the silicone skins and the molds that cast them, with one precise
message per mistake (as the rest of the loader)."""

from __future__ import annotations

import dataclasses

from rimcad.params.schema import AirPocketSpec, MoldSpec, PalmSkinSpec, SkinSpec, SleeveSpec

SKIN_KEYS = ("material", "density_g_cm3", "modulus_kpa", "sleeve", "palm", "mold")

# (key, low, high, low bound open): every length in mm, angles in degrees.
SLEEVE_BOUNDS = {"fit_mm": (-0.5, 1.0, False), "wall_mm": (0.5, 10.0, False), "joint_wall_mm": (0.5, 10.0, False),
                 "tip_wall_mm": (0.5, 10.0, False), "pad_mm": (0.0, 10.0, False), "start_mm": (0.0, 20.0, False)}
PALM_BOUNDS = {"fit_mm": (0.0, 2.0, False), "thickness_mm": (1.0, 40.0, False), "edge_mm": (0.5, 10.0, False),
               "rim_mm": (0.0, 40.0, True), "margin_mm": (0.0, 20.0, False), "distal_gap_mm": (0.0, 30.0, False),
               "grid_mm": (0.5, 5.0, False)}
POCKET_BOUNDS = {"length_mm": (0.0, 100.0, True), "width_mm": (0.0, 80.0, True), "thickness_mm": (0.0, 20.0, True),
                 "wall_mm": (0.5, 10.0, False), "seal_mm": (0.0, 20.0, True), "centre_z_mm": (-60.0, 60.0, False)}
MOLD_BOUNDS = {"wall_mm": (0.4, 20.0, False), "draft_deg": (0.5, 10.0, False), "core_draft_deg": (0.0, 5.0, False),
               "key_diameter_mm": (1.0, 20.0, False),
               "key_height_mm": (0.5, 20.0, False), "key_clearance_mm": (0.0, 1.0, False),
               "bolt_diameter_mm": (1.0, 10.0, False), "sprue_diameter_mm": (1.0, 15.0, False),
               "vent_diameter_mm": (0.5, 10.0, False), "collar_mm": (1.0, 30.0, False)}


def _numbers(r, node, path: str, bounds: dict, extra: tuple[str, ...] = ()) -> dict[str, float]:
    node = r.mapping(node, path, tuple(bounds) + extra)
    return {k: r.number(node, k, path, lo=lo, hi=hi, lo_open=open_, unit="deg" if k.endswith("_deg") else "mm")
            for k, (lo, hi, open_) in bounds.items()}


def parse_skin(r, node: dict, min_wall_mm: float) -> SkinSpec:
    """``node`` is the ``skin`` mapping (its keys already checked); ``r`` the loader's reader."""
    sleeve = SleeveSpec(**_numbers(r, node["sleeve"], "skin.sleeve", SLEEVE_BOUNDS))
    if sleeve.joint_wall_mm > sleeve.wall_mm:
        r.fail("skin.sleeve.joint_wall_mm", "the wall over a joint must not be thicker than over the phalanges",
               sleeve.joint_wall_mm, f"0.5 to {sleeve.wall_mm:g} mm (skin.sleeve.wall_mm)")
    palm_node = node["palm"]
    palm = _numbers(r, palm_node, "skin.palm", PALM_BOUNDS, ("pocket",))
    pocket = AirPocketSpec(**_numbers(r, palm_node["pocket"], "skin.palm.pocket", POCKET_BOUNDS))
    palm = PalmSkinSpec(**palm, pocket=pocket)
    if palm.edge_mm > palm.thickness_mm:
        r.fail("skin.palm.edge_mm", "the pad's rim must not be thicker than the pad", palm.edge_mm,
               f"0.5 to {palm.thickness_mm:g} mm (skin.palm.thickness_mm)")
    room = palm.thickness_mm - 2 * pocket.wall_mm
    if pocket.thickness_mm > room:
        r.fail("skin.palm.pocket.thickness_mm", "the air pocket and its walls must fit in the pad's thickness",
               pocket.thickness_mm, f"≤ {room:g} mm (skin.palm.thickness_mm − 2 × skin.palm.pocket.wall_mm)")
    if pocket.seal_mm >= pocket.length_mm:
        r.fail("skin.palm.pocket.seal_mm", "the seal would fill the whole pocket", pocket.seal_mm,
               f"< {pocket.length_mm:g} mm (skin.palm.pocket.length_mm)")
    mold = MoldSpec(**_numbers(r, node["mold"], "skin.mold", MOLD_BOUNDS))
    if mold.wall_mm < min_wall_mm:
        r.fail("skin.mold.wall_mm", "a mold wall thinner than the print's minimum wall", mold.wall_mm,
               f"≥ {min_wall_mm:g} mm (print.min_wall_mm) and ≤ 20 mm")
    if mold.vent_diameter_mm > mold.sprue_diameter_mm:
        r.fail("skin.mold.vent_diameter_mm", "a vent wider than the sprue would take the pour", mold.vent_diameter_mm,
               f"≤ {mold.sprue_diameter_mm:g} mm (skin.mold.sprue_diameter_mm)")
    return SkinSpec(sleeve=sleeve, palm=palm, mold=mold)


def dump_skin(skin: SkinSpec) -> dict:
    """The section's tree in the YAML layout (without material and density, dumped beside it)."""
    palm = dataclasses.asdict(skin.palm)
    return {"sleeve": dataclasses.asdict(skin.sleeve), "palm": palm, "mold": dataclasses.asdict(skin.mold)}
