"""Every STEP file the build writes reads back, in a fresh process, as the solid it wrote."""

from __future__ import annotations

import json
import shutil

import pytest

from rimcad.cad.readback import check_step_files


def _artifacts(folder):
    return json.loads((folder / "manifest.json").read_text(encoding="utf-8"))["artifacts"]


def test_every_step_file_of_the_build_reads_back_as_written(built):
    artifacts = _artifacts(built.out_dir)
    found = check_step_files(built.out_dir, artifacts)
    on_disk = sorted(p.relative_to(built.out_dir).as_posix() for p in built.out_dir.rglob("*.step"))
    checked = sorted(a["files"]["step"] for a in artifacts if "step" in a["files"])
    # parts, the skins cast from a B-rep (the palm's is a mesh only), the assembly
    assert on_disk == checked and len(found) == 20 + 5 + 1
    bad = [f"{f.artifact}: {f.detail}" for f in found if not f.ok]
    assert not bad, bad
    assert all(f.value <= f.limit and f.figures["faces_read"] == f.figures["faces_written"] for f in found)
    assembly = next(a for a in artifacts if a["kind"] == "assembly")
    assert assembly["brep"]["solids"] == 20


def test_the_check_fails_when_a_step_file_is_not_the_solid(built, tmp_path):
    """A manifest that disagrees (one face more), a file damaged, and a file missing its B-rep
    reference are all reported."""
    part = next(a for a in _artifacts(built.out_dir) if a["name"] == "index_distal")
    (tmp_path / "parts").mkdir()
    shutil.copy(built.out_dir / part["files"]["step"], tmp_path / "parts" / "a.step")
    (tmp_path / "parts" / "b.step").write_text("ISO-10303-21;\nnot a step file\n", encoding="utf-8")
    entries = [{"name": "more_faces", "files": {"step": "parts/a.step"},
                "brep": {**part["brep"], "faces": part["brep"]["faces"] + 1}},
               {"name": "damaged", "files": {"step": "parts/b.step"}, "brep": part["brep"]},
               {"name": "unrecorded", "files": {"step": "parts/a.step"}}]
    found = {f.artifact: f for f in check_step_files(tmp_path, entries)}
    assert set(found) == {"more_faces", "damaged", "unrecorded"}
    assert not any(f.ok for f in found.values()), [f.detail for f in found.values()]


def test_a_rounded_corner_written_as_a_surface_of_revolution_reads_back_wrong_and_the_check_says_so(
        skeleton, tmp_path, monkeypatch):
    """The defect put back: a phalanx written with its channels' rounded corners left on their
    surfaces of revolution reads back larger than it was written (the reader takes the rest of
    the sphere), and the check fails; the same solid as the build writes it reads back."""
    pytest.importorskip("cadquery")
    import rimcad.cad.export as export
    from rimcad.cad.part import make_part

    solid = make_part(next(p for p in skeleton.parts() if p.name == "index_distal"))
    entries = [{"name": "as built", "files": {"step": "built.step"},
                "brep": export.write_step(solid, tmp_path / "built.step", "index_distal", None)}]
    monkeypatch.setattr(export, "unambiguous_surfaces", lambda shape: shape)
    entries.append({"name": "revolutions kept", "files": {"step": "kept.step"},
                    "brep": export.write_step(solid, tmp_path / "kept.step", "index_distal", None)})
    found = {f.artifact: f for f in check_step_files(tmp_path, entries)}
    assert found["as built"].ok, found["as built"].detail
    assert not found["revolutions kept"].ok, found["revolutions kept"].detail
    kept = found["revolutions kept"]
    assert kept.value > kept.limit and kept.figures["volume_read_mm3"] > kept.figures["volume_written_mm3"]
    assert found["as built"].value <= found["as built"].limit


_TWO_ASSEMBLIES = """
import sys
from pathlib import Path
from rimcad.build import plan_build
from rimcad.params import load_hand
from rimcad.skeleton import build_skeleton
from rimcad.cad.assembly import write_assembly_step
folder, out = Path(sys.argv[1]), Path(sys.argv[2])
walk = plan_build(build_skeleton(load_hand(folder / "params.resolved.yaml")), out / "plan")
name, frames, colours = walk.assembly_args()
steps = {p.name: folder / files["step"] for p, _, files, _ in walk.plan_parts}
for i in (1, 2):
    write_assembly_step(name, frames, steps, colours, out / f"assembly_{i}.step")
"""


def test_a_second_assembly_written_by_one_process_is_the_first_byte_for_byte(built, tmp_path):
    """OCCT numbers assembly occurrences on from the process's last assembly, and wraps their
    lines by the numbers' digits: a batch's worker writes many assemblies, each must be what
    `rimcad build` writes."""
    import subprocess
    import sys

    subprocess.run([sys.executable, "-c", _TWO_ASSEMBLIES, str(built.out_dir), str(tmp_path)], check=True)
    first, second = ((tmp_path / f"assembly_{i}.step").read_bytes() for i in (1, 2))
    assert second == first
    assembly = next(a for a in _artifacts(built.out_dir) if a["kind"] == "assembly")
    assert first == (built.out_dir / assembly["files"]["step"]).read_bytes()
