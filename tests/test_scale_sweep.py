"""The sweep's hardest end built whole (issue 6): the smallest hand the design makes over the
ANSUR II range (a 5th-percentile woman's length at the narrowest breadth at that length) as a
left hand, where the gaps between the rays are at their clearance and every part is mirrored.
The largest (a 95th-percentile man's length and breadth, right) is checked at the skeleton's
level with the rest of the sweep: its sections only grow, and the default right hand is built
whole by every test run already (a whole build of it cost the suite two more minutes).

It is built once (about 20-30 s with two workers) and checked as `rimcad check` and
`rimcad sim` would: every part, skin and mold piece a sound mesh (watertight, consistently
wound with a positive volume, i.e. outward normals, one shell, manifold3d accepts it, the
manifest's volume), every mold set castable (pieces apart, cavity = skin within 1 %, every skin
face cast, no undercut, each piece pulls free), every skin fits its skeleton, the MJCF compiles
and its fingertips follow the skeleton's forward kinematics; the narrowest hand's parts also
clear each other and its tendons run free over the range of motion (the guard rail's claim).
The cheap levels of the whole sweep, both sides, are tests/test_scale.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import DEFAULT_PARAMS
from test_scale import NARROWEST_MM, SHORTEST

# Its module-scoped fixtures are costly: every test here runs on the xdist worker that made them.
pytestmark = pytest.mark.xdist_group("test_scale_sweep")

EXTREMES = {"smallest_left": (SHORTEST, NARROWEST_MM[SHORTEST], "left")}


@pytest.fixture(scope="module", params=list(EXTREMES))
def extreme(request, tmp_path_factory):
    from rimcad.build import build

    length, breadth, side = EXTREMES[request.param]
    root = tmp_path_factory.mktemp(request.param)
    result = build(DEFAULT_PARAMS, root=root, jobs=2,
                   size={"hand_length_mm": length, "hand_breadth_mm": breadth, "side": side})
    return request.param, result


@pytest.fixture(scope="module")
def meshes(extreme):
    from rimcad.check import check_files

    _, result = extreme
    artifacts = result_manifest(result)["artifacts"]
    out = {}
    for a in artifacts:
        if a["kind"] in ("part", "skin", "mold"):
            out[a["name"]] = (a, *check_files(result.out_dir, a["name"], a))
    return out


def result_manifest(result) -> dict:
    import json

    return json.loads((result.out_dir / "manifest.json").read_text(encoding="utf-8"))


def test_the_extremes_are_the_sizes_asked_for(extreme):
    from rimcad.params.scale import measure

    name, result = extreme
    length, breadth, side = EXTREMES[name]
    got = measure(result.spec)
    assert result.spec.side == side
    assert (got["hand_length_mm"], got["hand_breadth_mm"]) == (pytest.approx(length, abs=1e-6),
                                                                pytest.approx(breadth, abs=1e-6))


def test_every_part_skin_and_mold_piece_is_a_sound_mesh(extreme, meshes):
    kinds = [a["kind"] for a, _, _ in meshes.values()]
    assert (kinds.count("part"), kinds.count("skin"), kinds.count("mold")) == (20, 6, 18)
    failed = [f"{f.artifact}: {f.check}: {f.detail}" for _, found, _ in meshes.values() for f in found if not f.ok]
    assert not failed
    for name, (a, found, solid) in meshes.items():
        assert solid is not None and solid.volume() > 0, name
        assert {"watertight", "consistent winding", "positive volume", "one shell"} <= {f.check for f in found}


def test_every_mold_set_casts_its_skin_and_every_skin_fits(extreme, meshes):
    from rimcad.molds.report import check_casts
    from rimcad.skeleton import build_skeleton

    _, result = extreme
    skeleton = build_skeleton(result.spec)
    parts = {n: solid for n, (a, _, solid) in meshes.items() if a["kind"] == "part"}
    findings = check_casts(result.out_dir, skeleton, result_manifest(result)["artifacts"], parts)
    failed = [f"{f.artifact}: {f.check}: {f.detail}" for f in findings if not f.ok]
    assert not failed
    checks = {f.check for f in findings}
    assert {"cavity equals skin", "pulls free", "mold pieces apart", "skin fits the skeleton"} <= checks
    assert sum(f.check == "cavity equals skin" for f in findings) == 6


def test_the_model_compiles_and_its_fingertips_follow_the_skeleton(extreme):
    from rimcad.sim import checks as simchecks
    from rimcad.sim.mjcf import HAND_FILE, read_build

    _, result = extreme
    build = read_build(result.out_dir)
    found, models = simchecks.check_compiles(build)
    assert all(f.ok for f in found), [f.detail for f in found if not f.ok]
    tips = simchecks.check_fingertips(models[HAND_FILE], build)
    assert len(tips) == 5 and all(f.ok for f in tips), [f.detail for f in tips if not f.ok]


def test_the_small_thumbs_tendons_pull_and_its_palm_squeezes_as_the_default_does(extreme):
    """The thumb's five tendons pulled alone at the stall force, and the palm squeezed across,
    on the smallest left hand: its light thumb stays stable under the explicit damping (critical
    damping alone blew its MCP and IP up in 24 ms) and the squeeze runs across a mirrored palm.
    (Its fingers reach and hold their couplings too, but the index's and middle's skins press on
    their neighbours' at the narrowest gaps, and their friction keeps those fingers from coming
    back within 5° of neutral: see the README's per-user hands.)"""
    from rimcad.sim import checks as simchecks
    from rimcad.sim.mjcf import HAND_FILE, read_build

    _, result = extreme
    build = read_build(result.out_dir)
    _, models = simchecks.check_compiles(build)
    pulls, _ = simchecks.check_pulls(models[HAND_FILE], build)
    thumb = [f for f in pulls if f.artifact == "lh_thumb"]
    assert len(thumb) == 16 and all(f.ok for f in thumb), [f"{f.check}: {f.detail}" for f in thumb if not f.ok]
    (squeeze,) = simchecks.check_palm_compression(models[HAND_FILE], build)
    assert squeeze.ok, squeeze.detail


def test_a_left_hands_joints_carry_lh_names_and_flex_toward_the_palm(extreme):
    import mujoco

    from rimcad.sim import checks as simchecks
    from rimcad.sim.mjcf import HAND_FILE, read_build
    from rimcad.sim.state import set_pose

    name, result = extreme
    side = EXTREMES[name][2]
    prefix = "lh" if side == "left" else "rh"
    model = mujoco.MjModel.from_xml_path(str(result.out_dir / "sim" / HAND_FILE))
    joints = [model.joint(i).name for i in range(model.njnt)]
    assert joints and all(j.startswith(f"{prefix}_") for j in joints)
    data = mujoco.MjData(model)
    build = read_build(result.out_dir)
    for finger in ("index", "middle", "ring", "little"):
        site = model.site(f"{prefix}_{finger}_tip").id
        tips = []
        for angle in (0.0, math.radians(60.0)):
            set_pose(model, data, {f"{prefix}_{finger}_mcp": angle, f"{prefix}_{finger}_pip": angle})
            tips.append(simchecks._in_palm_frame(model, data, side, data.site_xpos[site].copy()))
        # Palmar is +y in the hand frame on either side: flexion carries the tip toward the palm.
        assert tips[1][1] - tips[0][1] > 0.02, (finger, tips)
    # The thumb lies on the hand frame's -z side of a left hand, +z of a right one.
    thumb = build.skeleton.thumb.in_hand([0.0, 0.0, 0.0])
    assert np.sign(thumb[2]) == (-1 if side == "left" else 1)


def test_the_narrowest_hand_clears_itself_and_its_tendons_run_free(extreme, meshes):
    """The breadth's guard rail says the rays may close this far and no further: the meshes
    agree, over `rimcad check`'s grid of finger poses (MCP × PIP, the rolling CMCs at half and
    full range). The thumb's poses are left to `rimcad check` itself (the skeleton's clearance
    check covers them when the guard rail is found, and the thumb moves with the index)."""
    name, result = extreme
    if name != "smallest_left":
        pytest.skip("the guard rail's claim is about the narrowest hand")
    from rimcad.mesh.interference import check_interference, pose_grid
    from rimcad.mesh.tendons import check_tendon_paths
    from rimcad.skeleton import build_skeleton

    skeleton = build_skeleton(result.spec)
    parts = {n: solid for n, (a, _, solid) in meshes.items() if a["kind"] == "part"}
    neutral_thumb = ((0.0, 0.0, 0.0), 0.0, 0.0)
    poses = [p for p in pose_grid(skeleton) if p[1] == neutral_thumb]
    assert len(poses) >= 49 + 18  # the MCP × PIP grid and the CMC corners (and the thumb-straight repeat)
    findings = check_interference(skeleton, parts, poses) + check_tendon_paths(skeleton, parts, poses)
    failed = [f"{f.artifact}: {f.check}: {f.detail}" for f in findings if not f.ok]
    assert not failed
    assert sum(f.check == "no interpenetration" for f in findings) > 100
