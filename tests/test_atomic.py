"""rimcad.atomic's rollback journal on a small folder: what it keeps, undoes, and cleans."""

from __future__ import annotations

import errno
import json
import os

import pytest

from rimcad import atomic
from rimcad.atomic import BACKUP, JOURNAL, journal, recover, remove, replace, write_text
from rimcad.errors import OutputError


def _state(*folders) -> dict[str, bytes]:
    """Every file and folder under ``folders``, with the files' bytes and inode (a restore
    must give back the very file, not a copy)."""
    out = {}
    for folder in folders:
        for p in sorted(folder.rglob("*")):
            key = str(p.relative_to(folder.parent))
            out[key] = (p.read_bytes(), p.stat().st_ino) if p.is_file() else "folder"
    return out


@pytest.fixture
def folders(tmp_path):
    out, molds = tmp_path / "out" / "hand", tmp_path / "molds" / "hand"
    for rel, text in (("a.txt", "old a"), ("sub/b.txt", "old b"), ("stale.txt", "old stale")):
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_text(text)
    molds.mkdir(parents=True)
    (molds / "m.stl").write_text("old mold")
    return out, molds


def _change_everything(out, molds, tmp_path):
    write_text(out / "a.txt", "new a")  # replaced
    write_text(out / "a.txt", "newer a")  # replaced twice: the first backup is the one kept
    write_text(out / "new" / "deep" / "c.txt", "new c")  # created, in new folders
    staged = tmp_path / "staged.stl"
    staged.write_text("new mold")
    replace(staged, out / "../../molds/hand/m.stl")  # a staged file moved over one in the molds root
    remove(out / "stale.txt")  # a stale file removed


@pytest.mark.parametrize("failure", [OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), "manifest.json"),
                                     KeyboardInterrupt()], ids=["full-disk", "ctrl-c"])
def test_a_failure_puts_every_file_back_and_leaves_no_trace(folders, tmp_path, failure):
    out, molds = folders
    before = _state(out, molds)
    with pytest.raises(type(failure)):
        with journal(out, molds):
            _change_everything(out, molds, tmp_path)
            assert (out / BACKUP / JOURNAL).is_file()  # on disk while the change is under way
            raise failure
    assert _state(out, molds) == before  # the same files, inodes too; no backup, no journal, no new folder


def test_success_keeps_the_new_files_and_removes_the_backup(folders, tmp_path):
    out, molds = folders
    with journal(out, molds):
        _change_everything(out, molds, tmp_path)
    assert (out / "a.txt").read_text() == "newer a" and (out / "new/deep/c.txt").read_text() == "new c"
    assert (molds / "m.stl").read_text() == "new mold" and not (out / "stale.txt").exists()
    assert not (out / BACKUP).exists() and not (molds / BACKUP).exists()


def test_an_unchanged_file_is_not_touched(folders):
    out, molds = folders
    inode = (out / "a.txt").stat().st_ino
    with journal(out, molds):
        write_text(out / "a.txt", "old a")
        assert not (out / BACKUP).exists()  # nothing recorded: nothing changed
    assert (out / "a.txt").stat().st_ino == inode


def test_a_killed_build_is_rolled_back_from_its_journal_on_disk(folders, tmp_path, monkeypatch):
    """What a SIGKILL leaves (the journal and the backups, no rollback run) is undone by
    recover, from the file alone; and again harmlessly if recover is itself interrupted."""
    out, molds = folders
    before = _state(out, molds)
    j = atomic.Journal(out, molds)
    monkeypatch.setattr(atomic, "_active", [j])  # as inside journal(), with no exit ever run
    _change_everything(out, molds, tmp_path)
    atomic.atomic_path(out / "sub" / "b.txt").__enter__().write_text("half")  # killed while writing it
    monkeypatch.setattr(atomic, "_active", [])
    assert _state(out, molds) != before and list(out.glob("sub/.b.txt.*.part"))
    entries = json.loads((out / BACKUP / JOURNAL).read_text())["entries"]
    with monkeypatch.context() as m:  # a recover killed half way: its backups and journal still there
        m.setattr(atomic, "_remove_backups", lambda roots: None)
        atomic._undo(out, entries[len(entries) // 2:], [out, molds])
    (out / BACKUP / JOURNAL).write_text(json.dumps({"entries": entries}))
    assert recover(out, molds) is True
    assert _state(out, molds) == before
    assert recover(out, molds) is False  # nothing left to undo


def test_rimcad_check_rolls_a_killed_build_back_before_it_reads_the_folder(folders, tmp_path, monkeypatch, capsys):
    from rimcad.cli import main

    out, molds = folders
    before = _state(out, molds)
    monkeypatch.setattr(atomic, "_active", [atomic.Journal(out, molds)])  # a build killed while publishing
    _change_everything(out, molds, tmp_path)
    monkeypatch.setattr(atomic, "_active", [])
    assert main(["check", str(out)]) == 2  # this folder holds no build to check...
    assert "no manifest.json" in capsys.readouterr().err
    assert _state(out, molds) == before  # ...but what the killed build changed was undone first


def test_a_journal_naming_a_file_outside_the_folders_is_refused_untouched(folders, tmp_path):
    out, molds = folders
    victim = tmp_path / "victim.txt"
    victim.write_text("not the build's")
    (out / BACKUP).mkdir()
    (out / BACKUP / JOURNAL).write_text(json.dumps({"entries": [{"path": "../../victim.txt"}]}))
    with pytest.raises(OutputError, match="not a file of this build"):
        recover(out, molds)
    assert victim.read_text() == "not the build's"


def test_a_rollback_on_a_full_disk_needs_no_space(tmp_path):
    """On a real file system with no byte free (a 1 MB tmpfs, where this test may mount one),
    the write that finds the disk full fails and every change before it is undone."""
    import subprocess

    disk = tmp_path / "disk"
    disk.mkdir()
    mount = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(disk)], capture_output=True, text=True)
    if mount.returncode:
        pytest.skip(f"needs a mount (root): {mount.stderr.strip()[:120]}; the simulated failures above ran")
    try:
        out, molds = disk / "out" / "hand", disk / "molds" / "hand"
        for folder in (out / "sub", molds):
            folder.mkdir(parents=True)
        (out / "a.txt").write_text("old a")
        (out / "stale.txt").write_text("old stale")
        (out / "sub" / "b.txt").write_text("old b")
        (molds / "m.stl").write_text("old mold")
        before = _state(out, molds)
        with pytest.raises(OSError) as full:
            with journal(out, molds):
                _change_everything(out, molds, disk)
                with open(disk / "filler", "wb") as f:  # outside the output: the rest of the disk
                    with pytest.raises(OSError):
                        while True:
                            f.write(b"\0" * 65536)
                            f.flush()
                write_text(out / "sub" / "b.txt", "new b" * 1000)
        assert full.value.errno == errno.ENOSPC
        assert _state(out, molds) == before
    finally:
        subprocess.run(["umount", str(disk)], check=True)
