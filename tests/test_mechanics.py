"""Nitinol mechanics against the paper's Tables 3 and 4 (rimcad.mechanics.nitinol)."""

from __future__ import annotations

import itertools
import math

import pytest

from rimcad import data
from rimcad.mechanics import nitinol

ROWS = {r["joint"]: r for r in data.table(nitinol.TABLE)}
TABLE_D_MM = 0.58  # both tables print d = 0.58 mm
PAPER_D_MM = 0.584  # section 2.2.2's wire
# The tables print strains to 0.01 %: a value reproduces one if it rounds to it.
PCT_ROUNDING = 0.005


def test_table4_eps_a2_dip_reproduced_with_the_tables_d():
    """ε_a2 = d/(2ρ) with d = 0.58 mm, ρ = 15 mm gives Table 4's DIP 1.93 %."""
    eps = nitinol.bending_strain(TABLE_D_MM, ROWS["dip"]["rho_mm"]) * 100
    assert eps == pytest.approx(ROWS["dip"]["eps_a2_pct"], abs=PCT_ROUNDING)


def test_table4_eps_a2_pip_and_mcp_are_not_reproduced_by_any_one_diameter():
    """The formula as printed does not give Table 4's PIP and MCP values with the tables' d (nor
    with 0.584 mm): PIP needs d ≈ 0.587 mm, MCP d ≈ 0.40 mm (or ρ ≈ 28.7 mm). What it gives is
    asserted, so a change to the table or the formula shows up here."""
    got = {j: nitinol.bending_strain(TABLE_D_MM, ROWS[j]["rho_mm"]) * 100 for j in ROWS}
    assert got["pip"] == pytest.approx(1.6111, abs=1e-4)
    assert got["mcp"] == pytest.approx(1.4500, abs=1e-4)
    implied_d = {j: 2 * ROWS[j]["rho_mm"] * ROWS[j]["eps_a2_pct"] / 100 for j in ROWS}
    assert implied_d["dip"] == pytest.approx(TABLE_D_MM, abs=0.002)
    assert 0.585 < implied_d["pip"] < 0.589
    assert implied_d["mcp"] == pytest.approx(0.404, abs=0.001)
    # 0.584 mm rounds to neither the DIP's nor the PIP's printed value.
    for j in ("dip", "pip"):
        assert abs(nitinol.bending_strain(PAPER_D_MM, ROWS[j]["rho_mm"]) * 100 - ROWS[j]["eps_a2_pct"]) > PCT_ROUNDING


def test_table3_eps_a1_formula_as_printed():
    """d/(2(d/2 + ρ)) gives 1.90, 1.59, 1.43 % where Table 3 prints 0.65, 0.86, 0.81 %: the printed
    column is not this formula, and no single factor (the footnote's stray "r") maps one onto
    the other, since the ratios spread far beyond the table's rounding."""
    got = {j: nitinol.rotary_bend_strain(TABLE_D_MM, ROWS[j]["rho_mm"]) * 100 for j in ROWS}
    assert got == pytest.approx({"dip": 1.8967, "pip": 1.5856, "mcp": 1.4293}, abs=1e-4)
    for j in ROWS:
        rho = ROWS[j]["rho_mm"]
        # Always just below d/(2ρ), by the factor 2ρ/(d + 2ρ).
        ratio = got[j] / (nitinol.bending_strain(TABLE_D_MM, rho) * 100)
        assert ratio == pytest.approx(2 * rho / (TABLE_D_MM + 2 * rho))
    ratios = [ROWS[j]["eps_a1_pct"] / got[j] for j in ROWS]
    assert max(ratios) - min(ratios) > 0.2  # 0.34 (DIP) to 0.57 (MCP)


def test_second_moment_and_bending_moment_of_the_paper_wire():
    i_mm4 = nitinol.second_moment_mm4(PAPER_D_MM)
    assert i_mm4 == pytest.approx(math.pi * 0.584**4 / 64)
    assert i_mm4 == pytest.approx(5.7098e-3, rel=1e-4)
    assert nitinol.second_moment_m4(PAPER_D_MM) == pytest.approx(5.7098e-15, rel=1e-4)
    # M = E I / ρ: 75 GPa, ρ = 18 mm (the PIP's) → 75e9 · 5.7098e-15 / 0.018 = 0.023791 N·m.
    assert nitinol.bending_moment_nm(PAPER_D_MM, 75.0, 18.0) == pytest.approx(0.023791, rel=1e-4)
    # Halving the radius doubles the moment.
    assert nitinol.bending_moment_nm(PAPER_D_MM, 75.0, 9.0) == pytest.approx(
        2 * nitinol.bending_moment_nm(PAPER_D_MM, 75.0, 18.0))


def test_linear_stress_overstates_the_papers_ansys_values():
    """E·ε at Table 4's strains is 2.1–3.3 × the ANSYS stress: NiTi is past its linear range."""
    for j, row in ROWS.items():
        linear = nitinol.stress_mpa(row["eps_a2_pct"] / 100, 75.0)
        assert 2.0 < linear / row["stress_mpa"] < 3.4, j
    assert nitinol.stress_mpa(0.01, 75.0) == pytest.approx(750.0)


def test_return_stiffness_scales_with_wire_count_and_diameter_to_the_fourth():
    k1 = nitinol.return_stiffness_nm_per_rad(PAPER_D_MM, 75.0, 1, 18.0)
    assert nitinol.return_stiffness_nm_per_rad(PAPER_D_MM, 75.0, 2, 18.0) == pytest.approx(2 * k1)
    assert nitinol.return_stiffness_nm_per_rad(PAPER_D_MM, 75.0, 3, 18.0) == pytest.approx(3 * k1)
    assert nitinol.return_stiffness_nm_per_rad(2 * PAPER_D_MM, 75.0, 1, 18.0) == pytest.approx(16 * k1)
    assert nitinol.return_stiffness_nm_per_rad(PAPER_D_MM, 75.0, 1, 36.0) == pytest.approx(k1 / 2)
    # The paper's next step: a bundle of thinner wires with the same torque: four wires of d/√2.
    assert nitinol.return_stiffness_nm_per_rad(PAPER_D_MM / math.sqrt(2), 75.0, 4, 18.0) == pytest.approx(k1)
    with pytest.raises(ValueError, match="wires"):
        nitinol.return_stiffness_nm_per_rad(PAPER_D_MM, 75.0, 0, 18.0)


def test_joint_returns_of_the_default_hand(default_spec):
    """Bend length ρ·θ_f: the wire's radius at the functional angle is Table 3's ρ. The torque
    itself is checked against the wires' elastica in tests/test_physics.py."""
    for joint in ("mcp", "pip", "dip"):
        r = nitinol.joint_return(default_spec, joint)
        assert r.wires == {"mcp": 2, "pip": 1, "dip": 1}[joint]
        theta_f = math.radians(nitinol.FUNCTIONAL_ANGLE_DEG[joint])
        assert r.bend_length_mm / theta_f == pytest.approx(ROWS[joint]["rho_mm"])
        assert r.strain_at(theta_f) == pytest.approx(nitinol.bending_strain(r.diameter_mm, ROWS[joint]["rho_mm"]))
    with pytest.raises(KeyError, match="must be one of"):
        nitinol.joint_return(default_spec, "cmc")


def test_fatigue_interpolation_passes_through_table3():
    for row in ROWS.values():
        got = nitinol.fatigue_life_cycles(row["eps_a1_pct"] / 100)
        assert got == pytest.approx(row["fatigue_life_cycles"], rel=1e-9)


def test_fatigue_interpolation_is_log_log_between_points_and_monotonic():
    lo, mid = ROWS["dip"], ROWS["mcp"]  # 0.65 % and 0.81 %
    x = math.sqrt(lo["eps_a1_pct"] * mid["eps_a1_pct"]) / 100  # halfway on a log scale
    expected = math.sqrt(lo["fatigue_life_cycles"] * mid["fatigue_life_cycles"])
    assert nitinol.fatigue_life_cycles(x) == pytest.approx(expected, rel=1e-9)
    lives = [nitinol.fatigue_life_cycles(e / 1e4) for e in range(65, 87)]
    assert all(a > b for a, b in itertools.pairwise(lives))


def test_fatigue_outside_the_tables_points_needs_asking():
    with pytest.raises(ValueError, match="outside Table 3"):
        nitinol.fatigue_life_cycles(0.0145)  # the MCP's d/(2ρ): beyond 0.86 %
    with pytest.raises(ValueError, match="outside Table 3"):
        nitinol.fatigue_life_cycles(0.005)
    beyond = nitinol.fatigue_life_cycles(0.01, extrapolate=True)
    assert beyond < ROWS["pip"]["fatigue_life_cycles"]
    assert nitinol.fatigue_life_cycles(0.005, extrapolate=True) > ROWS["dip"]["fatigue_life_cycles"]
    with pytest.raises(ValueError, match="positive"):
        nitinol.fatigue_life_cycles(0.0)


def test_every_table3_joint_meets_the_10000_cycle_bar():
    """Section 2.2.2's claim, on the paper's own numbers."""
    assert nitinol.FATIGUE_LIFE_BAR_CYCLES == 10_000
    for row in ROWS.values():
        assert nitinol.fatigue_life_cycles(row["eps_a1_pct"] / 100) >= nitinol.FATIGUE_LIFE_BAR_CYCLES


def test_inputs_are_checked():
    with pytest.raises(ValueError, match="diameter_mm"):
        nitinol.bending_strain(0.0, 15.0)
    with pytest.raises(ValueError, match="bend_radius_mm"):
        nitinol.rotary_bend_strain(0.58, -1.0)


def test_stop_return_bends_to_the_mcp_radius_at_the_stop(default_spec):
    """Joints Table 3 does not list: the wires' bend radius at the stop is the MCP's ρ (their
    torque against the elastica: tests/test_physics.py)."""
    rho = ROWS[nitinol.UNTABULATED_RHO_ROW]["rho_mm"]
    for wires, stop in ((2, 10.0), (2, 44.0), (1, 80.0), (2, 55.0)):
        r = nitinol.stop_return(default_spec, "x", wires, stop)
        assert r.wires == wires and r.functional_angle_deg == stop
        assert nitinol.bend_radius_at_mm(r.bend_length_mm, math.radians(stop)) == pytest.approx(rho)
        assert r.strain_at(math.radians(stop)) == pytest.approx(nitinol.bending_strain(r.diameter_mm, rho))
    # A shorter range bends the same wire over a shorter arc: stiffer.
    assert (nitinol.stop_return(default_spec, "ring_cmc", 2, 10.0).stiffness_nm_per_rad
            > nitinol.stop_return(default_spec, "little_cmc", 2, 44.0).stiffness_nm_per_rad)
