"""`rimcad check DIR`: validate a build folder against its manifest and its own parameters."""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from rimcad.build import MANIFEST
from rimcad.errors import InputError
from rimcad.mesh.channels import check_features
from rimcad.mesh.interference import check_interference, check_rotation_stop, pose_grid
from rimcad.mesh.tendons import check_tendon_paths
from rimcad.mesh.validity import Finding, check_mesh, load_stl, to_manifold
from rimcad.params import load_hand
from rimcad.skeleton import CarpalGeometry, build_skeleton


@dataclass
class Report:
    folder: Path
    findings: list[Finding] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return bool(self.findings) and all(f.ok for f in self.findings)

    @property
    def failures(self) -> list[Finding]:
        return [f for f in self.findings if not f.ok]


def check_build(folder: Path) -> Report:
    """Every check on a build folder. Raises InputError if it is not a build folder."""
    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise InputError("not a build folder: no manifest.json", file=str(folder),
                         allowed="a folder written by rimcad build, e.g. out/rim_hand")
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
        params_file = folder / manifest["params_file"]
        artifacts = manifest["artifacts"]
    except (ValueError, KeyError, TypeError) as exc:
        raise InputError(f"unreadable manifest: {exc}", file=str(path), allowed="a manifest written by rimcad build")
    report = Report(folder)
    add = report.findings.append
    skeleton = build_skeleton(load_hand(params_file))
    add(Finding("manifest", "parameters match", skeleton.spec.sha256() == manifest.get("params_sha256"),
                f"{params_file.name} hashes to the manifest's params_sha256"))
    expected = {p.name: p for p in skeleton.parts()}
    listed = {a["name"]: a for a in artifacts if a.get("kind") == "part"}
    missing = sorted(set(expected) - set(listed))
    add(Finding("manifest", "every part listed", not missing,
                f"{len(listed)} of {len(expected)} parts" + (f"; missing {missing}" if missing else "")))
    meshes = {}
    for name, entry in listed.items():
        found, solid = check_files(folder, name, entry)
        report.findings += found
        if solid is not None and name in expected:
            meshes[name] = solid
            report.findings += _features(expected[name], meshes[name], skeleton.spec.tendon.diameter_mm)
    for entry in (a for a in artifacts if a.get("kind") == "assembly"):
        report.findings += _assembly(folder, entry, set(expected))
    boms = [a for a in artifacts if a.get("kind") == "bom"]
    add(Finding("manifest", "bill of materials listed", len(boms) == 1, f"{len(boms)} bom entries, 1 expected"))
    for entry in boms:
        report.findings += _bom(folder, entry, skeleton, artifacts)
    report.findings += _report_and_plates(folder, artifacts, skeleton.spec)
    if set(meshes) == set(expected):
        report.findings += check_interference(skeleton, meshes)
        report.findings += check_rotation_stop(skeleton, meshes)
        report.findings += check_tendon_paths(skeleton, meshes, pose_grid(skeleton))
    else:
        add(Finding("hand", "interference across the ROM", False, "skipped: some part meshes are missing or invalid"))
    from rimcad.molds.report import check_casts

    report.findings += check_casts(folder, skeleton, artifacts, meshes if set(meshes) == set(expected) else None)
    return report


def _report_and_plates(folder: Path, artifacts: list[dict], spec=None) -> list[Finding]:
    """The report and the print plates are listed once each; the report's files are there and
    everything the page refers to exists beside it; the plates read back with every printed
    part and mold piece on exactly one, on and within the bed, none overlapping."""
    from rimcad.plates import verify
    from rimcad.reporting.artifact import REPORT_FILE, referenced_files

    out = []
    for kind in ("report", "plates"):
        entries = [a for a in artifacts if a.get("kind") == kind]
        out.append(Finding("manifest", f"{kind} listed", len(entries) == 1, f"{len(entries)} {kind} entries, 1 expected"))
        for entry in entries:
            out += check_files(folder, entry["name"], entry)[0]
            if kind == "report" and (folder / REPORT_FILE).is_file():
                refs, remote = referenced_files((folder / REPORT_FILE).read_text(encoding="utf-8"))
                gone = [r for r in refs if not (folder / r).is_file()]
                out.append(Finding(entry["name"], "report's files exist", not gone,
                                   f"{len(refs)} files referenced" + (f"; missing {gone}" if gone else "")))
                out.append(Finding(entry["name"], "report needs no network", not remote,
                                   "no http(s) reference" + (f"; found {remote[:3]}" if remote else "")))
            if kind == "plates":
                printed = [a["name"] for a in artifacts if a.get("kind") in ("part", "mold")]
                out += [Finding(entry["name"], check, ok, detail) for check, ok, detail in verify(folder, entry, printed)]
                from rimcad import slicer

                spec = spec or load_hand(folder / "params.resolved.yaml")
                out += [Finding(entry["name"], *row) for row in slicer.verify(folder, entry, spec)]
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
            Finding(entry["name"], "bom matches the hand", text.decode("utf-8") == bom_csv(bill_of_materials(skeleton, artifacts)),
                    "every length, count and mass is the skeleton's and the parts'")]


def check_files(folder: Path, name: str, entry: dict):
    """An artifact's files against the manifest's hashes, and its STL's validity. Returns the
    findings and the STL as a Manifold when the mesh is itself sound (it then takes part in the
    geometric checks even if it disagrees with the manifest, which is reported on its own)."""
    out = []
    for fmt, rel in entry["files"].items():
        f = folder / rel
        if not f.is_file():
            out.append(Finding(name, f"{fmt} file present", False, f"{rel} is missing"))
            continue
        digest = hashlib.sha256(f.read_bytes()).hexdigest()
        out.append(Finding(name, f"{fmt} file unchanged", digest == entry.get("sha256", {}).get(fmt),
                           f"{rel} matches the manifest's sha256"))
    stl = folder / entry["files"].get("stl", "")
    if not stl.is_file():
        return out, None
    mesh = load_stl(stl)
    found = check_mesh(name, mesh, entry.get("volume_mm3"))
    sound = all(x.ok for x in found if x.check in ("watertight", "manifold3d accepts", "one shell"))
    return out + found, to_manifold(mesh) if sound else None


def _assembly(folder: Path, entry: dict, parts: set[str]) -> list[Finding]:
    """The GLB loads and holds one named node per part."""
    import trimesh

    out = []
    for fmt, rel in entry["files"].items():
        f = folder / rel
        same = f.is_file() and hashlib.sha256(f.read_bytes()).hexdigest() == entry.get("sha256", {}).get(fmt)
        out.append(Finding(entry["name"], f"{fmt} file unchanged", same, f"{rel} matches the manifest's sha256"))
    path = folder / entry["files"]["glb"]
    if path.is_file():
        scene = trimesh.load(path, file_type="glb", force="scene")
        nodes = set(scene.graph.nodes_geometry)
        out.append(Finding(entry["name"], "glb has every part", nodes == parts,
                           f"{len(nodes)} nodes for {len(parts)} parts"))
    step = folder / entry["files"].get("step", "")
    if step.is_file():
        text = step.read_text(encoding="utf-8", errors="replace")
        named = {p for p in parts if f"PRODUCT('{p}'" in text}
        out.append(Finding(entry["name"], "step names every part", named == parts,
                           f"{len(named)} of {len(parts)} parts named"))
    return out


def _features(part, solid, tendon_diameter_mm: float) -> list[Finding]:
    """Open-feature probes in the part's own frame; the carpal block's, seat by seat."""
    if not isinstance(part, CarpalGeometry):
        return check_features(part, solid, tendon_diameter_mm)
    out = []
    for finger, frame, seat in part.seats:
        inverse = np.linalg.inv(np.asarray(frame))
        out += [Finding(part.name, f.check, f.ok, f"{seat.name}: {f.detail}")
                for f in check_features(seat, solid.transform(inverse[:3, :]), tendon_diameter_mm)]
    return out


def print_report(report: Report, file=None, detail: bool = False, command: str = "check") -> None:
    """A table of the failures (with ``detail``, of every check and its measured value), then
    a count per kind of check."""
    console = Console(file=file or sys.stdout, width=120)
    fails = report.failures
    shown = report.findings if detail else [f for f in report.findings if not f.ok or f.skipped]
    if shown:
        title = f"{len(report.findings)} checks" if detail else f"{len(fails)} failed check(s), {len(shown) - len(fails)} skipped"
        table = Table(title=f"{title} in {report.folder}")
        for col in ("artifact", "check", "result", "detail"):
            table.add_column(col)
        for f in shown:
            table.add_row(f.artifact, f.check, "SKIP" if f.skipped else "ok" if f.ok else "FAIL", f.detail)
        console.print(table)
    by_check: dict[str, list[Finding]] = {}
    for f in report.findings:
        key = f.check.split(" ")[0] if f.check.split(" ")[0] in {"nitinol_bore", "tendon_channel", "crimp_pocket", "screw_hole",
                                                                  "knot_pocket", "groove"} else f.check
        by_check.setdefault(key, []).append(f)
    summary = Table(title=f"rimcad {command} {report.folder}: {'PASS' if report.ok else 'FAIL'}")
    for col in ("check", "passed", "failed", "skipped"):
        summary.add_column(col, justify="left" if col == "check" else "right")
    for key, items in by_check.items():
        summary.add_row(key, str(sum(f.ok and not f.skipped for f in items)), str(sum(not f.ok for f in items)),
                        str(sum(f.skipped for f in items)))
    console.print(summary)
