"""The paper's test objects, one table for the scene that holds them and the checks that grip,
pinch and weigh them."""

from __future__ import annotations

import math
from dataclasses import dataclass

from rimcad.units import metres

# The paper's test objects (diameter, height; a ball has no height), mm, and their masses, for
# the paper's hand (PAPER_HAND_LENGTH_MM long).
# - can: section 4.4.1's payload test, 64 mm × 80 mm. Mass: design choice, a full can, its
#   contents at water's density (1000 kg/m³ over its volume: 257 g).
# - cylinder: section 4.4.2's contact-area test, 65 mm × 120 mm; mass the same rule (398 g).
# - ball: section 4.3.1's 70 mm baseball; mass 145 g, the regulation baseball's 142–149 g.
CAN_DIAMETER_MM, CAN_HEIGHT_MM = 64.0, 80.0
CONTENTS_DENSITY_KG_M3 = 1000.0
BASEBALL_MASS_KG = 0.145
# The paper's hand's length, wrist crease to the middle fingertip over the skin: the default
# parameters (the paper's hand) measured as a person's hand is (rimcad.skins.measure; a test
# holds the two equal). Another hand grips the same objects in proportion to its length, every
# dimension alike (design choice: the paper sized its objects to its hand), the masses by the
# same rules over the scaled volumes (the ball at the baseball's density).
PAPER_HAND_LENGTH_MM = 195.6


@dataclass(frozen=True)
class TestObject:
    name: str
    diameter_mm: float
    height_mm: float | None  # None: a sphere
    mass_kg: float


def _full(diameter_mm: float, height_mm: float) -> float:
    return CONTENTS_DENSITY_KG_M3 * math.pi * float(metres(diameter_mm / 2)) ** 2 * float(metres(height_mm))


CAN, CYLINDER, BALL = "can", "cylinder", "ball"
NAMES = (CAN, CYLINDER, BALL)


def can(diameter_mm: float) -> TestObject:
    """A full can this wide, as tall in proportion as the paper's."""
    height = CAN_HEIGHT_MM * diameter_mm / CAN_DIAMETER_MM
    return TestObject(CAN, diameter_mm, height, _full(diameter_mm, height))


def objects_for(hand_length_mm: float) -> tuple[TestObject, ...]:
    """The paper's objects for a hand this long (mm), in proportion to the paper's hand."""
    k = hand_length_mm / PAPER_HAND_LENGTH_MM
    return (can(CAN_DIAMETER_MM * k),
            TestObject(CYLINDER, 65.0 * k, 120.0 * k, _full(65.0 * k, 120.0 * k)),
            TestObject(BALL, 70.0 * k, None, BASEBALL_MASS_KG * k ** 3))


# Aluminium (the can) on the hand's surfaces: the hand's geoms carry the friction (MuJoCo takes
# the larger of the two), so the objects get less than any plausible value of their own.
OBJECT_FRICTION = 0.3


def object_named(objects: tuple[TestObject, ...], name: str) -> TestObject:
    """The test object of that name among ``objects`` (:func:`objects_for`)."""
    return next(o for o in objects if o.name == name)
