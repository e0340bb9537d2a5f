"""rimcad build: files, manifest contract, cache, determinism, atomicity."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

from conftest import DEFAULT_PARAMS, ROOT


def _hashes(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def test_writes_20_parts_as_step_and_stl_with_a_manifest(built):
    m = built.manifest
    parts = [a for a in m["artifacts"] if a["kind"] == "part"]
    assert len(parts) == 20  # the carpal block, 4 metacarpals, 12 phalanges, the thumb's 3 parts
    assert sorted({a["segment"] for a in parts}) == ["carpal", "distal", "metacarpal", "middle", "proximal"]
    assert sum(a["segment"] == "metacarpal" for a in parts) == 5  # four fingers and the thumb
    for a in parts:
        assert set(a["files"]) == {"step", "stl"}
        for rel in a["files"].values():
            f = built.out_dir / rel
            assert f.stat().st_size > 1000
        assert (built.out_dir / a["files"]["step"]).read_text().startswith("ISO-10303-21;")
        assert a["volume_mm3"] > 100
        assert a["mass_g"] == round(a["volume_mm3"] * 1.24 / 1000, 3)  # PLA, params print.density
        assert a["material"] == "PLA"
        assert a["watertight"] is True
    assert m["hand"] == "rim_hand"
    assert m["params_sha256"] == built.spec.sha256()
    assert m["totals"]["parts"] == 20


def test_resolved_parameters_beside_the_manifest_rebuild_the_same_hand(built):
    from rimcad.params import load_hand

    spec = load_hand(built.out_dir / built.manifest["params_file"])
    assert spec == built.spec


def test_no_op_rebuild_reuses_everything_without_the_cad_kernel(build_copy):
    root = build_copy.parents[1]
    before = _hashes(build_copy)
    code = ("import sys, runpy; from rimcad.build import build; "
            f"r = build({str(DEFAULT_PARAMS)!r}, root={str(root)!r}); "
            "print(len(r.built), len(r.cached), *(m in sys.modules for m in ('cadquery', 'OCP', 'mujoco', 'trimesh')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    # Nothing rebuilt, and none of the heavy libraries even imported: no CAD kernel, no MuJoCo.
    assert out.stdout.split() == ["0", "20", "False", "False", "False", "False"]
    assert _hashes(build_copy) == before


def test_changing_one_finger_rebuilds_that_finger_only(build_copy, tmp_path):
    from rimcad.build import build

    params = yaml.safe_load(DEFAULT_PARAMS.read_text())
    params["fingers"]["ring"]["width_mm"]["tip"] = 8.0
    changed = tmp_path / "ring_changed.yaml"
    changed.write_text(yaml.safe_dump(params))
    before = _hashes(build_copy)
    result = build(changed, root=build_copy.parents[1], jobs=1)
    assert sorted(result.built) == ["ring_distal"]  # the tip width shapes the distal phalanx only
    assert len(result.cached) == 19
    after = _hashes(build_copy)
    changed_files = {k for k in after if after[k] != before.get(k)}
    # The part, the assembly that holds it, the model that weighs it (the hand, and the scene
    # whose keyframes hold the simulated grip on the can), the ring's skin that covers it (its
    # molds live in molds/) and the list that gives its mass; the report's page and the
    # pictures that show it, and the plates that hold it or its molds; nothing else.
    shown = {f for f in changed_files if f.startswith(("report", "plates/"))}
    assert changed_files - shown == {"parts/ring_distal.step", "parts/ring_distal.stl", "manifest.json",
                                     "params.resolved.yaml", "assembly/rim_hand.step", "assembly/rim_hand.glb",
                                     "sim/rim_hand.xml", "sim/scene.xml", "bom.csv", "skins/ring_skin.step",
                                     "skins/ring_skin.stl"}
    assert {"report.html", "report/rom_ring.png", "report/mold_ring_skin.png", "plates/plate_1.3mf"} <= shown
    assert not shown & {"report/rom_index.png", "report/mold_index_skin.png"}
    assert result.casts_built == ["ring_skin"]

    # A longer proximal phalanx moves the ring's middle and distal phalanges in the hand, but
    # their own shapes (in their part frames) do not change, so they are not rebuilt.
    params["fingers"]["ring"]["proximal_length_mm"] = 44.0
    changed.write_text(yaml.safe_dump(params))
    result = build(changed, root=build_copy.parents[1], jobs=2)
    assert result.built == ["ring_proximal"]
    assert all(not n.startswith(("index", "middle", "little")) for n in result.built)


def test_two_builds_are_byte_identical(built, tmp_path):
    """A second cold build in another folder, by the command line, gives the same bytes."""
    proc = subprocess.run([sys.executable, "-m", "rimcad", "build", str(DEFAULT_PARAMS), "--out", str(tmp_path),
                           "--jobs", "2", "--quiet"], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert _hashes(tmp_path / "out" / "rim_hand") == _hashes(built.out_dir)
    assert "20 built" in proc.stdout and "total (20 parts)" in proc.stdout


def test_an_interrupted_build_leaves_the_previous_output_intact(build_copy, tmp_path):
    params = yaml.safe_load(DEFAULT_PARAMS.read_text())
    for f in params["fingers"].values():  # the four distal phalanges change
        f["height_mm"]["tip"] = 5.8
    changed = tmp_path / "all_changed.yaml"
    changed.write_text(yaml.safe_dump(params))
    before = _hashes(build_copy)
    proc = subprocess.Popen([sys.executable, "-m", "rimcad", "build", str(changed), "--out",
                             str(build_copy.parents[1]), "--jobs", "2", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    staging = build_copy / ".staging" / "parts"
    deadline = time.time() + 120
    while time.time() < deadline and not (staging.is_dir() and any(staging.glob("*.stl"))):
        time.sleep(0.05)
    assert proc.poll() is None, "the build finished before it could be interrupted"
    os.killpg(proc.pid, signal.SIGKILL)  # the harshest interruption: no cleanup code runs
    proc.wait()
    after = {k: v for k, v in _hashes(build_copy).items() if not k.startswith(".staging")}
    assert after == before
    # The next build clears the leftovers and completes.
    from rimcad.build import build

    result = build(changed, root=build_copy.parents[1], jobs=2)
    assert len(result.built) == 4  # the four distal phalanges, whose tip height changed
    assert not (build_copy / ".staging").exists()
    assert not [p for p in build_copy.rglob("*.part")]


def test_atomic_write_leaves_no_partial_file(tmp_path):
    from rimcad.atomic import atomic_path

    target = tmp_path / "a.txt"
    target.write_text("old")
    try:
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        pass
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_cli_build_prints_a_summary_and_the_manifest_lists_relative_paths(built):
    text = (built.out_dir / "manifest.json").read_text()
    manifest = json.loads(text)
    for a in manifest["artifacts"]:
        for rel in a["files"].values():
            assert not Path(rel).is_absolute()
    assert str(ROOT) not in text  # a build folder can be moved


def test_the_assembly_places_every_part_named(built):
    import trimesh

    entry = next(a for a in built.manifest["artifacts"] if a["kind"] == "assembly")
    step = (built.out_dir / entry["files"]["step"]).read_text()
    for a in built.manifest["artifacts"]:
        if a["kind"] == "part":
            assert f"PRODUCT('{a['name']}'" in step
    assert "2000-01-01T00:00:00" in step  # the fixed stamp: two builds give the same bytes
    scene = trimesh.load(built.out_dir / entry["files"]["glb"], file_type="glb", force="scene")
    assert set(scene.graph.nodes_geometry) == {a["name"] for a in built.manifest["artifacts"] if a["kind"] in ("part", "skin")}
    # Metres, as glTF expects: the neutral hand is about 0.2 m long.
    assert 0.15 < scene.extents.max() < 0.3


def test_output_files_are_ordinary_files(built):
    for f in built.out_dir.rglob("*"):
        if f.is_file():
            assert f.stat().st_mode & 0o044 == 0o044, f  # readable by others, as a plain write
