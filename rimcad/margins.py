"""A hand's design margins: each figure the design holds a hand to, measured, beside the bar it
is held to and the part, joint or pair that sets it, for plotting across many people's hands
(``rimcad batch``).

Each margin is ``{"value", "limit", "unit", "where"}``, measured by the code that judges it, so a
margin is under its limit exactly when that code refuses or warns:

- ``min_wall_mm``: the thinnest wall any printed part's features leave, to the part's outside or
  to each other (rimcad.skeleton.walls.thinnest_wall over Skeleton.walled_parts); under
  ``print.min_wall_mm`` exactly when build_skeleton's check_part refuses the part. Negative: a
  cut breaks through by that much. (The seats' features against the neighbouring seats' in the
  carpal block, palm.check_seats_apart, are not among them.)
- ``fatigue_life_cycles``: the shortest Nitinol return fatigue life over the joints
  (rimcad.mechanics.nitinol.wire_reports), against section 2.2.2's 10,000 cycles; under it
  exactly when the wire report warns.
- ``ray_clearance_mm``: the least gap between neighbouring rays' parts (and the thumb's and a
  finger's) over the mesh check's pose grid (rimcad.skeleton.clearance.closest_parts): the
  largest of three lower bounds on the distance between the two parts' hulls, the figure
  check_clearance judges; at most ``alignment.clearance_mm`` exactly when it refuses.
- ``payload_g``: the simulation measures no largest can: it grips the paper's one 64 mm × 80 mm
  can (rimcad.sim.objects, not scaled to the hand). What it measures of the grip is the payload
  the soft palm holds fingers down (rimcad.sim.grasp_checks.check_payload: the can and the pull
  it held before slipping, 0 when it lost the can under its own weight), against the can's own
  mass. None without the simulation's findings.
"""

from __future__ import annotations

from rimcad.mechanics.nitinol import FATIGUE_LIFE_BAR_CYCLES, wire_reports
from rimcad.skeleton.clearance import closest_parts
from rimcad.skeleton.walls import WALL_TOLERANCE_MM, thinnest_wall

# The payload's finding (rimcad.sim.grasp_checks.check_payload), by its check's name and unit.
PAYLOAD_CHECK_PREFIX = "payload:"
PAYLOAD_UNIT = "g"


def margins(skeleton, sim_findings: list[dict] | None = None, *,
            clearance_skip: frozenset = frozenset()) -> dict[str, dict]:
    """The hand's design margins (module docstring).

    Args:
        skeleton: the laid-out hand (rimcad.skeleton.build_skeleton).
        sim_findings: the simulation's findings as ``Finding.record()`` dicts (``rimcad sim``'s
            ``renders/sim_checks.json``, its ``findings``), or None.
        clearance_skip: pairs of rays (frozensets of ray names) the clearance leaves out, as
            check_clearance's ``skip``: the sizing's held pairs, those that clash at the base's
            own spacing (rimcad.sizing.gap_floors), to read a sized hand as the sizing judged it.
    """
    return {"min_wall_mm": _min_wall(skeleton), "fatigue_life_cycles": _fatigue(skeleton.spec),
            "ray_clearance_mm": _clearance(skeleton, clearance_skip), "payload_g": _payload(sim_findings)}


def wire_lives(spec) -> list[dict]:
    """Each joint's Nitinol return life at this hand's size (wire_reports): ``[{"joint": "dip",
    "wires": 1, "life_cycles": ...}, ...]``, Table 3's rows, distal first."""
    return [{"joint": r.life.joint, "wires": r.wires, "life_cycles": float(r.life.life_cycles)}
            for r in wire_reports(spec)]


def _margin(value, limit, unit: str, where: str) -> dict:
    return {"value": None if value is None else float(value), "limit": None if limit is None else float(limit),
            "unit": unit, "where": where}


def _min_wall(skeleton) -> dict:
    spec = skeleton.spec
    limit = spec.min_wall_mm
    found = [w for w in (thinnest_wall(spec, p) for p in skeleton.walled_parts()) if w is not None]
    if not found:
        return _margin(None, limit, "mm", "")
    w = min(found, key=lambda w: w.wall_mm)
    # A wall laid out at the minimum measures it to rounding, which check_part lets pass: so does this.
    value = w.wall_mm if w.wall_mm < limit - WALL_TOLERANCE_MM else max(w.wall_mm, limit)
    return _margin(value, limit, "mm", w.where)


def _fatigue(spec) -> dict:
    worst = min(wire_lives(spec), key=lambda r: r["life_cycles"])
    return _margin(worst["life_cycles"], FATIGUE_LIFE_BAR_CYCLES, "cycles", worst["joint"])


def _clearance(skeleton, skip: frozenset) -> dict:
    limit = skeleton.spec.alignment.clearance_mm
    c = closest_parts(skeleton, skip=skip)
    if c is None:
        return _margin(None, limit, "mm", "")
    return _margin(c.gap_mm, limit, "mm", f"{c.parts[0]} / {c.parts[1]} at {c.where}")


def _payload(findings: list[dict] | None) -> dict:
    held = [f for f in findings or () if str(f.get("check", "")).startswith(PAYLOAD_CHECK_PREFIX)
            and f.get("unit") == PAYLOAD_UNIT and f.get("value") is not None and not f.get("skipped")]
    if not held:
        return _margin(None, None, PAYLOAD_UNIT, "")
    best = max(held, key=lambda f: f["value"])
    return _margin(best["value"], best.get("limit"), PAYLOAD_UNIT, f"{best.get('artifact', '')}: {best['check']}")
