"""A build folder as the model reads it: its manifest (read as rimcad check reads it), its
parameters (which must be the manifest's), its skeleton, its parts' STL files and its skins'
entries, and the paper's test objects in proportion to its length; refused with the reason when
anything is missing or does not match."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rimcad.errors import InputError
from rimcad.folder import MANIFEST, SIM_DIR, read_manifest
from rimcad.params import load_hand
from rimcad.params.schema import HandSpec
from rimcad.sim.objects import TestObject, objects_for
from rimcad.sim.skin import skin_pieces
from rimcad.skeleton import Skeleton, build_skeleton
from rimcad.skins.measure import measure


@dataclass(frozen=True)
class BuildFolder:
    folder: Path
    manifest: dict
    spec: HandSpec
    skeleton: Skeleton
    stl: dict[str, Path]  # part name → absolute STL path
    skins: dict[str, dict]  # skin artifact name → its manifest entry (mass_g, volume_mm3, frame)
    objects: tuple[TestObject, ...]  # the paper's test objects in proportion to this hand's length

    @property
    def sim_dir(self) -> Path:
        return self.folder / SIM_DIR


def read_build(build_dir: Path) -> BuildFolder:
    """The manifest, parameters, skeleton and STL paths of a build; InputError if incomplete."""
    folder = Path(build_dir)
    path = folder / MANIFEST
    if not path.is_file():
        raise InputError("not a build folder: no manifest.json", file=str(folder),
                         allowed="a folder written by rimcad build, e.g. out/rim_hand")
    # Read as rimcad check reads it: a damaged manifest is refused, one naming a file outside
    # the folder ('params_file: /etc/passwd') too, before anything it names is opened.
    manifest, artifacts, problems = read_manifest(folder)
    if manifest is None or problems:
        raise InputError(f"damaged manifest: {problems[0].detail}", file=str(path),
                         allowed="a manifest written by rimcad build (run rimcad build again)")
    params = folder / manifest["params_file"]
    parts = {a["name"]: a for a in artifacts if a["kind"] == "part"}
    spec = load_hand(params)
    if spec.sha256() != manifest.get("params_sha256"):
        raise InputError("the parameters do not match the manifest's params_sha256", file=str(params),
                         allowed="the params.resolved.yaml written with this manifest (rebuild the hand)")
    skeleton = build_skeleton(spec)
    stl = {}
    for part in modelled_parts(skeleton):
        entry = parts.get(part.name)
        rel = (entry or {}).get("files", {}).get("stl")
        if not rel or not (folder / rel).is_file():
            raise InputError(f"part {part.name} has no STL file", file=str(path),
                             allowed="a complete build: run rimcad build again")
        stl[part.name] = (folder / rel).resolve()
    dirs = {p.parent for p in stl.values()}
    if len(dirs) != 1:
        raise InputError("the part STL files are in more than one folder", file=str(path),
                         allowed="one parts/ folder, as rimcad build writes it")
    skins = {a["name"]: a for a in artifacts if a["kind"] == "skin"}
    want = {p.skin for p in skin_pieces(skeleton)}
    if not want <= set(skins):
        raise InputError(f"the manifest lists no skin {sorted(want - set(skins))}", file=str(path),
                         allowed="a build with its skins (rimcad build writes them): run rimcad build again")
    return BuildFolder(folder, manifest, spec, skeleton, stl, skins, objects_for(measure(spec)["hand_length_mm"]))


def modelled_parts(skeleton: Skeleton) -> list:
    """The parts this model places: the carpal block, the four finger rays and the thumb."""
    return [skeleton.carpal, *skeleton.finger_parts(), *skeleton.thumb_parts()]


# -- the joints -----------------------------------------------------------------------------
