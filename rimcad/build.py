"""The build: parameters → skeleton → part files and a manifest, with a cache and workers.

Each part's cache key is the hash of exactly what shapes it (its skeleton geometry, the mesh
settings and the CAD code), so changing one finger rebuilds that finger's parts only. The
output folder is the cache: a part whose key and file hashes match the previous manifest is
kept as it is, and a build that changes nothing never imports the CAD kernel.

New files are staged in a hidden folder and moved into place only when every part has been
made; from then on every change to the output goes through a rollback journal
(rimcad.atomic.journal), so a failed or killed build leaves the previous output exactly.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import errno
import fcntl
import hashlib
import json
import multiprocessing
import os
import shutil
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from rimcad import __version__
from rimcad.cache import code_digest, file_sha256, reusable
from rimcad.atomic import BACKUP, journal, recover, remove, replace, write_bytes, write_text
from rimcad.errors import FILE_CHARS, InputError, OutputError, shorten
from rimcad.folder import ASSEMBLY_DIR, BOM_FILE, MANIFEST, MOLDS_DIR, OUT_DIR, PARAMS_FILE, PARTS_DIR, inside_folder, output_dirs
from rimcad.params import dump_hand
from rimcad.sizing import apply_flags, load_hand
from rimcad.params.schema import HandSpec, canonical_json
from rimcad.skeleton import Skeleton, build_skeleton
from rimcad.skeleton.palm import WRIST_DOWN, CarpalGeometry
from rimcad.molds.plan import cast_entries, plan_casts
from rimcad.plates import PlatesPlan, PrintItem, plan_plates, write_plates
from rimcad.workers import ignore_interrupt, run_assembly, run_cast, run_part

FORMATS = ("step", "stl")
STAGING = ".staging"
MOLD_STAGING = "molds"  # mold pieces, staged beside the parts and moved to molds/<hand>/


@dataclass
class BuildResult:
    spec: HandSpec
    out_dir: Path
    molds_dir: Path
    manifest: dict
    built: list[str] = field(default_factory=list)
    cached: list[str] = field(default_factory=list)
    seconds: float = 0.0
    part_seconds: dict[str, float] = field(default_factory=dict)
    casts_built: list[str] = field(default_factory=list)  # skins whose skin and mold set were made
    casts_cached: list[str] = field(default_factory=list)


def cad_code_digest() -> str:
    return code_digest("rimcad.cad")


def _assembly_brep(parts: list[dict]) -> dict | None:
    """The assembly STEP holds every part's solid as its own STEP file holds it."""
    breps = [a.get("brep") for a in parts]
    if not breps or None in breps:
        return None
    return {key: sum(b[key] for b in breps) for key in ("solids", "faces", "volume_mm3")}


def _previous(out_dir: Path) -> dict[str, dict]:
    try:
        manifest = json.loads((out_dir / MANIFEST).read_text(encoding="utf-8"))
        return {a["name"]: a for a in manifest.get("artifacts", [])}
    except (FileNotFoundError, ValueError, KeyError, TypeError):
        return {}


def cast_code_digest() -> str:
    # What a worker runs to cast (the skins' geometry is in the casts' keys as data).
    return code_digest("rimcad.molds.artifact")


class _InProcess:
    """The executor interface, run here: for one worker, no process is worth starting."""

    def map(self, fn, tasks):
        return (fn(t) for t in tasks)

    def submit(self, fn, arg):
        future = cf.Future()
        future.set_result(fn(arg))
        return future


@contextlib.contextmanager
def _executor(workers: int):
    """Worker processes (or none, for one worker) that a failure or Ctrl-C stops at once:
    queued tasks cancelled, running ones ended, before the caller removes what they staged."""
    if workers == 1:
        yield _InProcess()
        return
    # forkserver, not fork: a process forked after OCCT has run a boolean can deadlock in
    # OCCT's thread pool. The server only imports the kernel (once, preloaded), then forks each
    # worker from that clean state, saving a 2 s import per worker.
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["rimcad.cad.artifact"])
    _start_forkserver_deaf_to_ctrl_c()
    pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=ignore_interrupt)
    try:
        yield pool
    except BaseException:
        # The workers ignore Ctrl-C (the parent alone answers it, once); end them here, or
        # the pool's exit would wait for every queued part to be built.
        processes = list((getattr(pool, "_processes", None) or {}).values())  # no public API before 3.14
        for process in processes:
            process.terminate()
        for process in processes:
            process.join()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _start_forkserver_deaf_to_ctrl_c() -> None:
    """Start the fork server with SIGINT ignored: it inherits that, so a Ctrl-C while it
    imports the kernel does not print its traceback, and so do the workers it forks."""
    from multiprocessing import forkserver

    if threading.current_thread() is not threading.main_thread():
        return  # signal handlers are the main thread's; the workers' initializer still applies
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, old)


def _plan_plates(spec: HandSpec, plan: list, results: dict, cast_artifacts: list[dict], staged_casts: set[str],
                 previous: dict, out_dir: Path) -> PlatesPlan:
    """Every printed part and mold piece, read from where this build has it (staged or kept)."""
    staging = out_dir / STAGING
    items = [PrintItem(p.name, "skeleton", (staging if p.name in results else out_dir) / f["stl"],
                       (results.get(p.name) or previous[p.name])["sha256"]["stl"],
                       WRIST_DOWN if isinstance(p, CarpalGeometry) else None) for p, _, f, _ in plan]
    items += [PrintItem(a["name"], "molds", staging / MOLD_STAGING / Path(a["files"]["stl"]).name
                        if a["casts"] in staged_casts else out_dir / a["files"]["stl"], a["sha256"]["stl"], tuple(a["pull"]))
              for a in cast_artifacts if a["kind"] == "mold"]
    return plan_plates(items, spec.bed_mm, code_digest("rimcad.plates"), previous.get(f"{spec.name}_plates"),
                       out_dir, spec.source)


OUT_ALLOWED = "a folder that exists or can be created, and that this user can write"


def check_output_root(root: Path, flag: str) -> None:
    """Refuse an output root this build could not write, before anything is made or created:
    a file or a device (``--out /dev/null``), a folder on a read-only file system or without
    write permission, or a path the file system cannot hold (a name over 255 bytes)."""
    probe = root
    try:
        while not probe.exists() and probe != probe.parent:
            probe = probe.parent  # the nearest existing folder is the one the build creates in
        if not probe.is_dir():
            what = "a device" if probe.is_char_device() or probe.is_block_device() else "a file"
            raise InputError(f"{shorten(str(probe), FILE_CHARS)} is {what}, not a folder", key=flag, value=str(root), value_chars=FILE_CHARS,
                             allowed=OUT_ALLOWED)
    except OSError as exc:
        raise InputError(f"cannot be used: {exc.strerror or exc}", key=flag, value=str(root), value_chars=FILE_CHARS,
                         allowed=OUT_ALLOWED) from None
    if not os.access(probe, os.W_OK | os.X_OK):
        read_only = os.statvfs(probe).f_flag & os.ST_RDONLY
        why = "on a read-only file system" if read_only else "not writable by this user"
        raise InputError(f"{shorten(str(probe), FILE_CHARS)} is {why}", key=flag, value=str(root), value_chars=FILE_CHARS, allowed=OUT_ALLOWED)


LOCK_SUFFIX = ".lock"


@contextlib.contextmanager
def build_lock(root: Path, name: str, flag: str):
    """Hold ``out/.<hand>.lock`` under the output root for the whole build.

    A second build of the same hand into the same root is refused at once (exit 2) rather
    than made to wait: both would write one staging folder and one set of files, and a build
    waiting behind a long one looks hung; two hands into one root do not conflict and both
    run. The lock is the kernel's (flock), so a killed build never leaves it held. The file
    is removed when the lock is released (and ``out/`` too if this build made it and left it
    empty), so a refused build leaves the output root as it found it."""
    path = root / OUT_DIR / f".{name}{LOCK_SUFFIX}"
    made_out = not path.parent.exists()
    for _ in range(100):  # each retry follows a holder that removed the file as it released
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except FileNotFoundError:
            continue  # out/ was removed between the two calls by a build releasing its lock
        except OSError as exc:
            raise InputError(f"cannot create {shorten(str(path), FILE_CHARS)}: {exc.strerror or exc}", key=flag,
                             value=str(root), value_chars=FILE_CHARS, allowed=OUT_ALLOWED) from None
        lock = os.fdopen(fd, "r+")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = lock.read(32).strip()
            lock.close()
            raise InputError(f"another rimcad build{f' (process {holder})' if holder.isdigit() else ''} is "
                             f"writing {name} into this folder (it holds {shorten(str(path), FILE_CHARS)})", key=flag,
                             value=str(root), value_chars=FILE_CHARS, allowed="wait for it to finish, or build into another --out") from None
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        lock.close()  # locked a file its holder had just removed: lock the one now there
    else:
        raise InputError(f"cannot lock {shorten(str(path), FILE_CHARS)}: it keeps being replaced", key=flag,
                         value=str(root), value_chars=FILE_CHARS, allowed=OUT_ALLOWED)
    try:
        lock.truncate(0)
        lock.write(str(os.getpid()))
        lock.flush()
        yield
    finally:
        with contextlib.suppress(OSError):
            path.unlink()  # still held: a build that opened it meanwhile sees it gone and retries
        lock.close()
        if made_out:
            with contextlib.suppress(OSError):
                path.parent.rmdir()  # only if empty: a refused first build leaves no out/


# Below this, a failed write is told as a full disk (design choice: a part's STEP and STL are
# at most a few MB, and the atomic writer has removed its partial file by the time this is read).
FULL_DISK_BYTES = 16 * 2**20


def output_failure(exc: BaseException, out_dir: Path) -> OutputError | None:
    """A failure to write the output as one line (exit 1): the file and the cause. None when
    ``exc`` is no write failure (a bug keeps its traceback; Ctrl-C its own message)."""
    if isinstance(exc, OutputError):
        return exc
    if isinstance(exc, OSError) and exc.errno is not None:
        where = shorten(exc.filename, 200) if exc.filename else str(out_dir)
        return OutputError(f"cannot write {where}: {exc.strerror}; the previous output is left as it was")
    if isinstance(exc, Exception):
        try:
            free = os.statvfs(out_dir if out_dir.exists() else out_dir.parents[1]).f_bavail
            free *= os.statvfs(out_dir if out_dir.exists() else out_dir.parents[1]).f_frsize
        except OSError:
            return None
        if free < FULL_DISK_BYTES:
            return OutputError(f"cannot write into {shorten(str(out_dir), 200)}: {os.strerror(errno.ENOSPC)} "
                               f"({free / 1024:.0f} kB free; {shorten(str(exc), 120)}); the previous output "
                               "is left as it was")
    return None


def recover_folder(folder: Path, flag: str = "DIR") -> bool:
    """Before a command reads a build folder (out/<hand>/): undo a build killed while it
    published there, under that build's lock (exit 2 if a build is running). True if undone."""
    folder = Path(folder).absolute()
    if not (folder / BACKUP).exists() or len(folder.parents) < 2:
        return False
    molds_dir = folder.parents[1] / MOLDS_DIR / folder.name  # where output_dirs puts them
    if folder.parent.name != OUT_DIR:  # a copied folder: no build can be writing it
        return recover(folder, molds_dir)
    with build_lock(folder.parents[1], folder.name, flag):
        return recover(folder, molds_dir)


def prepare(params: str | Path, size: dict | None = None) -> Skeleton:
    """Load, validate and lay out the hand, sized by ``size`` (rimcad.sizing.apply_flags'
    arguments) if given; raises InputError before anything is written."""
    spec = load_hand(params)
    if size:
        spec = apply_flags(spec, **size)
    return build_skeleton(spec)


def build(params: str | Path, root: str | Path | None = None, jobs: int | None = None,
          reporter=None, size: dict | None = None) -> BuildResult:
    """Build every part of the hand described by ``params``.

    Args:
        params: the parameter file.
        root: folder that receives ``out/<hand>/`` and ``molds/<hand>/`` (default: the
            working directory).
        jobs: worker processes (default: the number of CPUs).
        reporter: an object with ``start(total)``, ``advance(name, cached)`` and ``stop()``
            for progress display, or None.
        size: ``hand_length_mm``, ``hand_breadth_mm``, ``side`` for a per-user hand sized
            from ``params`` (each None: the base's own).
    """
    t0 = time.perf_counter()
    if jobs is not None and jobs < 1:
        raise InputError("must be at least 1", key="--jobs", value=jobs, allowed="a positive integer")
    base = Path(root) if root is not None else Path.cwd()
    check_output_root(base, "--out" if root is not None else "the working folder")
    skeleton = prepare(params, size)
    out_dir, _ = output_dirs(root, skeleton.spec.name)
    with build_lock(base, skeleton.spec.name, "--out" if root is not None else "the working folder"):
        try:
            recover(*output_dirs(root, skeleton.spec.name))  # a build killed while it published: undone first
            with contextlib.ExitStack() as publishing:
                return _build(skeleton, root, jobs, reporter, t0, publishing)
        except BaseException as exc:
            # Whatever stopped the build (a full disk, a bug, Ctrl-C): nothing it staged stays.
            # The workers are stopped by now (_executor), so nothing writes there any more.
            shutil.rmtree(out_dir / STAGING, ignore_errors=True)
            failure = output_failure(exc, out_dir)
            if failure is not None:
                raise failure from None
            raise


def _build(skeleton: Skeleton, root: str | Path | None, jobs: int | None, reporter, t0: float,
           publishing: contextlib.ExitStack) -> BuildResult:
    spec = skeleton.spec
    out_dir, molds_dir = output_dirs(root, spec.name)
    code = cad_code_digest()
    previous = _previous(out_dir)
    parts = skeleton.parts()
    plan = []
    for part in parts:
        key = hashlib.sha256(canonical_json({"part": part.digest(), "mesh": spec.mesh.__dict__, "code": code})
                             .encode()).hexdigest()
        files = {fmt: f"{PARTS_DIR}/{part.name}.{fmt}" for fmt in FORMATS}
        plan.append((part, key, files, reusable(previous.get(part.name), key, out_dir)))

    # Skins and their mold sets: the skin's key hashes its sections and the code that draws
    # it, the molds' the skin's key, the mold parameters and the mold code.
    casts = plan_casts(skeleton, out_dir, molds_dir, previous, lambda e, k: reusable(e, k, out_dir),
                       skin_code=hashlib.sha256((code + cast_code_digest()).encode()).hexdigest(),
                       mold_code=cast_code_digest())
    cast_todo = [c for c in casts if not c.reuse]

    staging = out_dir / STAGING
    if staging.exists():
        shutil.rmtree(staging)  # left by an interrupted build; never part of the output
    results: dict[str, dict] = {}
    cast_results: dict[str, dict] = {}
    todo = [(p, k, f) for p, k, f, reuse in plan if not reuse]
    # The assembly STEP holds every part: its key is theirs together with where they sit.
    frames = skeleton.frames()  # the neutral pose
    assembly_name = f"{spec.name}_assembly"
    assembly_files = {fmt: f"{ASSEMBLY_DIR}/{spec.name}.{fmt}" for fmt in ("step", "glb")}
    assembly_key = hashlib.sha256(canonical_json({
        "parts": [k for _, k, _, _ in plan], "code": code,
        "frames": {n: np.round(t, 9).tolist() for n, t in frames.items()}}).encode()).hexdigest()
    old_assembly = previous.get(assembly_name)
    assembly_todo = not reusable(old_assembly, assembly_key, out_dir, formats=("step",))
    if reporter:
        reporter.start(len(plan) + len(casts) + 1)
        for p, _, _, reuse in plan:
            if reuse:
                reporter.advance(p.name, cached=True)
        for c in casts:
            if c.reuse:
                reporter.advance(f"{c.name} and molds", cached=True)
        if not assembly_todo:
            reporter.advance(assembly_name, cached=True)
    try:
        if todo or assembly_todo or cast_todo:
            staging.mkdir(parents=True, exist_ok=True)
            tasks = [(p, spec.mesh, {fmt: staging / rel for fmt, rel in f.items()}) for p, _, f in todo]
            cast_tasks = [(c.geom, spec.skin.mold, spec.mesh, {fmt: staging / rel for fmt, rel in c.skin_files.items()},
                           {n: staging / MOLD_STAGING / Path(rel).name for n, rel in c.mold_files.items()})
                          for c in cast_todo]
            rebuilt = {p.name for p, _, _ in todo}
            steps = {p.name: (staging if p.name in rebuilt else out_dir) / f["step"] for p, _, f, _ in plan}
            from rimcad.mesh.assembly import part_colours

            assembly_task = (spec.name, frames, steps, part_colours(skeleton), staging / assembly_files["step"])
            workers = max(1, min(jobs or os.cpu_count() or 1, len(tasks) + len(cast_tasks)))
            with _executor(workers) as pool:
                # The casts first: small tasks, queued ahead of the parts so they fill the gaps.
                cast_futures = [pool.submit(run_cast, t) for t in cast_tasks]
                for name, res in pool.map(run_part, tasks):
                    results[name] = res
                    if reporter:
                        reporter.advance(name, cached=False)
                for future in cast_futures:
                    name, res = future.result()
                    cast_results[name] = res
                    if reporter:
                        reporter.advance(f"{name} and molds", cached=False)
                if assembly_todo:  # after every part, since it reads their files
                    pool.submit(run_assembly, assembly_task).result()
                    if reporter:
                        reporter.advance(assembly_name, cached=False)
    finally:
        if reporter:
            reporter.stop()
    # The print plates are laid out before anything moves into place: a bed too small for a
    # part is bad input and must leave the previous output as it was.
    cast_artifacts = [e for c in casts for e in cast_entries(c, cast_results.get(c.name), previous, spec)]
    try:
        plates = _plan_plates(spec, plan, results, cast_artifacts, {c.name for c in cast_todo}, previous, out_dir)
    except InputError:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    # Every part is made: move the staged files into place, then write the rest, the manifest
    # last. Each file is published live (the model reads the parts, the report the GLB), all of
    # them under one journal: any failure from here on puts the previous output back.
    publishing.enter_context(journal(out_dir, molds_dir))  # held until this returns; undone if it raises
    for part, _, files in todo:
        for rel in files.values():
            replace(staging / rel, out_dir / rel)
    if assembly_todo:
        replace(staging / assembly_files["step"], out_dir / assembly_files["step"])
    for c in cast_todo:
        for rel in c.skin_files.values():
            replace(staging / rel, out_dir / rel)
        for rel in c.mold_files.values():
            replace(staging / MOLD_STAGING / Path(rel).name, out_dir / rel)
    if staging.exists():
        shutil.rmtree(staging)

    artifacts = []
    density = spec.print_material.density_g_cm3
    for part, key, files, reuse in plan:
        old = previous.get(part.name, {})
        res = results.get(part.name)
        volume = res["volume_mm3"] if res else old["volume_mm3"]
        artifacts.append({
            "name": part.name,
            "kind": "part",
            "finger": part.finger,
            "segment": part.segment,
            "files": files,
            "sha256": res["sha256"] if res else old["sha256"],
            # The solid written to the STEP file (unrounded): what a reader must find again.
            "brep": res["brep"] if res else old.get("brep"),
            "volume_mm3": round(volume, 3),
            "mass_g": round(volume * density / 1000.0, 3),
            "material": spec.print_material.name,
            "watertight": res["watertight"] if res else old["watertight"],
            "triangles": res["triangles"] if res else old["triangles"],
            "cache_key": key,
        })
    # The GLB for viewers comes from the part and skin meshes just written (no CAD kernel,
    # cheap). Its key is its own, not the STEP's: a skin, where it sits or the GLB's code changes
    # the GLB alone.
    skin_entries = [a for a in cast_artifacts if a["kind"] == "skin"]
    glb_key = hashlib.sha256(canonical_json({
        "pieces": [[a["name"], a["material"], a["sha256"]["stl"], a.get("frame")] for a in artifacts + skin_entries],
        "assembly": assembly_key, "code": code_digest("rimcad.mesh.assembly", "rimcad.mesh.gltf")}).encode()).hexdigest()
    if not reusable(old_assembly, glb_key, out_dir, formats=("glb",), key_field="glb_cache_key"):
        from rimcad.mesh.assembly import assembly_glb  # trimesh: only when the GLB is made

        write_bytes(out_dir / assembly_files["glb"], assembly_glb(skeleton, artifacts + skin_entries, out_dir))
    artifacts.append({"name": assembly_name, "kind": "assembly", "files": assembly_files,
                      "sha256": {fmt: file_sha256(out_dir / rel) for fmt, rel in assembly_files.items()},
                      "pose": "neutral", "parts": [a["name"] for a in artifacts], "cache_key": assembly_key,
                      "skins": [a["name"] for a in skin_entries], "glb_cache_key": glb_key,
                      "brep": _assembly_brep(artifacts)})
    artifacts += cast_artifacts
    from rimcad.slicer import slice_build  # PrusaSlicer, when installed (rimcad.slicer)

    artifacts.append(slice_build(write_plates(plates, out_dir, spec.name, spec.bed_mm), out_dir, spec, file_sha256))
    skins = [a for a in artifacts if a["kind"] == "skin"]
    molds = [a for a in artifacts if a["kind"] == "mold"]
    parts_volume = sum(a["volume_mm3"] for a in artifacts if a["kind"] == "part")
    parts_mass = sum(a["mass_g"] for a in artifacts if a["kind"] == "part")
    skin_mass = sum(a["mass_g"] for a in skins)
    # The bill of materials and cut lists: skeleton lengths, the parts' masses and the casts'
    # silicone (cheap: no CAD).
    from rimcad.bom import bill_of_materials, bom_csv

    bom = bom_csv(bill_of_materials(skeleton, artifacts))
    if file_sha256(out_dir / BOM_FILE) != hashlib.sha256(bom.encode("utf-8")).hexdigest():
        write_text(out_dir / BOM_FILE, bom)  # unchanged: left as it is, as every other output
    artifacts.append({"name": f"{spec.name}_bom", "kind": "bom", "files": {"csv": BOM_FILE},
                      "sha256": {"csv": file_sha256(out_dir / BOM_FILE)}})
    manifest = {
        "hand": spec.name,
        "side": spec.side,
        "params_sha256": spec.sha256(),
        "params_file": PARAMS_FILE,
        "rimcad_version": __version__,
        "artifacts": artifacts,
        # volume_mm3 and mass_g: the printed parts; the skins on their own and with the parts
        # (the hand); the molds and the silicone to mix are the caster's, not the hand's.
        "totals": {"parts": len(parts),
                   "volume_mm3": round(parts_volume, 3),
                   "mass_g": round(parts_mass, 3),
                   "skins": len(skins),
                   "skin_volume_mm3": round(sum(a["volume_mm3"] for a in skins), 3),
                   "skin_mass_g": round(skin_mass, 3),
                   "hand_mass_g": round(parts_mass + skin_mass, 3),
                   "mold_pieces": len(molds),
                   "mold_mass_g": round(sum(a["mass_g"] for a in molds), 3),
                   "silicone_to_mix_g": round(sum(a["cast"]["silicone_g"] + a["cast"].get("seal_g", 0.0)
                                                  for a in skins), 2)},
    }
    header = f"# Resolved parameters of this build (from {spec.source}); rimcad build reads this file too.\n"
    write_text(out_dir / PARAMS_FILE, header + yaml.safe_dump(dump_hand(spec), sort_keys=False))
    # The MuJoCo model reads the manifest and the parts it lists, so it comes last; it is
    # rewritten only when a part, the parameters or the code it runs changed (the simulation's,
    # and all it imports: the skeleton's tendon routes place its sites, the molds' skin geometry
    # its skin pieces).
    sim_key = hashlib.sha256(canonical_json({"parts": [k for _, k, _, _ in plan], "params": spec.sha256(),
                                             "code": code_digest("rimcad.sim")})
                             .encode()).hexdigest()
    old_sim = previous.get(f"{spec.name}_mjcf") or {}
    sim_files = old_sim.get("files", {})
    if not reusable(old_sim, sim_key, out_dir):
        from rimcad.sim import write_sim

        # The model reads the manifest: written so far for it (a cached model needs none).
        write_text(out_dir / MANIFEST, json.dumps(manifest, indent=2, sort_keys=True) + "\n")
        written = write_sim(out_dir)
        sim_files = {k: str(Path(v).relative_to(out_dir)) for k, v in written.items()}
    artifacts.append({"name": f"{spec.name}_mjcf", "kind": "mjcf", "files": sim_files, "cache_key": sim_key,
                      "sha256": {k: file_sha256(out_dir / rel) for k, rel in sim_files.items()}})
    # The report shows every other artifact, so it comes last (rimcad.reporting.artifact).
    from rimcad.reporting.artifact import build_report

    artifacts.append(build_report(out_dir, skeleton, manifest, previous.get(f"{spec.name}_report")))
    # Files a previous build listed that this one does not are stale: remove them.
    listed = {rel for a in artifacts for rel in a["files"].values()}
    for entry in previous.values():
        for rel in entry.get("files", {}).values():
            # inside_folder: a damaged or hostile manifest names no file outside the output to remove.
            if rel not in listed and inside_folder(rel, up=2) and (out_dir / rel).is_file():
                remove(out_dir / rel)
    write_text(out_dir / MANIFEST, json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    return BuildResult(spec, out_dir, molds_dir, manifest,
                       built=[p.name for p, _, _ in todo], cached=[p.name for p, _, _, r in plan if r],
                       seconds=time.perf_counter() - t0,
                       part_seconds={n: r["seconds"]["total"] for n, r in results.items()},
                       casts_built=[c.name for c in cast_todo], casts_cached=[c.name for c in casts if c.reuse])
