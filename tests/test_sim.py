"""The MuJoCo model (rimcad.sim): written from the skeleton, and checked against it.

The hand is built once for the module, its model written and every simulation check run once;
the tests then read those findings, the model's contracts (DESIGN.md §3) and, by damaging copies
of the model, that each check fails when what it guards is broken.
"""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest

from rimcad.errors import InputError
from rimcad.mechanics import nitinol
from rimcad.sim import checks as simchecks
from rimcad.sim import run_checks, scheme, write_sim
from rimcad.sim.mjcf import HAND_FILE, SCENE_FILE, read_build

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT / "params" / "rim_hand.yaml"
FINGERS = ("index", "middle", "ring", "little")


@pytest.fixture(scope="module")
def build_dir(built) -> Path:
    """The session's build of the default hand: rimcad build writes the model too."""
    assert (built.out_dir / "sim" / HAND_FILE).is_file()
    return built.out_dir


@pytest.fixture(scope="module")
def findings(build_dir):
    return run_checks(build_dir)


@pytest.fixture(scope="module")
def build(build_dir):
    return read_build(build_dir)


@pytest.fixture(scope="module")
def model(build_dir):
    return mujoco.MjModel.from_xml_path(str(build_dir / "sim" / SCENE_FILE))


def damaged(build_dir: Path, tmp_path: Path, edit) -> mujoco.MjModel:
    """The model with its hand file edited by ``edit`` (text → text), meshes from the build."""
    sim = tmp_path / "sim"
    sim.mkdir()
    (tmp_path / "parts").symlink_to(build_dir / "parts")
    text = (build_dir / "sim" / HAND_FILE).read_text()
    changed = edit(text)
    assert changed != text, "the edit must change the model"
    (sim / HAND_FILE).write_text(changed)
    shutil.copy(build_dir / "sim" / SCENE_FILE, sim / SCENE_FILE)
    return mujoco.MjModel.from_xml_path(str(sim / SCENE_FILE))


# -- the checks on the built hand ---------------------------------------------------------------

def test_every_simulation_check_passes(findings):
    failed = [f"{f.artifact}: {f.check}: {f.detail}" for f in findings if not f.ok]
    assert not failed, "\n".join(failed)


def test_every_check_of_the_list_was_run(findings):
    """Model-wide checks once, per-finger checks for each of the four rays."""
    by = {}
    for f in findings:
        by.setdefault(f.check, []).append(f.artifact)
    assert sorted(by["compiles"]) == ["sim/rim_hand.xml", "sim/scene.xml"]
    assert sorted(by["matches the build"]) == ["sim/rim_hand.xml", "sim/scene.xml"]
    assert len(by["random controls: no warning, finite state"]) == 1
    assert len(by["part masses match the manifest"]) == 1
    per_finger = ["fingertip follows the skeleton",
                  "flexion pull reaches 90% of the PIP range", "flexion pull: DIP follows the PIP at 2/3",
                  "flexion released: back to neutral", "flexion at full load: rolling coupling holds",
                  "lumbrical pull reaches 90% of the MCP range", "lumbrical pull leaves the PIP and DIP",
                  "lumbrical released: back to neutral", "lumbrical at full load: rolling coupling holds",
                  "flexion excursion per MCP angle = moment arm", "flexion excursion per PIP angle = moment arm",
                  "lumbrical excursion per MCP angle = moment arm", "lumbrical excursion per PIP angle = moment arm"]
    for check in per_finger:
        assert sorted(by[check]) == sorted(f"rh_{f}" for f in FINGERS), check


def test_pull_numbers_are_in_the_findings(findings):
    """The details carry the measured numbers (the report is made of them)."""
    reach = [f for f in findings if f.check.startswith("flexion pull reaches")]
    assert all(re.search(r"PIP \d+\.\d°", f.detail) and "ramp reached the bar at" in f.detail for f in reach)
    coupling = [f for f in findings if f.check.endswith("rolling coupling holds")]
    errors = [float(re.search(r"largest helper error ([\d.]+)°", f.detail).group(1)) for f in coupling]
    assert len(errors) == 8 and max(errors) < simchecks.COUPLING_TOLERANCE_DEG


# -- the written model against the contracts ----------------------------------------------------

def test_writing_is_deterministic_and_leaves_no_temporary_files(build_dir):
    before = {n: (build_dir / "sim" / n).read_bytes() for n in (HAND_FILE, SCENE_FILE)}
    paths = write_sim(build_dir)
    assert paths == {"hand": build_dir / "sim" / HAND_FILE, "scene": build_dir / "sim" / SCENE_FILE}
    assert {n: (build_dir / "sim" / n).read_bytes() for n in before} == before
    assert sorted(p.name for p in (build_dir / "sim").iterdir()) == sorted(before)


def test_model_loads_from_any_working_directory(build_dir, tmp_path, monkeypatch):
    """meshdir is relative to the XML file, not to where Python runs."""
    monkeypatch.chdir(tmp_path)
    m = mujoco.MjModel.from_xml_path(str(build_dir / "sim" / SCENE_FILE))
    assert m.nmesh == 17  # the carpal block and four rays of four parts


def test_names_ranges_and_springs_follow_the_contract(model, build):
    spec = build.spec
    force = spec.actuator.max_tendon_force_n
    for f in FINGERS:
        for j in ("mcp", "pip", "dip"):
            jid = model.joint(f"rh_{f}_{j}").id
            assert model.jnt_range[jid] == pytest.approx(np.radians(spec.joints[j].rom_deg))
            assert model.jnt_limited[jid]
            assert model.jnt_stiffness[jid] == pytest.approx(nitinol.joint_return(spec, j).stiffness_nm_per_rad,
                                                             rel=1e-6)
            assert model.qpos_spring[model.jnt_qposadr[jid]] == 0.0
            for helper, ratio in scheme.HELPERS:
                eq = model.eq(f"rh_{f}_{j}_{helper}")
                assert model.eq_obj1id[eq.id] == model.joint(f"rh_{f}_{j}_{helper}").id
                assert model.eq_obj2id[eq.id] == jid
                assert model.eq_data[eq.id, :5] == pytest.approx([0, ratio, 0, 0, 0])
        dip = model.eq(f"rh_{f}_dip_coupling").id
        assert model.eq_obj1id[dip] == model.joint(f"rh_{f}_dip").id
        assert model.eq_obj2id[dip] == model.joint(f"rh_{f}_pip").id
        assert model.eq_data[dip, 1] == pytest.approx(build.skeleton.fingers[f].dip_per_pip)
        for t in ("flexion", "lumbrical"):
            a = model.actuator(f"rh_{f}_{t}")
            assert model.actuator_trnid[a.id, 0] == model.tendon(f"rh_{f}_{t}").id
            assert model.actuator_ctrlrange[a.id] == pytest.approx([0.0, force])
            assert model.actuator_forcerange[a.id] == pytest.approx([-force, 0.0])
        model.site(f"rh_{f}_base")
        model.site(f"rh_{f}_tip")


def test_tendon_actuators_only_pull(model):
    data = mujoco.MjData(model)
    data.ctrl[:] = model.actuator_ctrlrange[:, 1]
    mujoco.mj_forward(model, data)
    assert (data.actuator_force < 0).all()  # MuJoCo: a negative tendon force shortens the tendon


def test_base_sites_and_tendon_sites_are_the_skeletons_numbers(model, build):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for f in FINGERS:
        finger = build.skeleton.fingers[f]
        site = model.site(f"rh_{f}_base").id
        assert data.site_xpos[site] == pytest.approx(finger.base[:3, 3] / 1000, abs=1e-9)  # 9 digits written
        assert data.site_xmat[site].reshape(3, 3) == pytest.approx(finger.base[:3, :3], abs=1e-8)
        for t in ("flexion", "lumbrical"):
            want = finger.in_hand(finger.tendon_waypoints(t)) / 1000
            got = np.array([data.site_xpos[model.site(f"rh_{f}_{t}_{i}").id] for i in range(len(want))])
            assert got == pytest.approx(want, abs=1e-9)
            assert model.tendon(f"rh_{f}_{t}").id >= 0


def test_keyframes_neutral_and_functional(model, build):
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("neutral").id)
    assert data.qpos == pytest.approx(np.zeros(model.nq))
    mujoco.mj_resetDataKeyframe(model, data, model.key("functional").id)
    for f in FINGERS:
        for j in ("mcp", "pip"):
            assert data.qpos[model.joint(f"rh_{f}_{j}").qposadr[0]] == pytest.approx(
                math.radians(nitinol.FUNCTIONAL_ANGLE_DEG[j]))
    assert max(abs(v) for v in simchecks.equality_residuals_rad(model, data).values()) < 1e-8


def test_rolling_hinges_reproduce_the_skeletons_joint(build):
    """The three hinges of each joint give joint_transform exactly, at any angle."""
    for finger in build.skeleton.fingers.values():
        for j in ("mcp", "pip", "dip"):
            h = scheme.rolling_hinges(finger, j)
            for theta in np.radians([-20, 5, 45, 89, 110]):
                want = np.linalg.inv(h.rest) @ scheme.relative_pose(finger, j, theta)
                assert h.local_transform(theta) == pytest.approx(want, abs=1e-9)


def test_not_a_build_folder_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="no manifest.json"):
        write_sim(tmp_path)


def test_missing_model_is_a_failed_finding(build_dir, tmp_path):
    for name in ("manifest.json", "params.resolved.yaml"):
        shutil.copy(build_dir / name, tmp_path / name)
    (tmp_path / "parts").symlink_to(build_dir / "parts")
    found = run_checks(tmp_path)
    assert [(f.check, f.ok) for f in found] == [("present", False), ("present", False)]


# -- each check fails when what it guards is broken ---------------------------------------------

def test_fingertip_check_catches_a_wrong_coupling(build_dir, build, tmp_path):
    m = damaged(build_dir, tmp_path, lambda t: t.replace(
        'joint1="rh_ring_dip" joint2="rh_ring_pip" polycoef="0 0.666666667 0 0 0"',
        'joint1="rh_ring_dip" joint2="rh_ring_pip" polycoef="0 0.5 0 0 0"'))
    found = {f.artifact: f for f in simchecks.check_fingertips(m, build)}
    assert not found["rh_ring"].ok
    assert found["rh_index"].ok


def test_excursion_check_catches_a_moved_tendon_exit(build_dir, build, tmp_path):
    """The flexion tendon's exit from the proximal phalanx at the PIP, 1 mm more palmar."""
    site = re.compile(r'(<site name="rh_middle_flexion_6" pos="[-\d.e]+ )([-\d.e]+)')
    m = damaged(build_dir, tmp_path, lambda t: site.sub(lambda g: g.group(1) + str(float(g.group(2)) + 0.001), t))
    found = {(f.artifact, f.check): f for f in simchecks.check_excursions(m, build)}
    assert not found[("rh_middle", "flexion excursion per PIP angle = moment arm")].ok
    assert found[("rh_middle", "lumbrical excursion per MCP angle = moment arm")].ok


def test_coupling_check_catches_soft_constraints(build_dir, build, tmp_path):
    """MuJoCo's default equality softness: the rolling joint slips under the full pull."""
    m = damaged(build_dir, tmp_path, lambda t: t.replace(
        '<equality solref="0.002 1" solimp="0.9999 0.9999 0.001" />', ""))
    p = simchecks.pull(m, build.spec.side, build.skeleton.fingers["middle"], "flexion",
                       build.spec.actuator.max_tendon_force_n)
    assert p.rolling_error_deg > simchecks.COUPLING_TOLERANCE_DEG


def test_return_check_catches_a_missing_spring(build_dir, build, tmp_path):
    """Without the Nitinol nothing brings the finger back."""
    m = damaged(build_dir, tmp_path, lambda t: re.sub(r'stiffness="[^"]*"', 'stiffness="0"', t))
    p = simchecks.pull(m, build.spec.side, build.skeleton.fingers["middle"], "lumbrical",
                       build.spec.actuator.max_tendon_force_n)
    assert p.held_deg["mcp"] > 80
    assert p.return_s is None


def test_the_build_lists_the_model_and_rewrites_it_identically(build_dir, tmp_path):
    """rimcad build writes sim/ and a manifest entry of kind mjcf; writing it again from the
    same build gives the same bytes."""
    import json

    manifest = json.loads((build_dir / "manifest.json").read_text())
    entry = next(a for a in manifest["artifacts"] if a["kind"] == "mjcf")
    assert set(entry["files"].values()) == {f"sim/{HAND_FILE}", f"sim/{SCENE_FILE}"}
    copy = tmp_path / "copy"
    shutil.copytree(build_dir, copy)
    before = (copy / "sim" / HAND_FILE).read_bytes()
    write_sim(copy)
    assert (copy / "sim" / HAND_FILE).read_bytes() == before
