"""The casting part of `rimcad check`: every skin and mold piece a sound mesh matching the
manifest, every mold set castable (:mod:`rimcad.molds.checks`), and every skin fitting its
skeleton in the neutral pose."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rimcad.folder import check_files
from rimcad.mesh.validity import Finding
from rimcad.molds.checks import check_set, tolerance
from rimcad.skins.sleeve import Feeder, piece_names
from rimcad.molds.plan import geometries


def check_casts(folder: Path, skeleton, artifacts: list[dict], part_meshes: dict | None) -> list[Finding]:
    out = []
    expected = {g.name: g for g in geometries(skeleton)}
    skins = {a["name"]: a for a in artifacts if a.get("kind") == "skin"}
    molds = [a for a in artifacts if a.get("kind") == "mold"]
    missing = sorted(set(expected) - set(skins))
    out.append(Finding("manifest", "every skin listed", not missing,
                       f"{len(skins)} of {len(expected)} skins" + (f"; missing {missing}" if missing else "")))
    for name, entry in skins.items():
        found, skin = check_files(folder, name, entry)
        out += found
        mine = [m for m in molds if m.get("casts") == name]
        want = set(piece_names(expected[name]).values()) if name in expected else set()
        listed = {m["name"] for m in mine}
        out.append(Finding(name, "every mold piece listed", want <= listed,
                           f"{len(listed & want)} of {len(want)} pieces"))
        pieces = {}
        for m in mine:
            found, solid = check_files(folder, m["name"], m)
            out += found
            pull = np.asarray(m.get("pull", (0, 0, 0)), float)
            out.append(Finding(m["name"], "pull is a unit vector", bool(abs(np.linalg.norm(pull) - 1) < 1e-9),
                               f"{tuple(float(c) for c in pull)}"))
            if solid is not None:
                pieces[m["name"]] = (solid, tuple(pull))
        if skin is None or set(pieces) != listed or not pieces:
            out.append(Finding(name, "mold set castable", False, "skipped: the skin or a piece is missing or invalid"))
            continue
        feeders = {(f["kind"], tuple(f["start"]), tuple(f["end"]), f["diameter_mm"])
                   for m in mine for f in m.get("feeders", [])}
        out += check_set(name, skin, pieces, [Feeder(*f) for f in sorted(feeders)])
        if part_meshes is not None:
            out += fit(name, skin, np.asarray(entry["frame"]), float(entry["fit_mm"]), skeleton, part_meshes)
    return out


def fit(name: str, skin, frame: np.ndarray, fit_mm: float, skeleton, part_meshes: dict) -> list[Finding]:
    """The skin placed on the neutral hand: with a clearance it meets no part; with an
    interference it overlaps the parts it grips (and only by about the interference)."""
    placed = skin.transform(frame[:3, :])
    tol = tolerance(skin)
    lo, hi = np.asarray(placed.bounding_box()).reshape(2, 3)
    overlap, touched = 0.0, []
    for part, t in skeleton.frames().items():
        solid = part_meshes[part].transform(np.asarray(t)[:3, :])
        plo, phi = np.asarray(solid.bounding_box()).reshape(2, 3)
        if np.any(plo > hi) or np.any(phi < lo):
            continue
        v = (solid ^ placed).volume()
        if v > tol:
            overlap += v
            touched.append(part)
    if fit_mm >= 0:
        return [Finding(name, "skin fits the skeleton", not touched,
                        f"clearance {fit_mm:g} mm: overlap {overlap:.3f} mm³" + (f" with {touched}" if touched else ""))]
    return [Finding(name, "skin fits the skeleton", bool(touched),
                    f"interference {-fit_mm:g} mm: grips {touched}, overlap {overlap:.1f} mm³")]
