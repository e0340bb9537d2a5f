"""Draws docs/measure_hand.png, the README's figure of how to measure a hand for rimcad.

A schematic right hand, seen from the back, with the four measurements of rimcad.sizing. Needs
matplotlib (`pip install '.[docs]'`); run `python docs/measure_figure.py`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyBboxPatch  # noqa: E402
import numpy as np  # noqa: E402

OUT = Path(__file__).with_name("measure_hand.png")
SKIN, LINE, ARROW = "#f1d9c4", "#7a5a44", "#1f5f9f"
# Schematic proportions (mm), after the paper's Table 1 and the base hand: palm 98 long and 80
# wide, fingers (x centre, length knuckle to tip, width), thumb from its knuckle.
PALM_W, PALM_L = 80.0, 98.5
FINGERS = {"index": (-30.0, 89.8, 17.0), "middle": (-10.0, 95.0, 17.0), "ring": (10.0, 87.8, 16.0),
           "little": (29.0, 75.0, 14.5)}


def _measure(ax, a, b, text, offset=(0, 0), rotation=0):
    ax.annotate("", xy=b, xytext=a, arrowprops={"arrowstyle": "<|-|>", "color": ARROW, "lw": 1.6})
    mid = ((a[0] + b[0]) / 2 + offset[0], (a[1] + b[1]) / 2 + offset[1])
    ax.text(*mid, text, color=ARROW, ha="center", va="center", rotation=rotation, fontsize=9,
            bbox={"fc": "white", "ec": "none", "alpha": 0.85, "pad": 1.5})


def main() -> None:
    fig, ax = plt.subplots(figsize=(6.4, 7.6), dpi=110)
    ax.add_patch(FancyBboxPatch((-PALM_W / 2, 0), PALM_W, PALM_L, boxstyle="round,pad=0,rounding_size=14",
                                fc=SKIN, ec=LINE, lw=1.5))
    for name, (x, length, w) in FINGERS.items():
        ax.add_patch(FancyBboxPatch((x - w / 2, PALM_L - 6), w, length + 6,
                                    boxstyle=f"round,pad=0,rounding_size={w / 2 - 0.1}", fc=SKIN, ec=LINE, lw=1.5))
        for k in (1 / 2.0, 0.78):  # finger creases, schematic
            ax.plot([x - w / 2 + 1, x + w / 2 - 1], [PALM_L + length * k * (0.9 if k < 0.6 else 1.0)] * 2,
                    color=LINE, lw=0.6)
    # Thumb, from its knuckle, angled away from the index.
    t = np.radians(35.0)
    knuckle = np.array([-PALM_W / 2 - 16, 40.0])
    d = np.array([-np.sin(t), np.cos(t)])
    n = np.array([d[1], -d[0]])
    tip = knuckle + 56.0 * d
    cap = [tip + 9 * (np.cos(a) * n + np.sin(a) * d) for a in np.linspace(0, np.pi, 12)]
    poly = np.array([(-PALM_W / 2 + 2, 6.0), knuckle + 9 * n, *cap, knuckle - 9 * n, (-PALM_W / 2 + 2, 62.0)])
    ax.fill(poly[:, 0], poly[:, 1], fc=SKIN, ec=LINE, lw=1.5)
    ax.plot(*np.array([knuckle - 9 * n, knuckle + 9 * n]).T, color=LINE, lw=0.8, ls=(0, (4, 3)))
    # The wrist crease and the knuckle line.
    ax.plot([-PALM_W / 2 + 4, PALM_W / 2 - 4], [0, 0], color=LINE, lw=2.2)
    ax.text(PALM_W / 2 + 3, 0, "wrist crease", va="center", fontsize=8, color=LINE)
    ax.plot([-PALM_W / 2, PALM_W / 2], [PALM_L - 6] * 2, color=LINE, lw=0.8, ls=(0, (4, 3)))
    ax.text(PALM_W / 2 + 3, PALM_L - 6, "knuckles (MCP joints)", va="center", fontsize=8, color=LINE)

    _measure(ax, (-10, 0), (-10, PALM_L + 95.0), "1  hand length", offset=(0, -55), rotation=90)
    _measure(ax, (-PALM_W / 2, PALM_L - 18), (PALM_W / 2, PALM_L - 18), "2  hand breadth", offset=(0, -6))
    _measure(ax, (29, PALM_L - 6), (29, PALM_L + 75.0), "3  finger", offset=(12, 0), rotation=90)
    _measure(ax, tuple(knuckle - 15 * n), tuple(tip - 15 * n), "4  thumb", offset=(-9, -4), rotation=-55)
    ax.set_xlim(-110, 70)
    ax.set_ylim(-15, 205)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("Measuring a hand for rimcad (right hand, back of the hand up)", fontsize=10)
    fig.text(0.03, 0.02, "1 wrist crease to the middle fingertip   2 across the knuckles, index to little\n"
             "3 each finger, knuckle joint line to tip   4 thumb, its knuckle to tip", fontsize=8)
    fig.savefig(OUT, metadata={"Software": None})


if __name__ == "__main__":
    main()
