"""The print plates through a real slicer: PrusaSlicer's command line, headless.

Every plate (``out/<hand>/plates/plate_<n>.3mf``, rimcad.plates) is sliced with the profile the
project ships (``rimcad/data/prusaslicer_pla.ini``: PLA, 0.4 mm nozzle, 0.2 mm layers) and the
parameters' own settings on the command line: the bed (``print.bed_mm``), the infill of the
plate's group (``print.infill_percent``) and the filament's density (``print.density_g_cm3``).
The G-code is kept beside the plate (``plate_<n>.gcode``, build output) and its closing
comments give the estimated print time and the filament used, which the manifest, ``bom.csv``
and the report carry.

Where it runs: at build time when ``prusa-slicer`` is on the PATH, cached by a key of the
plates' bytes, the profile, the settings and the slicer's version (a no-op rebuild slices
nothing); without it the manifest says so and the bill of materials lists the plates unsliced.
``rimcad check`` verifies the build's slicing (the G-code files and their figures) and runs the
slicer itself on every plate the build's slicing does not cover (none recorded, a plate changed
since, or a failed run); without the slicer that is a SKIP row, not a pass.

A **warning** is any line the slicer prints, on stdout or stderr, that is not its progress
(``NN => ...``), its closing ``Slicing result exported to ...`` or a log record below warning
level (its boost log's [trace], [debug] and [info] records; it logs at warning level here):
e.g. "There is an object with no extrusions in the first layer", "Some objects are outside the
print area", "Empty layers detected". The slicer's command line checks no print area (a part
placed off the bed slices without a word), so every extruding move of the G-code is also
checked to lie on the bed, and one that does not counts as a warning. A run is good when it
exits 0, warns nothing and wrote the G-code with its figures.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

PROGRAM = "prusa-slicer"
PROFILE = "prusaslicer_pla.ini"
# One minute of CPU slices the largest plate several times over; a run past this is hung.
TIMEOUT_S = 900
_QUIET = re.compile(r"^\s*(\d+ => |Slicing result exported to )|\[(trace|debug|info)\]")
_TIME = re.compile(r"^; estimated printing time \(normal mode\) = (.+)$", re.M)
_GRAMS = re.compile(r"^; filament used \[g\] = ([\d.]+)$", re.M)
_MM = re.compile(r"^; filament used \[mm\] = ([\d.]+)$", re.M)
_UNITS_S = {"d": 86400, "h": 3600, "m": 60, "s": 1}
# An extruding move: PrusaSlicer writes X and Y before E on one G1 line.
_EXTRUDE = re.compile(r"^G1 X([-\d.]+) Y([-\d.]+) E", re.M)


def program() -> str | None:
    return shutil.which(PROGRAM)


def profile_bytes() -> bytes:
    return resources.files("rimcad.data").joinpath(PROFILE).read_bytes()


def version(path: str) -> str:
    """The slicer's own name and version (its --help's first line, e.g. PrusaSlicer-2.5.0+UNKNOWN)."""
    out = subprocess.run([path, "--help"], capture_output=True, text=True, timeout=60).stdout
    return next((line.split()[0] for line in out.splitlines() if line.startswith("PrusaSlicer")), "unknown")


@dataclass(frozen=True)
class Settings:
    """What a plate's slicing depends on besides its bytes and the profile."""

    bed_mm: tuple[float, float]
    infill_percent: float
    density_g_cm3: float

    def args(self) -> list[str]:
        w, d = self.bed_mm
        return ["--bed-shape", f"0x0,{w:g}x0,{w:g}x{d:g},0x{d:g}", "--fill-density", f"{self.infill_percent:g}%",
                "--filament-density", f"{self.density_g_cm3:g}"]


def settings_for(spec, group: str) -> Settings:
    return Settings(tuple(spec.bed_mm), float(spec.infill_percent[group]), float(spec.print_material.density_g_cm3))


def seconds(text: str) -> int:
    """'1d 1h 56m 57s' → seconds."""
    parts = re.findall(r"(\d+)([dhms])", text)
    if not parts:
        raise ValueError(f"not a duration: {text!r}")
    return sum(int(n) * _UNITS_S[u] for n, u in parts)


def figures(gcode: str) -> dict:
    """The G-code's closing comments: estimated print time (s), filament used (g and mm)."""
    t, g, mm = _TIME.search(gcode), _GRAMS.search(gcode), _MM.search(gcode)
    if not (t and g and mm):
        raise ValueError("no estimated printing time or filament used in its closing comments")
    return {"print_time_s": seconds(t.group(1)), "filament_g": float(g.group(1)), "filament_mm": float(mm.group(1))}


def extrusion_box(gcode: str) -> list[list[float]] | None:
    """The least and greatest x, y of every extruding move (mm), None if there is none."""
    xy = np.array(_EXTRUDE.findall(gcode), float).reshape(-1, 2)
    return [xy.min(axis=0).round(3).tolist(), xy.max(axis=0).round(3).tolist()] if len(xy) else None


def outside_bed(box, bed_mm) -> str:
    """'' when every extruding move lies on the bed, else where they go: the slicer itself
    accepts a part placed off the bed (its command line checks no print area)."""
    if box is None:
        return "no extruding move"
    (x0, y0), (x1, y1) = box
    if min(x0, y0) >= 0 and x1 <= bed_mm[0] and y1 <= bed_mm[1]:
        return ""
    return f"extrudes outside the {bed_mm[0]:g} × {bed_mm[1]:g} mm bed: x {x0:.1f}..{x1:.1f}, y {y0:.1f}..{y1:.1f} mm"


def tail(path: Path, size: int = 65536) -> str:
    """A G-code's closing comments (its figures, then the settings it was sliced with)."""
    with open(path, "rb") as f:
        f.seek(max(0, f.seek(0, 2) - size))
        return f.read().decode("utf-8", errors="replace")


def warnings(output: str) -> list[str]:
    return [line.strip() for line in output.splitlines() if line.strip() and not _QUIET.search(line)]


@dataclass
class Run:
    """One plate through the slicer."""

    plate: str  # the plate's name, plate_<n>
    returncode: int
    warnings: list[str]
    figures: dict | None  # None: no G-code, or none that reads
    error: str = ""
    box: list | None = None  # extrusion_box of its G-code

    @property
    def ok(self) -> bool:
        return self.returncode == 0 and not self.warnings and self.figures is not None

    def detail(self) -> str:
        if self.ok:
            f = self.figures
            return f"{hours(f['print_time_s'])}, {f['filament_g']:.1f} g, {f['filament_mm'] / 1000:.2f} m of filament"
        why = [f"exit {self.returncode}"] if self.returncode else []
        why += [f"warns: {w}" for w in self.warnings[:3]]
        why += [self.error] if self.error else []
        return "; ".join(why) or "no G-code"


def hours(s: float) -> str:
    return f"{int(s // 3600)} h {int(s % 3600 // 60):02d} min"


def run_plates(path: str, jobs: list[tuple[str, Path, Path, Settings]]) -> list[Run]:
    """Slice each (name, 3MF, G-code to write, settings), all at once (the slicer's own threads
    and the plates share the cores); each G-code is written under a temporary name and moved
    into place only from a good run."""
    profile = tempfile.NamedTemporaryFile("wb", suffix=".ini", delete=False)
    profile.write(profile_bytes())
    profile.close()
    procs = []
    try:
        for name, plate, gcode, settings in jobs:
            gcode.parent.mkdir(parents=True, exist_ok=True)
            tmp = gcode.with_name(f".{gcode.name}.tmp")
            cmd = [path, "--loglevel", "2", "--load", profile.name, *settings.args(), "--export-gcode",
                   "--dont-arrange", "-o", str(tmp), str(plate)]
            procs.append((name, gcode, tmp, settings, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                                             text=True, errors="replace")))
        runs = []
        for name, gcode, tmp, settings, proc in procs:
            try:
                out, _ = proc.communicate(timeout=TIMEOUT_S)
            except subprocess.TimeoutExpired:
                proc.kill()
                out, _ = proc.communicate()
                runs.append(Run(name, -1, [], None, f"no result in {TIMEOUT_S} s"))
                continue
            run = Run(name, proc.returncode, warnings(out), None)
            if tmp.is_file():
                text = tmp.read_text(encoding="utf-8", errors="replace")
                try:
                    run.figures = figures(text)
                except ValueError as exc:
                    run.error = str(exc)
                run.box = extrusion_box(text)
                off = outside_bed(run.box, settings.bed_mm)
                if off:
                    run.warnings.append(off)
            else:
                run.error = "no G-code written"
            if run.ok:
                os.replace(tmp, gcode)
            elif tmp.exists():
                tmp.unlink()
            runs.append(run)
        return runs
    finally:
        os.unlink(profile.name)


def plate_key(entry: dict, plate: dict, spec, slicer: str) -> str:
    """What one plate's slicing depends on: its bytes (the manifest's hash), the profile, its
    group's settings, the slicer's version and this code."""
    name = Path(plate["file"]).stem
    h = hashlib.sha256(profile_bytes())
    h.update(Path(__file__).read_bytes())  # how this module runs and reads the slicer
    h.update(repr((slicer, entry["sha256"][name], settings_for(spec, plate["group"]))).encode())
    return h.hexdigest()


def _gcode_rel(plate_file: str) -> str:
    return str(Path(plate_file).with_suffix(".gcode"))


def slice_build(entry: dict, out_dir: Path, spec, sha256) -> dict:
    """The plates' manifest entry with its slicing: each plate's reused when its key and G-code
    still hold, made when the slicer is installed, else marked skipped."""
    path = program()
    plates = [Path(p["file"]).stem for p in entry["plates"]]
    base = {k: v for k, v in entry.items() if k != "slicing"}
    base["files"] = {k: v for k, v in entry["files"].items() if k in plates}
    base["sha256"] = {k: v for k, v in entry["sha256"].items() if k in plates}
    if path is None:
        return {**base, "slicing": {"skipped": f"{PROGRAM} is not installed"}}
    slicer = version(path)
    old = {r["plate"]: r for r in entry.get("slicing", {}).get("plates", [])}
    records, jobs = {}, []
    for p in entry["plates"]:
        name, key = Path(p["file"]).stem, plate_key(base, p, spec, slicer)
        rec = old.get(name, {})
        if rec.get("key") == key and rec.get("gcode") and sha256(out_dir / rec["gcode"]) == rec.get("sha256"):
            records[name] = rec
        else:
            jobs.append((name, out_dir / p["file"], out_dir / _gcode_rel(p["file"]), settings_for(spec, p["group"]), key))
    for (name, _, gcode, settings, key), run in zip(jobs, run_plates(path, [j[:4] for j in jobs])):
        rec = {"plate": name, "key": key, "infill_percent": settings.infill_percent, "returncode": run.returncode,
               "warnings": run.warnings, "error": run.error}
        if run.ok:
            rec.update({"gcode": str(gcode.relative_to(out_dir)), "sha256": sha256(gcode), **run.figures,
                        "extrusion_box_mm": run.box})
        records[name] = rec
    ordered = [records[n] for n in plates]
    for rec in ordered:
        if rec.get("gcode"):
            base["files"][f"{rec['plate']}_gcode"] = rec["gcode"]
            base["sha256"][f"{rec['plate']}_gcode"] = rec["sha256"]
    return {**base, "slicing": {"slicer": slicer, "profile": PROFILE, "plates": ordered}}


def verify(folder: Path, entry: dict, spec) -> list[tuple[str, bool, str, bool]]:
    """(check, ok, detail, skipped) rows: every plate sliced with no warning and its G-code's
    figures the manifest's; a plate the build's slicing does not cover is sliced here."""
    folder = Path(folder)
    slicing = entry.get("slicing", {})
    records = {r["plate"]: r for r in slicing.get("plates", [])}
    path = program()
    slicer = version(path) if path else None
    out, redo = [], []
    for plate in entry["plates"]:
        name = Path(plate["file"]).stem
        rec = records.get(name)
        if rec is None:
            redo.append(plate)
            continue
        good = rec.get("returncode") == 0 and not rec.get("warnings") and rec.get("gcode")
        if good:
            gcode = folder / rec["gcode"]
            try:  # the file's bytes are the manifest's hash (check_files); its box is recorded
                read = figures(tail(gcode))
                off = outside_bed(rec.get("extrusion_box_mm"), entry["bed_mm"])
                same = all(read[k] == rec.get(k) for k in read) and not off
                why = f"; {off}" if off else "" if same else f"; the G-code reads {read}"
            except (OSError, ValueError) as exc:
                same, why = False, f"; {exc}"
            out.append((f"{name} sliced by the build", same,
                        f"{slicing.get('slicer')}: {hours(rec['print_time_s'])}, {rec['filament_g']:.1f} g, "
                        f"{rec['filament_mm'] / 1000:.2f} m, no warning{why}", False))
        else:
            out.append((f"{name} sliced by the build", False,
                        Run(name, rec.get("returncode", -1), rec.get("warnings", []), None, rec.get("error", "")).detail(),
                        False))
        if slicer is not None and (rec.get("key") != plate_key(entry, plate, spec, slicer) or not good):
            redo.append(plate)  # changed since, sliced by another version, or failed: slice it here
    if redo and path is None:
        out.append(("plates sliced", True, f"SKIPPED: {PROGRAM} is not installed ({len(redo)} plate(s) the build's "
                                           f"slicing does not cover: {slicing.get('skipped', 'stale')})", True))
    elif redo:
        with tempfile.TemporaryDirectory() as tmp:
            jobs = [(Path(p["file"]).stem, folder / p["file"], Path(tmp) / f"{Path(p['file']).stem}.gcode",
                     settings_for(spec, p["group"])) for p in redo]
            for run in run_plates(path, jobs):
                out.append((f"{run.plate} sliced by rimcad check", run.ok, run.detail(), False))
    return out
