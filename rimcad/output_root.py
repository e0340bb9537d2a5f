"""Writing into an output root safely: a root this build cannot write is refused before anything
is made, one build of a hand runs at a time (the lock), a failed write is told in one line, and
a build killed while it published is undone before anyone reads its folder."""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
from pathlib import Path

from rimcad.atomic import BACKUP, recover
from rimcad.errors import FILE_CHARS, InputError, OutputError, shorten
from rimcad.folder import MOLDS_DIR, OUT_DIR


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
