"""Nitinol wire mechanics of the joint returns (paper section 2.2.2, Tables 3 and 4).

Pure numpy: no CAD, no MuJoCo. Strains are fractions (0.0193 is 1.93 %); every other quantity
has its unit in its name. Lengths go in as mm, as everywhere in rimcad, and results come out in
SI (N·m, N·m/rad, MPa) where the simulation needs them.

What the paper gives and what this module does with it:

- **Strain.** Table 4's ε_a2 = d/(2ρ) is the outer-fibre bending strain of a wire bent to radius
  ρ (ρ taken at the wire's axis). Table 3's ε_a1 = d/(2(d/2 + ρ)) = d/(d + 2ρ) is the
  rotary-bend strain amplitude of Weaver et al. [40], ρ then being the radius of the surface the
  wire is bent round (its axis lies at ρ + d/2). The footnote prints a trailing "r" after that
  fraction; nothing in the paper defines an r it could multiply, and no single factor maps the
  formula onto the printed column (see ``tests/test_mechanics.py``), so it is read as a typesetting
  stray, not part of the formula.
- **What the tables reproduce.** With the tables' d = 0.58 mm, d/(2ρ) gives Table 4's DIP value
  (1.93 %) to its rounding but not PIP (1.61 against 1.63 %; that needs d ≈ 0.587 mm) nor MCP
  (1.45 against 1.01 %; that needs d ≈ 0.40 mm or ρ ≈ 28.7 mm). d/(d + 2ρ) gives 1.90, 1.59,
  1.43 % against Table 3's 0.65, 0.86, 0.81 %. The printed ε_a1 column is therefore kept as data
  (it is the abscissa of the paper's fatigue lives), not recomputed.
- **Stress.** :func:`stress_mpa` is linear elastic, E·ε. Superelastic NiTi leaves that line near
  1 % strain (the stress-induced martensite plateau): at Table 4's strains E·ε with E = 75 GPa is
  1450, 1220 and 760 MPa where the paper's ANSYS model gives 455, 370 and 355 MPa, i.e. the linear
  model is 2.1 to 3.3 times too high there (a secant modulus of 23 to 35 GPa would match). The
  same holds for the return stiffness below: it is the small-angle (austenite) stiffness and
  overstates the wire's moment at large flexion.
- **Return stiffness.** A fixed-free wire on the finger's axis bends along an arc of length L_b
  across the joint. Bent uniformly, its curvature is κ = θ/L_b at joint angle θ, the moment of
  one wire E·I·κ, and n wires give M = n·E·I·θ/L_b: a linear spring k = n·E·I/L_b in N·m/rad.
  L_b is chosen so that the bend radius at the joint's *functional* angle equals Table 3's ρ
  (L_b = ρ·θ_f), because that is how the paper obtained its ρ: "curvature radii of human's
  average functional angles from [43]" (Hume et al. 1990: MCP 61°, PIP 60°, DIP 39°). The rolling
  geometry itself is no guide: a wire kinked only between the two bore exits at the contact
  would be bent to r·tan(θ/4), 2.5 mm at a 90° PIP (12 % strain, far past what NiTi survives),
  so the real wire must spread its bend over the clearance of its bores, as Table 3's radii say.
- **Joints Table 3 does not list** (the thumb's IP, the rolling CMC 4 and 5, the three rotations
  of the ball-joint CMC 1): no ρ and no functional angle in the paper. :func:`stop_return` uses
  one rule for all of them, a design choice: the wires bend to Table 3's loosest radius (the
  MCP's 20 mm, :data:`UNTABULATED_RHO_ROW`) when the joint stands at its stop, so they never
  strain more than the finger MCP's wires at their functional angle (1.5 %, inside the range
  the paper calls elastic). The thumb's MCP is an MCP with two wires and takes that row as it is.
  The CMC 1's two crossed wires (section 2.2.2, Fig. 5(b)) are crossed so that each of the three
  rotations bends both; each rotation is a spring of its own, the two wires bent to that rule at
  that rotation's stop. The skeleton lays the two wires out (through the shaft's tube, crimped
  at both ends), but their own bending and torsion alone (n·E·I/L, n·G·J/L over their 30 mm)
  would be 0.029 and 0.022 N·m/rad, under which the thumb sags 15° under its own weight palm-up;
  the real pair is stiffer, as a tilt also stretches the wire that is taut (they cross 7 mm
  ahead of the bearing's centre), a one-sided spring. Until the model carries that, this rule
  stands in for the CMC 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rimcad import data
from rimcad.params.schema import FINGER_JOINTS, HandSpec
from rimcad.units import M_PER_MM

TABLE = "table3_4_nitinol"
TABLE_JOINTS = FINGER_JOINTS[::-1]  # Table 3's rows, distal first

# Section 2.2.2: "all joints of the RIM Hand achieve fatigue lives exceeding 10,000 cycles".
FATIGUE_LIFE_BAR_CYCLES = 10_000

# Average functional flexion of the finger joints during activities of daily living: Hume,
# Gellman, McKellop, Brumfield, "Functional range of motion of the joints of the hand",
# J. Hand Surg. 15(2):240-243, 1990 (reference [43] of the paper, the source of Tables 3-4's ρ).
FUNCTIONAL_ANGLE_DEG = {"mcp": 61.0, "pip": 60.0, "dip": 39.0}

# Section 2.2.2: two wires at the MCP; one wire runs through both PIP and DIP. That single wire
# bends at two separate places, one per joint, each carrying its own moment EI·θ_j/L_b,j: one
# wire *per joint*, not one wire's stiffness shared between the two.
WIRES_PER_JOINT = {"mcp": 2, "pip": 1, "dip": 1}
# Section 2.2.2: two wires at each rolling CMC (4th, 5th) and two crossed wires at the CMC 1; one
# wire at the thumb's IP, as at the fingers' interphalangeal joints.
CMC_WIRES = 2
IP_WIRES = 1
# Joints without a Table 3 row bend to this row's ρ at their stop (module docstring).
UNTABULATED_RHO_ROW = "mcp"

_MPA_PER_GPA = 1000.0


# -- strain ----------------------------------------------------------------------------------

def bending_strain(diameter_mm: float, bend_radius_mm: float) -> float:
    """Outer-fibre strain of a wire whose axis is bent to ``bend_radius_mm``: ε = d/(2ρ).

    Table 4's ε_a2. A fraction (0.0193 is 1.93 %).
    """
    _positive(diameter_mm=diameter_mm, bend_radius_mm=bend_radius_mm)
    return diameter_mm / (2.0 * bend_radius_mm)


def rotary_bend_strain(diameter_mm: float, bend_radius_mm: float) -> float:
    """Table 3's footnote as printed, without its stray "r": ε_a1 = d/(2(d/2 + ρ)) = d/(d + 2ρ).

    The strain amplitude of a wire bent round a surface of radius ρ (its axis at ρ + d/2), the
    quantity of Weaver et al.'s rotary-bend fatigue data. Always a little below
    :func:`bending_strain` (by the factor 2ρ/(d + 2ρ)). It does not reproduce Table 3's printed
    values; see the module docstring.
    """
    _positive(diameter_mm=diameter_mm, bend_radius_mm=bend_radius_mm)
    return diameter_mm / (2.0 * (diameter_mm / 2.0 + bend_radius_mm))


def stress_mpa(strain: float, youngs_modulus_gpa: float) -> float:
    """Linear elastic stress E·ε in MPa.

    Valid only below about 1 % strain for superelastic NiTi; above it the paper's ANSYS stresses
    (Table 4) are 2.1 to 3.3 times lower than this (see the module docstring).
    """
    return youngs_modulus_gpa * _MPA_PER_GPA * strain


# -- bending ---------------------------------------------------------------------------------

def second_moment_mm4(diameter_mm: float) -> float:
    """Second moment of area of a round wire about a diameter, I = π d⁴/64, in mm⁴."""
    _positive(diameter_mm=diameter_mm)
    return math.pi * diameter_mm**4 / 64.0


def second_moment_m4(diameter_mm: float) -> float:
    """:func:`second_moment_mm4` in m⁴."""
    return second_moment_mm4(diameter_mm) * M_PER_MM**4


def flexural_rigidity_nm2(diameter_mm: float, youngs_modulus_gpa: float) -> float:
    """E·I of one wire in N·m²."""
    return youngs_modulus_gpa * 1e9 * second_moment_m4(diameter_mm)


def bending_moment_nm(diameter_mm: float, youngs_modulus_gpa: float, bend_radius_mm: float) -> float:
    """Moment of one wire bent to ``bend_radius_mm``: M = E·I/ρ, in N·m (linear elastic)."""
    _positive(bend_radius_mm=bend_radius_mm)
    return flexural_rigidity_nm2(diameter_mm, youngs_modulus_gpa) / (bend_radius_mm * M_PER_MM)


def bend_length_mm(bend_radius_mm: float, functional_angle_deg: float) -> float:
    """Length L_b of the wire's bent arc across a joint, L_b = ρ·θ_f: the arc that has radius ρ
    when the joint stands at its functional angle θ_f (module docstring: why this choice)."""
    _positive(bend_radius_mm=bend_radius_mm, functional_angle_deg=functional_angle_deg)
    return bend_radius_mm * math.radians(functional_angle_deg)


def return_stiffness_nm_per_rad(diameter_mm: float, youngs_modulus_gpa: float, wires: int,
                                bend_length_mm: float) -> float:
    """Rotational stiffness of a joint carrying ``wires`` wires, each bent along
    ``bend_length_mm``: k = n·E·I/L_b in N·m/rad (curvature θ/L_b, moment n·E·I·θ/L_b)."""
    if wires < 1:
        raise ValueError(f"wires must be at least 1 (got {wires})")
    _positive(bend_length_mm=bend_length_mm)
    return wires * flexural_rigidity_nm2(diameter_mm, youngs_modulus_gpa) / (bend_length_mm * M_PER_MM)


def bend_radius_at_mm(bend_length_mm_: float, angle_rad: float) -> float:
    """Bend radius of the arc of length L_b at joint angle θ: L_b/θ (infinite when straight)."""
    return math.inf if angle_rad == 0 else bend_length_mm_ / abs(angle_rad)


# -- the hand's joints -----------------------------------------------------------------------

@dataclass(frozen=True)
class JointReturn:
    """The Nitinol return of one joint type of a hand, with everything it was derived from."""

    joint: str
    wires: int
    diameter_mm: float
    youngs_modulus_gpa: float
    table_bend_radius_mm: float  # Table 3's ρ for this joint
    functional_angle_deg: float  # where the bend is ρ: Hume et al. [43], or the stop (stop_return)
    bend_length_mm: float  # L_b = ρ·θ_f
    stiffness_nm_per_rad: float  # n·E·I/L_b

    def strain_at(self, angle_rad: float) -> float:
        """Outer-fibre strain of the wire at a joint angle (uniform bend along L_b)."""
        return bending_strain(self.diameter_mm, bend_radius_at_mm(self.bend_length_mm, angle_rad))


def joint_return(spec: HandSpec, joint: str) -> JointReturn:
    """The return spring of one joint type (mcp, pip, dip) of ``spec``: wire diameter and
    Young's modulus from ``spec.nitinol``, ρ from Table 3 (following the joint's size, see
    :func:`bend_radius_mm`), θ_f from Hume et al."""
    if joint not in WIRES_PER_JOINT:
        raise KeyError(f"joint {joint!r} invalid, must be one of {sorted(WIRES_PER_JOINT)}")
    n = spec.nitinol
    rho = bend_radius_mm(spec, joint)
    length = bend_length_mm(rho, FUNCTIONAL_ANGLE_DEG[joint])
    wires = WIRES_PER_JOINT[joint]
    k = return_stiffness_nm_per_rad(n.diameter_mm, n.youngs_modulus_gpa, wires, length)
    return JointReturn(joint, wires, n.diameter_mm, n.youngs_modulus_gpa, rho, FUNCTIONAL_ANGLE_DEG[joint],
                       length, k)


def stop_return(spec: HandSpec, joint: str, wires: int, stop_deg: float) -> JointReturn:
    """The return spring of a joint Table 3 does not list: its ``wires`` bend to Table 3's MCP
    radius (:data:`UNTABULATED_RHO_ROW`) when the joint stands at ``stop_deg`` (L_b = ρ·θ_stop).

    Args:
        joint: a label for the result (``thumb_ip``, ``ring_cmc``, ``thumb_cmc_rotation``).
        wires: wires bent by this joint's motion.
        stop_deg: the joint's limit (the largest magnitude of its range), degrees.

    The returned ``functional_angle_deg`` is that stop: the angle at which the bend is ρ.
    """
    n = spec.nitinol
    rho = float(data.row(TABLE, "joint", UNTABULATED_RHO_ROW)["rho_mm"])
    length = bend_length_mm(rho, stop_deg)
    k = return_stiffness_nm_per_rad(n.diameter_mm, n.youngs_modulus_gpa, wires, length)
    return JointReturn(joint, wires, n.diameter_mm, n.youngs_modulus_gpa, rho, float(stop_deg), length, k)


# -- fatigue ---------------------------------------------------------------------------------

def fatigue_points() -> tuple[np.ndarray, np.ndarray]:
    """Table 3's (ε_a1 as a fraction, cycles) points, sorted by strain."""
    rows = sorted(data.table(TABLE), key=lambda r: r["eps_a1_pct"])
    strain = np.array([r["eps_a1_pct"] / 100.0 for r in rows])
    cycles = np.array([r["fatigue_life_cycles"] for r in rows])
    return strain, cycles


def fatigue_life_cycles(strain_amplitude: float, extrapolate: bool = False) -> float:
    """Fatigue life at a strain amplitude, interpolated between the paper's three Table 3 points.

    Between neighbouring points the life follows a power law (straight in log cycles against
    log strain, the form of a strain-life curve), and passes through each point exactly. This is
    an interpolation of three printed numbers (0.65 %: 5.3e4, 0.81 %: 1.8e4, 0.86 %: 1.2e4
    cycles), not a fatigue model: the abscissa is Table 3's printed ε_a1, which the printed
    formula does not reproduce (module docstring), so feed it strains on that same footing.

    Args:
        strain_amplitude: ε_a1 as a fraction (0.0081 is 0.81 %).
        extrapolate: outside 0.65–0.86 % the default raises ``ValueError``; True extends the end
            segments' power laws instead, which nothing in the paper supports.
    """
    strain, cycles = fatigue_points()
    if not strain_amplitude > 0:
        raise ValueError(f"strain amplitude must be positive (got {strain_amplitude})")
    lo, hi = strain[0], strain[-1]
    x, xs, ys = math.log(strain_amplitude), np.log(strain), np.log(cycles)
    # The table's points given as percentages must count as inside: allow float rounding.
    if xs[0] - 1e-12 <= x <= xs[-1] + 1e-12:
        return float(math.exp(np.interp(x, xs, ys)))
    if not extrapolate:
        raise ValueError(f"strain amplitude {strain_amplitude:.4%} is outside Table 3's points "
                         f"({lo:.2%} to {hi:.2%}); pass extrapolate=True to extend the end segments")
    i = (0, 1) if strain_amplitude < lo else (-2, -1)
    slope = (ys[i[1]] - ys[i[0]]) / (xs[i[1]] - xs[i[0]])
    return float(math.exp(ys[i[0]] + slope * (x - xs[i[0]])))


def _positive(**values: float) -> None:
    for name, v in values.items():
        if not v > 0:
            raise ValueError(f"{name} must be positive (got {v})")


# -- a joint of another size: per-user hands (issue 6) ---------------------------------------

# The wire Tables 3-4 are for: section 2.2.2's 0.584 mm, which the tables print rounded to 0.58.
TABLE_WIRE_DIAMETER_MM = 0.584


def table_rolling_radius_mm(joint: str) -> float:
    """The paper's rolling radius of a joint type: Table 5's rolling link / 2 (9, 6, 4 mm)."""
    return float(data.row("table5_dh_middle", "role", f"{joint}_rolling_link")["a_mm"]) / 2.0


def bend_radius_mm(spec: HandSpec, joint: str) -> float:
    """The wire's bend radius ρ at a joint of ``spec``: Table 3's ρ times the joint's rolling
    radius over the paper's (Table 5). The wire spreads its bend over the clearance of its bores
    about the joint (module docstring), a length set by the joint's size, so a joint s times
    the paper's bends its wire to s·ρ at the same functional angle. The paper's radii give
    Table 3's ρ exactly."""
    rho = float(data.row(TABLE, "joint", joint)["rho_mm"])
    return rho * spec.joints[joint].rolling_radius_mm / table_rolling_radius_mm(joint)


@dataclass(frozen=True)
class WireLife:
    """One wire bent to ``bend_radius_mm`` at a joint, by Tables 3-4's method."""

    joint: str
    diameter_mm: float
    bend_radius_mm: float
    strain_a1: float  # Table 3's fatigue strain, on the table's footing (fraction)
    strain_a2: float  # Table 4's d/(2ρ), on the table's footing (fraction)
    stress_mpa: float  # Table 4's ANSYS stresses at strain_a2
    life_cycles: float  # Table 3's lives at strain_a1
    extrapolated: bool  # a strain beyond the tables' points: the figures extend their end segments


def wire_life(joint: str, diameter_mm: float, bend_radius_mm_: float) -> WireLife:
    """Strain, stress and fatigue life of a wire of ``diameter_mm`` bent to ``bend_radius_mm_``
    at a joint type, on the tables' own footing: each printed strain is scaled by how its
    footnote formula changes from the tables' wire and ρ to these (ε_a1 by d/(d + 2ρ), ε_a2 by
    d/(2ρ)), since the printed columns are not the formulas themselves (module docstring). The
    life is then Table 3's curve at that ε_a1 (:func:`fatigue_life_cycles`), the stress Table 4's
    points at that ε_a2, linear between them. Beyond the tables' points both extend their end
    segments, which nothing in the paper supports: ``extrapolated`` says so.
    """
    row = data.row(TABLE, "joint", joint)
    rho0, d0 = float(row["rho_mm"]), TABLE_WIRE_DIAMETER_MM
    a1 = row["eps_a1_pct"] / 100.0 * rotary_bend_strain(diameter_mm, bend_radius_mm_) / rotary_bend_strain(d0, rho0)
    a2 = row["eps_a2_pct"] / 100.0 * bending_strain(diameter_mm, bend_radius_mm_) / bending_strain(d0, rho0)
    strains, _ = fatigue_points()
    rows = sorted(data.table(TABLE), key=lambda r: r["eps_a2_pct"])
    xs = np.array([r["eps_a2_pct"] / 100.0 for r in rows])
    ys = np.array([float(r["stress_mpa"]) for r in rows])
    inside = bool(strains[0] - 1e-12 <= a1 <= strains[-1] + 1e-12 and xs[0] - 1e-12 <= a2 <= xs[-1] + 1e-12)
    i = (0, 1) if a2 < xs[0] else (-2, -1)
    if xs[0] <= a2 <= xs[-1]:
        stress = float(np.interp(a2, xs, ys))
    else:
        stress = float(ys[i[0]] + (ys[i[1]] - ys[i[0]]) / (xs[i[1]] - xs[i[0]]) * (a2 - xs[i[0]]))
    return WireLife(joint, diameter_mm, bend_radius_mm_, a1, a2, stress,
                    fatigue_life_cycles(a1, extrapolate=True), not inside)


def hand_wire_lives(spec: HandSpec) -> dict[str, WireLife]:
    """Every finger joint type's wire (Tables 3-4 cover DIP, PIP, MCP) at its bend radius."""
    return {j: wire_life(j, spec.nitinol.diameter_mm, bend_radius_mm(spec, j)) for j in TABLE_JOINTS}


def max_diameter_for_life_mm(joint: str, bend_radius_mm_: float, cycles: float = FATIGUE_LIFE_BAR_CYCLES) -> float:
    """The thickest single wire whose life at this bend reaches ``cycles`` (to 1 µm, rounded down)."""
    lo, hi = 0.0, 3.0  # the loader's largest wire
    while hi - lo > 1e-4:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if wire_life(joint, mid, bend_radius_mm_).life_cycles >= cycles else (lo, mid)
    return math.floor(lo * 1000) / 1000


def equal_torque_bundle(joint: str, diameter_mm: float, bend_radius_mm_: float,
                        cycles: float = FATIGUE_LIFE_BAR_CYCLES) -> tuple[int, float]:
    """The paper's own next step (section 5, challenge 3): the fewest n wires of diameter
    d·n^(-1/4), whose E·I add up to one wire's (n·d_n⁴ = d⁴, so the same return moment at every
    angle), that each reach ``cycles``. Returns (n, d_n in mm)."""
    for n in range(2, 257):
        d_n = diameter_mm * n ** -0.25
        if wire_life(joint, d_n, bend_radius_mm_).life_cycles >= cycles:
            return n, d_n
    raise ValueError(f"no bundle of up to 256 wires reaches {cycles:g} cycles at ρ = {bend_radius_mm_:g} mm")


@dataclass(frozen=True)
class WireReport:
    """A joint type's Nitinol return at this hand's size (Tables 3-4's method), and the fix
    when its life falls short of section 2.2.2's 10,000 cycles."""

    life: "WireLife"
    wires: int
    warning: str | None


def wire_reports(spec: HandSpec) -> list[WireReport]:
    out = []
    for joint, life in hand_wire_lives(spec).items():
        warning = None
        if life.life_cycles < FATIGUE_LIFE_BAR_CYCLES:
            d, rho = life.diameter_mm, life.bend_radius_mm
            thin = max_diameter_for_life_mm(joint, rho)
            n, d_n = equal_torque_bundle(joint, d, rho)
            bundle = wire_life(joint, d_n, rho)
            warning = (f"{joint.upper()} Nitinol life {life.life_cycles:,.0f} cycles is below "
                       f"{FATIGUE_LIFE_BAR_CYCLES:,} (ρ {rho:.1f} mm, ε {life.strain_a2:.2%}): use a thinner "
                       f"wire, ≤ {thin:.3f} mm (return torque × {(thin / d) ** 4:.2f}), or for the same torque a "
                       f"bundle of {n} × {d_n:.3f} mm wires in place of each {d:g} mm wire "
                       f"({bundle.life_cycles:,.0f} cycles)")
        out.append(WireReport(life, WIRES_PER_JOINT[joint], warning))
    return out
