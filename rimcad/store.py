"""A content-addressed store of made artifacts, shared by builds: the files an artifact's worker
wrote and what it measured, filed under the artifact's cache key (rimcad.graph).

A build's own output folder is its cache for that hand alone. The store is for many: the
hands of a batch (rimcad.batch), two batches, or the workers of a cluster that all see one
folder. An artifact two hands share (same key: same geometry, mesh settings and code) is made
once and copied to the second.

Layout: ``objects/<k[:2]>/<key>/`` holds the artifact's files by label and ``result.json`` (the
label → sha256 of each file, and the worker's result). An object is written whole into
``partial/`` and renamed into place, the rename being the commit: a worker killed half way
leaves a partial folder, never an object. Making an object holds the key's lock
(``locks/<k[:2]>/<key>``, flock, released by the kernel when its holder dies), so two processes
wanting the same key make it once; a process that finds it locked waits, then reads it.
Objects are read after their hashes are checked: a damaged one is made again.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import uuid
from pathlib import Path

from rimcad.cache import file_sha256

RESULT = "result.json"
_SAFE = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.")


def _plain(value):
    """A worker's figures as JSON: numpy's scalars as Python's."""
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON data: {type(value).__name__}")


def _check_key(key: str) -> None:
    if len(key) != 64 or any(c not in "0123456789abcdef" for c in key):
        raise ValueError(f"not a cache key (64 hex digits): {key!r}")


def _check_label(label: str) -> None:
    if not label or label in (".", "..", RESULT) or any(c not in _SAFE for c in label):
        raise ValueError(f"not a file label (letters, digits, '_', '-', '.'): {label!r}")


class Store:
    def __init__(self, root: str | Path):
        self.root = Path(root)

    def _object(self, key: str) -> Path:
        _check_key(key)
        return self.root / "objects" / key[:2] / key

    def path(self, key: str, label: str) -> Path:
        """Where an object's file lives (to read in place, e.g. the assembly reading parts)."""
        _check_label(label)
        return self._object(key) / label

    def keys(self) -> list[str]:
        objects = self.root / "objects"
        return sorted(p.name for p in objects.glob("*/*") if (p / RESULT).is_file()) if objects.is_dir() else []

    def read(self, key: str) -> dict | None:
        """The object's result, if it is there whole (every file's hash as recorded), else None."""
        folder = self._object(key)
        try:
            record = json.loads((folder / RESULT).read_text(encoding="utf-8"))
            files = record["files"]
            if all(file_sha256(folder / label) == sha for label, sha in files.items()):
                return record
        except (FileNotFoundError, ValueError, KeyError, TypeError, AttributeError):
            pass
        return None

    def fetch(self, key: str, dests: dict[str, Path]) -> dict | None:
        """Copy the object's files to ``dests`` (label → path) and return its result; None (and
        nothing copied) when the object is missing, damaged or lacks one of the labels."""
        record = self.read(key)
        if record is None or set(dests) - set(record["files"]):
            return None
        folder = self._object(key)
        for label, dest in dests.items():
            Path(dest).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(folder / label, dest)
        return record["result"]

    @contextlib.contextmanager
    def lock(self, key: str):
        """The key's lock (blocking): held while its object is made."""
        _check_key(key)
        path = self.root / "locks" / key[:2] / key
        path.parent.mkdir(parents=True, exist_ok=True)
        with open(path, "a+") as handle:
            fcntl.flock(handle, fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(handle, fcntl.LOCK_UN)

    def put(self, key: str, files: dict[str, Path], result: dict) -> None:
        """File ``files`` (label → a file made elsewhere, copied) and ``result`` under ``key``.
        An intact object already there is kept (the same key made the same files)."""
        with self.lock(key):
            if self.read(key) is None:
                self._commit(key, {label: Path(src) for label, src in files.items()}, result, copy=True)

    def make(self, key: str, labels: tuple[str, ...], make) -> tuple[dict, bool]:
        """The object under ``key``, made if it is not there: ``make(paths)`` writes a file at
        each label's path and returns the result. Returns (the object's record, made here)."""
        record = self.read(key)
        if record is not None:
            return record, False
        with self.lock(key):
            record = self.read(key)  # made by whoever held the lock before us
            if record is not None:
                return record, False
            work = self._partial(key)
            try:
                result = make({label: work / label for label in labels})
                record = self._commit(key, {label: work / label for label in labels}, result, copy=False, work=work)
            finally:
                shutil.rmtree(work, ignore_errors=True)
            return record, True

    def _partial(self, key: str) -> Path:
        work = self.root / "partial" / f"{key}.{os.getpid()}.{uuid.uuid4().hex[:8]}"
        work.mkdir(parents=True)
        return work

    def _commit(self, key: str, files: dict[str, Path], result: dict, copy: bool, work: Path | None = None) -> dict:
        """Write the object whole in a partial folder, then rename it into place (under the lock)."""
        for label in files:
            _check_label(label)
        work = work or self._partial(key)
        try:
            if copy:
                for label, src in files.items():
                    shutil.copyfile(src, work / label)
            record = {"key": key, "files": {label: file_sha256(work / label) for label in files}, "result": result}
            with open(work / RESULT, "w", encoding="utf-8") as handle:
                json.dump(record, handle, sort_keys=True, default=_plain)
                handle.flush()
                os.fsync(handle.fileno())
            for label in files:
                with open(work / label, "rb") as handle:
                    os.fsync(handle.fileno())
            final = self._object(key)
            final.parent.mkdir(parents=True, exist_ok=True)
            if final.exists():  # damaged (read() refused it): moved aside, then dropped
                aside = self.root / "partial" / f"{key}.damaged.{uuid.uuid4().hex[:8]}"
                os.replace(final, aside)
                shutil.rmtree(aside, ignore_errors=True)
            os.replace(work, final)
            return record
        finally:
            if work.exists():
                shutil.rmtree(work, ignore_errors=True)

    def verify(self) -> list[str]:
        """Every object checked against its record: the problems found (empty: the store is
        sound). Partial folders left by killed workers are not objects and are not read."""
        problems = []
        objects = self.root / "objects"
        for folder in sorted(objects.glob("*/*")) if objects.is_dir() else []:
            if folder.name[:2] != folder.parent.name or self.read(folder.name) is None:
                problems.append(f"{folder.relative_to(self.root)}: missing, damaged or misfiled")
                continue
            extra = {p.name for p in folder.iterdir()} - set(self.read(folder.name)["files"]) - {RESULT}
            if extra:
                problems.append(f"{folder.relative_to(self.root)}: files no record lists: {sorted(extra)}")
        return problems

    def prune_partial(self) -> int:
        """Remove the partial folders of processes that are gone (a killed worker's); returns
        how many. A live process's partial folder is kept: its key's lock is held."""
        removed = 0
        partial = self.root / "partial"
        for work in sorted(partial.iterdir()) if partial.is_dir() else []:
            key = work.name.split(".")[0]
            try:
                _check_key(key)
            except ValueError:
                continue
            lock = self.root / "locks" / key[:2] / key
            if not lock.exists():
                shutil.rmtree(work, ignore_errors=True)
                removed += 1
                continue
            with open(lock, "a+") as handle:
                try:
                    fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    continue  # being made right now
                try:
                    shutil.rmtree(work, ignore_errors=True)
                    removed += 1
                finally:
                    fcntl.flock(handle, fcntl.LOCK_UN)
        return removed
