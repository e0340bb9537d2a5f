"""The largest can a hand holds: the grip of rimcad.sim.grip at the paper's 200 mA, on cans
wider and narrower than the hand's own (the paper's 64 mm in proportion to the hand's length,
rimcad.sim.objects), palm-up and fingers down, each way on its own.

A can of another size is the scene compiled again with that can (as tall in proportion and full,
rimcad.sim.objects.can), raised clear of the hand and lowered onto it as the scene rests its own
(rimcad.sim.grasp_checks.in_palm).
The largest is found by bisection between the hand's can and :data:`WIDEST` times it, to
:data:`RESOLUTION_MM`, taking a grip that holds as holding every smaller can (a grip that lost a
can between two it held would be missed; the row reports the sizes tried). Where the hand's own
can is not held, the search runs down to :data:`NARROWEST` times it instead.
"""

from __future__ import annotations

from rimcad.folder import SCENE_FILE, SIM_DIR
from rimcad.mesh.validity import Finding
from rimcad.sim import grip
from rimcad.sim.build_folder import BuildFolder
from rimcad.sim.grasp_checks import in_palm
from rimcad.sim.objects import CAN, CAN_DIAMETER_MM, CAN_HEIGHT_MM, can, object_named
from rimcad.sim.rays import load_mujoco
from rimcad.units import metres

# Design choices: the bracket searched, as factors of the hand's own can, and the resolution (a
# can's size is bought in steps of a few millimetres).
WIDEST, NARROWEST = 1.5, 0.5
RESOLUTION_MM = 2.0
WAYS = {"palm-up": grip.PALM_UP, "fingers down": grip.HOLD_GRAVITY}


def scene_with_can(build: BuildFolder, diameter_mm: float):
    """The build's scene with a can this wide, and the state with it resting on the hand."""
    mj = load_mujoco()
    spec = mj.MjSpec.from_file(str(build.sim_dir / SCENE_FILE))
    c = can(diameter_mm)
    geom = spec.geom(CAN)
    geom.size = [*metres([c.diameter_mm / 2, c.height_mm / 2]), 0.0]
    geom.mass = c.mass_kg
    model = spec.compile()
    return model, in_palm(model, build.spec.side, CAN)


def holds(build: BuildFolder, diameter_mm: float, gravity) -> bool:
    """The grip at 200 mA keeps a can this wide, held ``gravity`` way (grip.power_grip's)."""
    model, start = scene_with_can(build, diameter_mm)
    return grip.power_grip(model, build.spec, qpos=start, hold_gravity=gravity).holds


def largest_held(build: BuildFolder, gravity) -> tuple[float | None, bool, list[tuple[float, bool]]]:
    """(the largest can held, mm, or None if not even NARROWEST times the hand's; True if that is
    the bracket's end, held; every size tried with its outcome)."""
    own = object_named(build.objects, CAN).diameter_mm
    tried: list[tuple[float, bool]] = []

    def try_can(d: float) -> bool:
        tried.append((d, holds(build, d, gravity)))
        return tried[-1][1]

    if try_can(own):
        lo, hi = own, own * WIDEST
        if try_can(hi):
            return hi, True, tried
    else:
        lo, hi = own * NARROWEST, own
        if not try_can(lo):
            return None, False, tried
    while hi - lo > RESOLUTION_MM:
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if try_can(mid) else (lo, mid)
    return lo, False, tried


def check_largest_can(build: BuildFolder) -> list[Finding]:
    """The largest can held each way at 200 mA, beside the hand's own (a measurement: it fails
    only where not even the narrowest can of the search is held)."""
    own = object_named(build.objects, CAN).diameter_mm
    found = {w: largest_held(build, g) for w, g in WAYS.items()}

    def text(w):
        d, at_end, tried = found[w]
        best = ("none" if d is None else f"{'at least ' if at_end else ''}{d:.1f} mm")
        return (f"{w} {best} (tried " + ", ".join(f"{t:.1f} {'held' if ok else 'lost'}" for t, ok in tried) + ")")

    ok = all(d is not None for d, _, _ in found.values())
    least = min((d for d, _, _ in found.values() if d is not None), default=0.0)
    detail = (f"the largest can the grip holds at {grip.grip_force_n(build.spec):.2f} N (the paper's 200 mA), "
              f"each as tall in proportion as the paper's {CAN_DIAMETER_MM:g} × {CAN_HEIGHT_MM:g} mm and full, to "
              f"{RESOLUTION_MM:g} mm, "
              f"searched from this hand's own {own:.1f} mm to {WIDEST:g} times it (down to {NARROWEST:g} times "
              "where it loses its own): " + "; ".join(text(w) for w in WAYS))
    return [Finding(f"{SIM_DIR}/{SCENE_FILE}", "largest can held at 200 mA, palm-up and fingers down", ok, detail,
                    value=least, unit="mm",
                    figures={"own can mm": own,
                             **{f"{w} largest mm": d for w, (d, _, _) in found.items() if d is not None}})]
