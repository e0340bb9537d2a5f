"""The store shared by builds (rimcad.store): objects whole or absent, one maker per key,
damage found and made again, a killed maker's partial files never read."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import time
from pathlib import Path

import pytest

from rimcad.store import RESULT, Store

KEY = "ab" + "0" * 62
OTHER = "cd" + "1" * 62


def _write(paths: dict[str, Path], text: str = "made") -> dict:
    for label, path in paths.items():
        path.write_text(f"{text} {label}")
    return {"volume_mm3": 1.5}


def test_made_once_then_read_back_whole(tmp_path):
    store = Store(tmp_path / "s")
    calls = []
    record, made = store.make(KEY, ("step", "stl"), lambda p: calls.append(1) or _write(p))
    assert made and record["result"] == {"volume_mm3": 1.5}
    record2, made2 = store.make(KEY, ("step", "stl"), lambda p: calls.append(1) or _write(p))
    assert not made2 and record2 == record and len(calls) == 1
    dest = tmp_path / "out" / "x.stl"
    assert store.fetch(KEY, {"stl": dest}) == {"volume_mm3": 1.5}
    assert dest.read_text() == "made stl"
    assert store.fetch(KEY, {"obj": tmp_path / "y"}) is None  # a label it does not hold
    assert store.fetch(OTHER, {"stl": tmp_path / "z"}) is None and not (tmp_path / "z").exists()
    assert store.verify() == [] and store.keys() == [KEY]


def test_a_damaged_object_is_not_read_is_reported_and_is_made_again(tmp_path):
    store = Store(tmp_path / "s")
    store.make(KEY, ("stl",), _write)
    (store.path(KEY, "stl")).write_text("truncat")
    assert store.read(KEY) is None
    assert store.fetch(KEY, {"stl": tmp_path / "d.stl"}) is None
    assert len(store.verify()) == 1
    _, made = store.make(KEY, ("stl",), lambda p: _write(p, "again"))
    assert made and store.path(KEY, "stl").read_text() == "again stl" and store.verify() == []
    (store.root / "objects" / KEY[:2] / KEY / RESULT).write_text("{not json")
    assert store.read(KEY) is None and len(store.verify()) == 1


def test_a_maker_that_fails_leaves_no_object_and_no_partial_folder(tmp_path):
    store = Store(tmp_path / "s")

    def half(paths):
        paths["step"].write_text("half")
        raise RuntimeError("the kernel failed")

    with pytest.raises(RuntimeError):
        store.make(KEY, ("step", "stl"), half)
    assert store.read(KEY) is None and list((store.root / "partial").iterdir()) == []


def _make_slowly(root: str, key: str, log: str) -> None:
    def slow(paths):
        with open(log, "a") as f:
            f.write(f"start {os.getpid()}\n")
        time.sleep(0.5)
        with open(log, "a") as f:
            f.write(f"end {os.getpid()}\n")
        return _write(paths)

    Store(root).make(key, ("stl",), slow)


def test_two_processes_wanting_one_key_make_it_once(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    log = tmp_path / "log"
    procs = [ctx.Process(target=_make_slowly, args=(str(tmp_path / "s"), KEY, str(log))) for _ in range(3)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    lines = log.read_text().splitlines()
    assert [line.split()[0] for line in lines] == ["start", "end"], lines  # one maker; the others waited and read
    assert Store(tmp_path / "s").verify() == []


def _make_and_hang(root: str, key: str, ready: str) -> None:
    def hang(paths):
        paths["stl"].write_text("half written")
        Path(ready).write_text("x")
        time.sleep(600)

    Store(root).make(key, ("stl",), hang)


def test_a_maker_killed_half_way_leaves_only_a_partial_folder_that_is_pruned(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    ready = tmp_path / "ready"
    p = ctx.Process(target=_make_and_hang, args=(str(tmp_path / "s"), KEY, str(ready)))
    p.start()
    for _ in range(600):
        if ready.exists():
            break
        time.sleep(0.05)
    store = Store(tmp_path / "s")
    assert store.prune_partial() == 0  # alive: its lock is held, its folder kept
    os.kill(p.pid, signal.SIGKILL)
    p.join(30)
    assert store.read(KEY) is None and store.verify() == []
    assert len(list((store.root / "partial").iterdir())) == 1
    assert store.prune_partial() == 1 and list((store.root / "partial").iterdir()) == []
    _, made = store.make(KEY, ("stl",), _write)  # the lock went with the process
    assert made


def test_put_files_an_object_and_keeps_an_intact_one(tmp_path):
    store = Store(tmp_path / "s")
    src = tmp_path / "a.step"
    src.write_text("one")
    store.put(KEY, {"step": src}, {"n": 1})
    src.write_text("two")
    store.put(KEY, {"step": src}, {"n": 2})
    assert json.loads((store.root / "objects" / KEY[:2] / KEY / RESULT).read_text())["result"] == {"n": 1}
    with pytest.raises(ValueError):
        store.put("../../etc", {"step": src}, {})
    with pytest.raises(ValueError):
        store.put(OTHER, {"../x": src}, {})
