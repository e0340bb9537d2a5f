"""The casting part of the build plan: which skins and mold sets to make, their cache keys,
files and manifest entries. Pure bookkeeping: no CAD kernel, no mesh library (a no-op rebuild
stays as fast as before)."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

from rimcad.skins.sleeve import piece_names, sleeves
from rimcad.skins.palm import build_palm
from rimcad.params.schema import canonical_json

SKIN_FOLDER = "skins"


@dataclass
class CastPlan:
    geom: object  # SleeveGeometry or PalmGeometry
    skin_key: str
    mold_key: str
    skin_files: dict[str, str]  # format → path relative to the manifest
    mold_files: dict[str, str]  # piece name → STL path relative to the manifest
    reuse: bool

    @property
    def name(self) -> str:
        return self.geom.name


def _key(data: dict) -> str:
    return hashlib.sha256(canonical_json(data).encode()).hexdigest()


def geometries(skeleton) -> list:
    """Every skin of the hand: the five sleeves and the palm's pad."""
    return [*sleeves(skeleton), build_palm(skeleton)]


def skin_formats(geom) -> tuple[str, ...]:
    """A sleeve is cast from a B-rep (STEP and STL); the palm's pad from a mesh (STL)."""
    return ("step", "stl") if geom.kind == "sleeve" else ("stl",)


def plan_casts(skeleton, out_dir: Path, molds_dir: Path, previous: dict, reusable, skin_code: str,
               mold_code: str) -> list[CastPlan]:
    """``reusable(entry, key)`` says whether a previous manifest entry's files are intact."""
    spec = skeleton.spec
    plans = []
    for geom in geometries(skeleton):
        # The skin: exactly its sections (which carry the fit, the walls and the draft) and the
        # code that draws it; the molds: the skin, the mold parameters and their code.
        skin_key = _key({"skin": geom.digest(), "mesh": spec.mesh.__dict__, "code": skin_code})
        mold_key = _key({"skin": skin_key, "mold": spec.skin.mold.__dict__, "code": mold_code})
        skin_files = {fmt: f"{SKIN_FOLDER}/{geom.name}.{fmt}" for fmt in skin_formats(geom)}
        rel = Path(os.path.relpath(molds_dir, out_dir))
        mold_files = {name: (rel / f"{name}.stl").as_posix() for name in piece_names(geom).values()}
        reuse = reusable(previous.get(geom.name), skin_key) and all(
            reusable(previous.get(n), mold_key) for n in mold_files)
        plans.append(CastPlan(geom, skin_key, mold_key, skin_files, mold_files, reuse))
    return plans


def cast_labels(skin: dict[str, object], pieces: dict[str, object]) -> dict[str, object]:
    """A cast's files (or anything kept per file) by their labels in a store (rimcad.store):
    the skin's by format, each mold piece's by its name (letters, digits and '_')."""
    return {**{f"skin.{fmt}": v for fmt, v in skin.items()}, **{f"{name}.stl": v for name, v in pieces.items()}}


def cast_entries(plan: CastPlan, result: dict | None, previous: dict, spec) -> list[dict]:
    """The skin's manifest entry and one per mold piece (from this build's result, or the
    previous manifest's when reused)."""
    if result is None:
        return [previous[plan.name]] + [previous[n] for n in plan.mold_files]
    skin_density = spec.skin_material.density_g_cm3
    mold_density = spec.print_material.density_g_cm3
    s = result["skin"]
    volume = s["volume_mm3"]
    poured = volume + s["overfill_mm3"]
    skin = {
        "name": plan.name, "kind": "skin", "ray": getattr(plan.geom, "ray", "palm"), "files": plan.skin_files,
        "sha256": s["sha256"], "volume_mm3": round(volume, 3), "mass_g": round(volume * skin_density / 1000, 3),
        "material": spec.skin_material.name, "watertight": s["watertight"], "triangles": s["triangles"],
        "frame": [list(r) for r in plan.geom.frame], "fit_mm": plan.geom.fit_mm,
        # What the caster mixes: the skin and what the sprue and vents hold.
        "cast": {"silicone_mm3": round(poured, 1), "silicone_g": round(poured * skin_density / 1000, 2),
                 "overfill_mm3": round(s["overfill_mm3"], 1),
                 "overfill_fraction": round(s["overfill_mm3"] / volume, 4)},
        "mold": list(plan.mold_files), "cache_key": plan.skin_key,
    }
    if s.get("brep"):
        skin["brep"] = s["brep"]  # the solid its STEP file holds: what a reader must find again
    if "air_pocket_mm3" in s:
        # The pocket once its mouth is sealed, and the silicone the seal takes (mixed apart).
        skin["air_pocket_mm3"] = round(s["air_pocket_mm3"], 1)
        skin["cast"]["seal_mm3"] = round(s["seal_mm3"], 1)
        skin["cast"]["seal_g"] = round(s["seal_mm3"] * skin_density / 1000, 2)
    entries = [skin]
    for name, rel in plan.mold_files.items():
        p = result["pieces"][name]
        entries.append({
            "name": name, "kind": "mold", "casts": plan.name, "role": p["role"], "pull": p["pull"],
            "files": {"stl": rel}, "sha256": p["sha256"], "volume_mm3": round(p["volume_mm3"], 3),
            "mass_g": round(p["volume_mm3"] * mold_density / 1000, 3), "material": spec.print_material.name,
            "watertight": p["watertight"], "triangles": p["triangles"], "feeders": p["feeders"],
            "cache_key": plan.mold_key,
        })
    return entries
