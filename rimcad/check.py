"""`rimcad check DIR`: validate a build folder against its manifest and its own parameters."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from rimcad import graph
from rimcad.console import check_group as console_check_group
from rimcad.errors import InputError, shorten
from rimcad.folder import DETAIL_CHARS, MANIFEST, PARAMS_FILE, REPORT_FILE, check_files, read_manifest
from rimcad.mesh.channels import check_features
from rimcad.mesh.interference import check_interference, check_rotation_stop
from rimcad.skeleton.poses import pose_grid
from rimcad.mesh.tendons import check_tendon_paths
from rimcad.mesh.validity import Finding
from rimcad.params import load_hand
from rimcad.skeleton import CarpalGeometry, build_skeleton


@dataclass
class Report:
    folder: Path
    findings: list[Finding] = field(default_factory=list)
    meshes: dict = field(default_factory=dict, repr=False)  # the sound part meshes, as Manifolds

    @property
    def ok(self) -> bool:
        return bool(self.findings) and all(f.ok for f in self.findings)

    @property
    def failures(self) -> list[Finding]:
        return [f for f in self.findings if not f.ok]


def check_build(folder: Path) -> Report:
    """Every check on a build folder. Raises InputError if it is not a build folder (no
    manifest.json); a damaged one (a manifest of the wrong shape, files truncated or garbage)
    is reported, each problem a failed row, never a crash."""
    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise InputError("not a build folder: no manifest.json", file=str(folder),
                         allowed="a folder written by rimcad build, e.g. out/rim_hand")
    report = Report(folder)
    manifest, artifacts, problems = read_manifest(folder)
    report.findings += problems
    if manifest is None:
        return report
    params_file = folder / manifest["params_file"]
    try:
        skeleton = build_skeleton(load_hand(params_file))
    except InputError as exc:  # the build's own resolved parameters, damaged
        report.findings.append(Finding("manifest", "parameters readable", False, shorten(str(exc), DETAIL_CHARS)))
        return report
    for stage in (_parts_and_hand, _casts):
        try:
            stage(report, folder, manifest, artifacts, skeleton)
        except Exception as exc:  # noqa: BLE001 -- damage no check foresaw: a row, not a traceback
            report.findings.append(Finding("build folder", f"{stage.__name__.strip('_')} readable", False,
                                           shorten(f"{type(exc).__name__}: {exc}", DETAIL_CHARS)))
    return report


def _parts_and_hand(report: Report, folder: Path, manifest: dict, artifacts: list[dict], skeleton) -> None:
    add = report.findings.append
    params_file = folder / manifest["params_file"]
    add(Finding("manifest", "parameters match", skeleton.spec.sha256() == manifest.get("params_sha256"),
                f"{params_file.name} hashes to the manifest's params_sha256"))
    expected = {p.name: p for p in skeleton.parts()}
    listed = {a["name"]: a for a in artifacts if a.get("kind") == "part"}
    missing = sorted(set(expected) - set(listed))
    add(Finding("manifest", "every part listed", not missing,
                f"{len(listed)} of {len(expected)} parts" + (f"; missing {missing}" if missing else ""),
                value=len(missing), limit=0, unit="parts missing"))
    meshes = report.meshes
    for name, entry in listed.items():
        found, solid = check_files(folder, name, entry)
        report.findings += found
        if solid is not None and name in expected:
            meshes[name] = solid
            report.findings += _features(expected[name], meshes[name], skeleton.spec.tendon.diameter_mm)
    for entry in (a for a in artifacts if a.get("kind") == "assembly"):
        report.findings += _assembly(folder, entry, skeleton, artifacts)
    from rimcad.cad.readback import check_step_files  # runs the kernel in its own process only

    try:
        report.findings += check_step_files(folder, artifacts)
    except Exception as exc:  # noqa: BLE001 -- a reader process that died, a brep of the wrong shape
        add(Finding("manifest", "step reads back as written", False, shorten(f"{type(exc).__name__}: {exc}", DETAIL_CHARS)))
    boms = [a for a in artifacts if a.get("kind") == "bom"]
    add(Finding("manifest", "bill of materials listed", len(boms) == 1, f"{len(boms)} bom entries, 1 expected"))
    for entry in boms:
        report.findings += _bom(folder, entry, skeleton, artifacts)
    report.findings += _report_and_plates(folder, artifacts, skeleton.spec)
    for entry in (a for a in artifacts if a.get("kind") == "mjcf"):
        report.findings += _mjcf(folder, entry)
    if set(meshes) == set(expected):
        report.findings += check_interference(skeleton, meshes)
        report.findings += check_rotation_stop(skeleton, meshes)
        report.findings += check_tendon_paths(skeleton, meshes, pose_grid(skeleton))
    else:
        add(Finding("hand", "interference across the ROM", False, "skipped: some part meshes are missing or invalid"))


def _casts(report: Report, folder: Path, manifest: dict, artifacts: list[dict], skeleton) -> None:
    from rimcad.molds.checks import check_casts

    expected = {p.name for p in skeleton.parts()}
    meshes = report.meshes
    report.findings += check_casts(folder, skeleton, artifacts, meshes if set(meshes) == expected else None)


def _report_and_plates(folder: Path, artifacts: list[dict], spec=None) -> list[Finding]:
    """The report and the print plates are listed once each; the report's files are there and
    everything the page refers to exists beside it; the plates read back with every printed
    part and mold piece on exactly one, on and within the bed, none overlapping."""
    from rimcad.plates import verify
    from rimcad.reporting.artifact import referenced_files

    out = []
    for kind in ("report", "plates"):
        entries = [a for a in artifacts if a.get("kind") == kind]
        out.append(Finding("manifest", f"{kind} listed", len(entries) == 1, f"{len(entries)} {kind} entries, 1 expected"))
        for entry in entries:
            out += check_files(folder, entry["name"], entry)[0]
            if kind == "report" and (folder / REPORT_FILE).is_file():
                refs, remote = referenced_files((folder / REPORT_FILE).read_text(encoding="utf-8", errors="replace"))
                gone = [r for r in refs if not (folder / r).is_file()]
                out.append(Finding(entry["name"], "report's files exist", not gone,
                                   f"{len(refs)} files referenced" + (f"; missing {gone}" if gone else ""),
                                   value=len(gone), limit=0, unit="files missing", figures={"files": len(refs)}))
                out.append(Finding(entry["name"], "report needs no network", not remote,
                                   "no http(s) reference" + (f"; found {remote[:3]}" if remote else "")))
            if kind == "plates":
                printed = [a["name"] for a in artifacts if a.get("kind") in ("part", "mold")]
                out += [Finding(entry["name"], r.check, r.ok, r.detail, value=r.value, limit=r.limit, unit=r.unit)
                        for r in verify(folder, entry, printed)]
                from rimcad import slicer

                spec = spec or load_hand(folder / PARAMS_FILE)
                out += [Finding(entry["name"], *row) for row in slicer.verify(folder, entry, spec, graph.code_key("slicing"))]
    return out


def _bom(folder: Path, entry: dict, skeleton, artifacts: list[dict]) -> list[Finding]:
    """The bill of materials is the one this hand's skeleton and parts give."""
    from rimcad.bom import bill_of_materials, bom_csv

    f = folder / entry["files"]["csv"]
    if not f.is_file():
        return [Finding(entry["name"], "csv file present", False, f"{entry['files']['csv']} is missing")]
    text = f.read_bytes()
    return [Finding(entry["name"], "csv file unchanged", hashlib.sha256(text).hexdigest() == entry["sha256"]["csv"],
                    f"{f.name} matches the manifest's sha256"),
            Finding(entry["name"], "bom matches the hand",
                    text.decode("utf-8", errors="replace") == bom_csv(bill_of_materials(skeleton, artifacts)),
                    "every length, count and mass is the skeleton's and the parts'")]


def _assembly(folder: Path, entry: dict, skeleton, artifacts: list[dict]) -> list[Finding]:
    """The files match the manifest; the GLB holds every part and skin, named, with its
    material, in place (rimcad.mesh.assembly.check_glb); the STEP names every part."""
    from rimcad.mesh.assembly import check_glb

    out = []
    for fmt, rel in entry["files"].items():
        f = folder / rel
        same = f.is_file() and hashlib.sha256(f.read_bytes()).hexdigest() == entry.get("sha256", {}).get(fmt)
        out.append(Finding(entry["name"], f"{fmt} file unchanged", same, f"{rel} matches the manifest's sha256"))
    path = folder / entry["files"]["glb"]
    if path.is_file():
        try:
            out += check_glb(entry["name"], path.read_bytes(), skeleton, artifacts)
        except Exception as exc:  # noqa: BLE001 -- damage check_glb's reader does not name
            out.append(Finding(entry["name"], "glb reads", False, shorten(f"{type(exc).__name__}: {exc}", DETAIL_CHARS)))
    parts = {p.name for p in skeleton.parts()}
    step = folder / entry["files"].get("step", "")
    if step.is_file():
        text = step.read_text(encoding="utf-8", errors="replace")
        named = {p for p in parts if f"PRODUCT('{p}'" in text}
        out.append(Finding(entry["name"], "step names every part", named == parts,
                           f"{len(named)} of {len(parts)} parts named",
                           value=len(parts - named), limit=0, unit="parts missing", figures={"parts": len(parts)}))
    return out


def _mjcf(folder: Path, entry: dict) -> list[Finding]:
    """The MuJoCo model's files are the build's and read as XML (rimcad sim checks the rest)."""
    import xml.etree.ElementTree as ET

    out = check_files(folder, entry["name"], entry)[0]
    for rel in entry["files"].values():
        if rel.endswith(".xml") and (folder / rel).is_file():
            try:
                ET.parse(folder / rel)
                out.append(Finding(entry["name"], "xml well formed", True, rel))
            except ET.ParseError as exc:
                out.append(Finding(entry["name"], "xml well formed", False, shorten(f"{rel}: {exc}", DETAIL_CHARS)))
    return out


def _features(part, solid, tendon_diameter_mm: float) -> list[Finding]:
    """Open-feature probes in the part's own frame; the carpal block's, seat by seat."""
    if not isinstance(part, CarpalGeometry):
        return check_features(part, solid, tendon_diameter_mm)
    out = []
    for finger, frame, seat in part.seats:
        inverse = np.linalg.inv(np.asarray(frame))
        out += [replace(f, artifact=part.name, detail=f"{seat.name}: {f.detail}")
                for f in check_features(seat, solid.transform(inverse[:3, :]), tendon_diameter_mm)]
    return out


def check_group(check: str) -> str:
    """The kind of check a finding's ``check`` names: a feature probe's first word
    (``nitinol_bore`` for ``nitinol_bore <feature> open``), else the check whole; the console's
    rule (rimcad.console.check_group), which its summary counts by."""
    return console_check_group(check)
