"""Atomic file writes (a temp file in the same folder, then one rename), and the rollback
journal that makes a whole build's output atomic (journal, recover).

An interrupted write leaves either the previous file or the new one, never half of one; an
interrupted build, with its journal, the previous output or the new one, never a mix.
"""

from __future__ import annotations

import contextlib
import errno
import glob
import json
import os
import shutil
import tempfile
from pathlib import Path

from rimcad.errors import OutputError, shorten


TEMP_SUFFIX = ".part"  # atomic_path's temporary file beside its target: .<name>.<random>.part


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(target: str | Path):
    """Yields a temporary path beside ``target``; renames it over ``target`` on success."""
    target = Path(target)
    j = _journal_for(target)
    if j:
        j.make_parents(target)
        j.before_change(target)  # before the temp file: a build killed while writing it undoes it too
    else:
        target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=TEMP_SUFFIX, dir=target.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; outputs are ordinary files
        replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_bytes(target: str | Path, data: bytes) -> None:
    """Write ``data`` to ``target`` atomically; a file that already holds it is not touched."""
    target = Path(target)
    with contextlib.suppress(OSError):
        if target.stat().st_size == len(data) and target.read_bytes() == data:
            return
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)


def write_text(target: str | Path, text: str) -> None:
    write_bytes(target, text.encode("utf-8"))


# -- the rollback journal: one build's whole output published all or nothing ----------------
#
# While a journal is active, every change to a file under its folders goes through it: the
# old file is first kept (a hard link in the folder's BACKUP subfolder: same file system, no
# copy, no extra disk) and a new file is first recorded, in a journal file written atomically
# and fsynced before the change. A failure rolls every change back; a process killed outright
# leaves the journal, which the next build replays (recover) before it does anything else.
# Rolling back only renames the links back and unlinks new files: it needs no free space.

BACKUP = ".previous"
JOURNAL = "journal.json"
_active: list[Journal] = []  # the journal of the build in progress in this process, if any


def _abs(path: str | Path) -> Path:
    """Absolute and without '..' (a mold's path is out/<hand>/../../molds/<hand>/…)."""
    return Path(os.path.abspath(path))


def _within(path: Path, roots: list[Path]) -> Path | None:
    """The root of ``roots`` that holds ``path`` (or is it), None if none does."""
    return next((r for r in roots if path == r or r in path.parents), None)


def _fsync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class Journal:
    """The changes one build makes under ``roots`` (its out/<hand>/ first, then molds/<hand>/).
    Paths in the journal file are relative to the first root, as the manifest's are."""

    def __init__(self, *roots: str | Path):
        self.roots = [_abs(r) for r in roots]
        self.home = self.roots[0]
        self.file = self.home / BACKUP / JOURNAL
        self.entries: list[dict] = []  # {"path"} a new file or folder, {"path", "backup"} a kept one
        self.seen: set[Path] = set()

    def _root(self, target: Path) -> Path:
        root = _within(target, self.roots)
        if root is None:
            raise ValueError(f"{target} is outside the journal's folders {self.roots}")
        return root

    def _record(self, entry: dict) -> None:
        self.entries.append(entry)
        folder = self.file.parent
        folder.mkdir(parents=True, exist_ok=True)
        tmp = folder / f".{JOURNAL}.part"
        with open(tmp, "wb") as f:
            f.write(json.dumps({"entries": self.entries}, indent=0).encode())
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.file)
        _fsync_dir(folder)  # the rename, and a backup link made just before it in this folder

    def _rel(self, path: Path) -> str:
        return os.path.relpath(path, self.home)

    def make_parents(self, target: Path) -> None:
        """Create ``target``'s missing folders, each recorded first (a rollback removes them)."""
        target = _abs(target)
        root = self._root(target)
        for folder in [p for p in reversed(target.parents) if p == root or root in p.parents]:
            if folder.exists():
                continue
            if folder not in self.seen:
                self.seen.add(folder)
                self._record({"path": self._rel(folder), "folder": True})
            folder.mkdir(parents=True, exist_ok=True)  # parents: the folders above the root
        target.parent.mkdir(parents=True, exist_ok=True)

    def before_change(self, target: Path, move: bool = False) -> None:
        """Keep ``target`` as it is now (or record that it is new), once per build. ``move``:
        it is about to be removed, so it is moved into the backup instead of linked."""
        target = _abs(target)
        if target in self.seen:
            return  # already kept: what is there now is this build's own
        self.seen.add(target)
        if not target.exists():
            self._record({"path": self._rel(target)})
            return
        backup = self._root(target) / BACKUP / str(len(self.entries))
        backup.parent.mkdir(exist_ok=True)
        linked = False
        if not move:
            try:
                os.link(target, backup)  # before the record: a link never recorded is only removed
                linked = True
            except OSError as exc:
                if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EXDEV):
                    raise
            if linked and backup.parent != self.file.parent:
                _fsync_dir(backup.parent)  # the journal's own folder is synced by _record
        self._record({"path": self._rel(target), "backup": self._rel(backup)})
        if not linked:  # to be removed, or no hard links on this file system (FAT): moved aside
            os.replace(target, backup)

    def rollback(self) -> None:
        _undo(self.home, self.entries, self.roots)

    def commit(self) -> None:
        # Once the journal file is gone, this build's output is the output; then the backups go.
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.file)
        _remove_backups(self.roots)


def _remove_backups(roots) -> None:
    for root in roots:
        shutil.rmtree(Path(root) / BACKUP, ignore_errors=True)


def _undo(home: Path, entries: list[dict], roots) -> None:
    """Undo ``entries`` (a journal's, relative to ``home``) newest first, then remove the
    journal and the backups. Safe to run again after it was itself interrupted."""
    home = _abs(home)
    for entry in reversed(entries):
        target = home / entry["path"]
        if entry.get("folder"):
            with contextlib.suppress(OSError):
                target.rmdir()  # only if empty: anything else in it is not this build's
            continue
        if entry.get("backup"):
            with contextlib.suppress(FileNotFoundError):  # missing: the change never happened
                os.replace(home / entry["backup"], target)
        else:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(target)
        for tmp in target.parent.glob(f".{glob.escape(target.name)}.*{TEMP_SUFFIX}"):
            tmp.unlink(missing_ok=True)  # a write killed before its rename
    with contextlib.suppress(FileNotFoundError):
        os.unlink(home / BACKUP / JOURNAL)
    _remove_backups(roots)


def recover(*roots: str | Path) -> bool:
    """Roll back a build that was killed while it published (its journal is still there);
    True if there was one. The caller holds the build lock. A journal that names a path
    outside ``roots`` is refused, untouched (a damaged or hostile folder)."""
    home = _abs(roots[0])
    path = home / BACKUP / JOURNAL
    try:
        entries = json.loads(path.read_bytes().decode("utf-8"))["entries"]
    except FileNotFoundError:
        _remove_backups(roots)  # a commit killed between removing its journal and its backups
        return False
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise OutputError(f"cannot roll back the interrupted build: {path} is unreadable ({shorten(str(exc), 80)}); "
                          f"remove {BACKUP}/ and build again (the build then remakes what disagrees)")
    resolved = [Path(r).resolve() for r in roots]
    for entry in entries if isinstance(entries, list) else [None]:
        paths = [entry.get("path"), entry.get("backup", "")] if isinstance(entry, dict) else [None]
        if not all(isinstance(p, str) and _within((home / p).resolve(), resolved) is not None for p in paths if p != ""):
            raise OutputError(f"cannot roll back the interrupted build: {path} names "
                              f"{shorten(repr(entry), 80)}, not a file of this build; remove {BACKUP}/ and build "
                              "again (the build then remakes what disagrees)")
    _undo(home, entries, roots)
    return True


@contextlib.contextmanager
def journal(*roots: str | Path):
    """Every change under ``roots`` inside this block is one: all kept, or all undone on any
    exception (then re-raised). Changes go through write_bytes/write_text/replace/remove."""
    if _active:
        raise RuntimeError("a journal is already active")
    recover(*roots)  # the build has done so already, before reading the folder; a no-op then
    j = Journal(*roots)
    _active.append(j)
    try:
        yield j
    except BaseException:
        _active.clear()
        j.rollback()
        raise
    _active.clear()
    j.commit()


def _journal_for(target: Path) -> Journal | None:
    if not _active:
        return None
    j = _active[0]
    return j if _within(_abs(target), j.roots) is not None else None


def replace(src: str | Path, target: str | Path) -> None:
    """os.replace(src, target), creating target's folder, through the active journal."""
    target = Path(target)
    j = _journal_for(target)
    if j:
        j.make_parents(target)
        j.before_change(target)
    else:
        target.parent.mkdir(parents=True, exist_ok=True)
    os.replace(src, target)


def remove(target: str | Path) -> None:
    """Unlink ``target``; with a journal active, moved into its backup instead."""
    target = Path(target)
    j = _journal_for(target)
    if j:
        j.before_change(target, move=True)
    else:
        target.unlink()
