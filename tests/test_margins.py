"""A hand's design margins (rimcad.margins): each is the figure its own check judges, so a margin is
under its limit exactly when that check refuses the hand or warns. No CAD: the skeleton is numpy."""

from __future__ import annotations

import dataclasses
import types

import numpy as np
import pytest

from rimcad.errors import InputError
from rimcad.margins import margins, wire_lives
from rimcad.mechanics.nitinol import FATIGUE_LIFE_BAR_CYCLES, wire_reports
from rimcad.mesh.validity import Finding
from rimcad.skeleton import build_skeleton
from rimcad.skeleton.clearance import ClearanceError, check_clearance, closest_parts, ray_of
from rimcad.skeleton.walls import check_part, thinnest_wall

KEYS = {"min_wall_mm", "fatigue_life_cycles", "ray_clearance_mm", "payload_g"}
RING_LITTLE = frozenset({frozenset(("ring", "little"))})


def _with(spec, section: str, **values):
    return dataclasses.replace(spec, **{section: dataclasses.replace(getattr(spec, section), **values)})


def _moved(spec, **dz):
    """The rays moved across the hand (base_mm's z, mm; + toward the thumb on a right hand)."""
    fingers = dict(spec.fingers)
    for name, d in dz.items():
        x, y, z = fingers[name].base_mm
        fingers[name] = dataclasses.replace(fingers[name], base_mm=(x, y, z + d))
    return dataclasses.replace(spec, fingers=fingers)


def _refused(spec) -> InputError | None:
    try:
        build_skeleton(spec)
    except InputError as exc:
        return exc
    return None


def _clash(skeleton, **kw) -> ClearanceError | None:
    try:
        check_clearance(skeleton, **kw)
    except ClearanceError as exc:
        return exc
    return None


def _pair(where: str) -> tuple[str, str]:
    a, _, rest = where.partition(" / ")
    return a, rest.partition(" at ")[0]


@pytest.fixture(scope="module")
def default_margins(skeleton):
    return margins(skeleton)


def test_the_default_hands_margins_name_real_parts_and_joints(skeleton, default_spec, default_margins):
    """Every margin has its figure, limit, unit and place. The default hand keeps its walls (at the
    minimum, where the layout puts the metacarpal's flexion channel) and its wires' life; its
    ring and little rays' hulls overlap flexed (the hulls are coarser than the meshes, which
    clear): check_clearance refuses it, and the sizing holds that pair at the base's spacing.
    Without the pair the rays clear."""
    m = default_margins
    assert set(m) == KEYS
    assert all(set(v) == {"value", "limit", "unit", "where"} for v in m.values())
    parts = {p.name: p for p in skeleton.walled_parts()}

    wall = m["min_wall_mm"]
    assert (wall["limit"], wall["unit"]) == (default_spec.min_wall_mm, "mm")
    assert wall["value"] >= wall["limit"]
    part, _, rest = wall["where"].partition(": ")
    assert part in parts and rest.split(" ")[0] in {f.name for f in parts[part].features}

    life = m["fatigue_life_cycles"]
    assert (life["limit"], life["unit"]) == (FATIGUE_LIFE_BAR_CYCLES, "cycles") == (10_000, "cycles")
    assert life["value"] > life["limit"] and life["where"] in default_spec.joints

    gap = m["ray_clearance_mm"]
    assert (gap["limit"], gap["unit"]) == (default_spec.alignment.clearance_mm, "mm")
    finger_parts = {p.name for p in skeleton.finger_parts()} | {f.seat.name for f in skeleton.fingers.values()}
    a, b = _pair(gap["where"])
    assert {a, b} <= finger_parts and {ray_of(a), ray_of(b)} == {"ring", "little"}
    assert gap["value"] < gap["limit"] and _clash(skeleton) is not None
    apart = margins(skeleton, clearance_skip=RING_LITTLE)["ray_clearance_mm"]
    assert apart["value"] >= apart["limit"] and _clash(skeleton, skip=RING_LITTLE) is None
    assert set(_pair(apart["where"])) <= finger_parts

    assert m["payload_g"] == {"value": None, "limit": None, "unit": "g", "where": ""}


def test_a_thinner_wall_is_smaller_and_under_the_minimum_exactly_where_check_part_refuses(default_spec,
                                                                                         default_margins):
    """A larger Nitinol bore clearance thins the walls round the bores: the margin falls, and falls
    under print.min_wall_mm exactly when build_skeleton refuses the hand, at the wall check_part
    names (its figure, to its two decimals). A wall laid out at the minimum measures it to
    rounding (a little under, at 1.21 mm) and passes, as check_part lets it."""
    base = default_margins["min_wall_mm"]["value"]
    values = {}
    for clearance in (0.05, 0.08, 0.2):
        spec = _with(default_spec, "nitinol", bore_clearance_mm=clearance)
        skeleton = build_skeleton(spec, walls=False)
        wall = margins(skeleton)["min_wall_mm"]
        values[clearance] = wall["value"]
        walls = [thinnest_wall(spec, p) for p in skeleton.walled_parts()]
        assert wall["value"] == min(w.wall_mm for w in walls if w is not None)
        refused = _refused(spec)
        assert (wall["value"] < wall["limit"]) == (refused is not None), clearance
        part = next(p for p in skeleton.walled_parts() if p.name == wall["where"].partition(": ")[0])
        if refused is not None:
            with pytest.raises(InputError, match="print.min_wall_mm"):
                check_part(spec, part)
    assert base == values[0.05] > values[0.08] > values[0.2]  # 0.05 mm still keeps the laid-out minimum
    first = str(_refused(_with(default_spec, "nitinol", bore_clearance_mm=0.08)))
    assert f"are {values[0.08]:.2f} mm apart" in first and "little_middle" in first

    at_minimum = dataclasses.replace(default_spec, min_wall_mm=1.21)
    skeleton = build_skeleton(at_minimum)  # passes
    wall = margins(skeleton)["min_wall_mm"]
    assert wall["value"] == wall["limit"] == 1.21
    assert min(thinnest_wall(at_minimum, p).wall_mm for p in skeleton.walled_parts()) < 1.21  # by rounding


def test_a_thicker_wire_lowers_the_fatigue_life_to_the_least_of_the_wire_reports(default_spec, default_margins):
    """The margin is the shortest life of wire_reports; a thicker wire strains more and lives
    less, under the 10,000-cycle bar exactly when the report warns."""
    lives = wire_lives(default_spec)
    assert [r["joint"] for r in lives] == ["dip", "pip", "mcp"] and [r["wires"] for r in lives] == [1, 1, 2]
    assert [r["life_cycles"] for r in lives] == [r.life.life_cycles for r in wire_reports(default_spec)]
    assert default_margins["fatigue_life_cycles"]["value"] == min(r["life_cycles"] for r in lives)
    before = default_margins["fatigue_life_cycles"]["value"]
    for d in (0.62, 0.7):
        spec = _with(default_spec, "nitinol", diameter_mm=d)
        life = margins(build_skeleton(spec, walls=False))["fatigue_life_cycles"]
        reports = wire_reports(spec)
        worst = min(reports, key=lambda r: r.life.life_cycles)
        assert (life["value"], life["where"]) == (worst.life.life_cycles, worst.life.joint)
        assert life["value"] < before
        assert (life["value"] < life["limit"]) == any(r.warning for r in reports)
        before = life["value"]
    assert not any(r.warning for r in wire_reports(default_spec))


def test_rays_moved_together_come_closer_and_under_the_clearance_exactly_when_check_clearance_refuses(
        default_spec, default_margins):
    """The little ray moved out 1 mm clears; back toward the ring by half of that it no longer
    does, nor at the base's spacing. The ring moved 3 mm toward the middle brings that pair
    under. The spread hand clears 0.5 mm and not 0.6. Each: the margin under alignment.clearance_mm exactly when check_clearance refuses,
    for the same two rays, and the first pair it refuses is closest_parts' first below it."""
    hands = {"little out 1 mm": _moved(default_spec, little=-1.0), "little out 0.5 mm": _moved(default_spec, little=-0.5),
             "ring in 3 mm": _moved(default_spec, little=-1.0, ring=3.0)}
    # Its boxes and face planes part the spread hand's closest pair by 0.45 mm, the hulls' growth by
    # 0.58: a clearance between those is the linear program's to judge.
    for clearance in (0.5, 0.6):
        hands[f"little out 1 mm, clearance {clearance}"] = _with(hands["little out 1 mm"], "alignment",
                                                                 clearance_mm=clearance)
    got = {}
    for name, spec in hands.items():
        skeleton = build_skeleton(spec, walls=False)
        gap = margins(skeleton)["ray_clearance_mm"]
        got[name] = gap
        clash = _clash(skeleton)
        assert (gap["value"] < gap["limit"]) == (clash is not None), name
        first = closest_parts(skeleton, below=gap["limit"])
        assert (first is None) == (clash is None)
        if clash is not None:
            assert (first.parts, first.where) == (clash.parts, clash.where)
            assert {ray_of(n) for n in clash.parts} == {ray_of(n) for n in _pair(gap["where"])}
            assert first.gap_mm <= gap["limit"] and gap["value"] <= first.gap_mm
    default = default_margins["ray_clearance_mm"]["value"]
    assert got["little out 1 mm"]["value"] > got["little out 0.5 mm"]["value"] > default
    assert got["little out 1 mm"]["value"] >= got["little out 1 mm"]["limit"] > got["little out 0.5 mm"]["value"]
    assert got["little out 1 mm, clearance 0.5"]["value"] >= 0.5 > 0.45
    assert got["little out 1 mm, clearance 0.6"]["value"] < 0.6
    ring = got["ring in 3 mm"]
    assert ring["value"] < ring["limit"] and {ray_of(n) for n in _pair(ring["where"])} == {"middle", "ring"}


def test_the_clearance_is_the_least_gap_over_every_pair_and_pose(skeleton):
    """closest_parts without a bar is the least over the walk (the branch and bound skips only
    pairs it can: their boxes and face planes already part them further). With the index moved
    3 mm toward the thumb, the thumb's pair with the least of those bounds is not the closest."""
    from rimcad.skeleton import clearance

    cases = [(_moved(skeleton.spec, little=-1.0), None),
             (_moved(skeleton.spec, index=3.0), {frozenset(("thumb", "index"))})]
    for spec, only in cases:
        hand = build_skeleton(spec, walls=False)
        every = []
        for fp, tp, a, b, wa, wb in clearance._walk(hand, None, frozenset(), only):
            cheap = max(clearance._box_gap(wa, wb), clearance._face_gap(wa[2], wb[3]), clearance._face_gap(wb[2], wa[3]))
            if cheap < 3.0:  # the rest cannot be the least
                every.append(max(cheap, clearance._growth_gap(wa[2], wb[2])))
        assert np.isclose(closest_parts(hand, only=only).gap_mm, min(every), rtol=0, atol=1e-9)


def _payload_finding(monkeypatch, default_spec, soft_kg: float | None, rigid_kg: float) -> dict:
    """check_payload's own finding, its grips stood in for (no MuJoCo run)."""
    from rimcad.sim import grasp_checks, grip

    def power_grip(model, spec, payload=False, **kw):
        kg = rigid_kg if model == "rigid" else soft_kg
        return types.SimpleNamespace(payload_kg=kg, finite=True, force_n=6.67, hold_move_mm=0.1)

    monkeypatch.setattr(grip, "power_grip", power_grip)
    monkeypatch.setattr(grip, "rigid_palm", lambda model, side, overlay=False: "overlay" if overlay else "rigid")
    from rimcad.sim.objects import PAPER_HAND_LENGTH_MM, objects_for

    build = types.SimpleNamespace(spec=default_spec, objects=objects_for(PAPER_HAND_LENGTH_MM))
    (finding,) = grasp_checks.check_payload("soft", build)
    return finding.record()


def test_the_grip_margin_is_the_payload_the_simulation_measured(monkeypatch, skeleton, default_spec):
    """The simulation grips one can, the paper's: what it measures is the payload the soft palm
    holds (its check's value, the can's mass its limit). Other findings, a skipped one and a
    grip's, do not count; no findings, or none of the payload, give None."""
    payload = _payload_finding(monkeypatch, default_spec, soft_kg=0.31, rigid_kg=0.26)
    lost = _payload_finding(monkeypatch, default_spec, soft_kg=None, rigid_kg=0.26)
    others = [Finding("sim/scene.xml", "power grip holds the can palm-up and fingers down, slack tendons lose it", True,
                      "", value=0.4, limit=2.0, unit="mm").record(),
              Finding("sim/scene.xml", "payload: skipped", True, "", skipped=True).record()]
    m = margins(skeleton, [*others, payload])["payload_g"]
    assert m["value"] == pytest.approx(310.0) and m["unit"] == "g"
    assert m["limit"] == payload["limit"] == pytest.approx(257.4, abs=0.1)  # the can's own mass
    assert m["where"] == f"{payload['artifact']}: {payload['check']}"
    assert margins(skeleton, [lost])["payload_g"]["value"] == 0.0  # it lost the can
    empty = {"value": None, "limit": None, "unit": "g", "where": ""}
    assert margins(skeleton, None)["payload_g"] == margins(skeleton, others)["payload_g"] == empty
    assert margins(skeleton, [])["payload_g"] == empty
