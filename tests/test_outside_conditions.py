"""An operator's robot meets a bad world outside it: a Groot2 client that vanishes, a recording's disk that fills or
cannot be written, a store another process holds. Each gets a clear message; the run goes on or stops cleanly, and
nothing already written is lost."""

from __future__ import annotations

import resource
import signal
import sqlite3
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
import zmq

import handlebt
from handlebt.executive.btcpp.btlog import read_btlog
from handlebt.executive.cli import main
from handlebt.executive.observers.mending import mend_recording
from tests.test_groot_interop import _publisher, free_port_pair, groot_request
from tests.test_recording import rows_by_entity

ROOT = Path(__file__).resolve().parent.parent
OPEN_DRAWER = str(ROOT / "trees" / "open_drawer.yaml")
needs_dev_full = pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (a disk that is full)")


def test_a_groot2_client_that_asks_and_vanishes_leaves_the_publisher_serving_the_next():
    publisher = _publisher(Path(OPEN_DRAWER), port := free_port_pair())
    try:
        context = zmq.Context.instance()
        for _ in range(3):  # each asks for the whole tree and goes before the answer comes
            gone = context.socket(zmq.REQ)
            gone.setsockopt(zmq.LINGER, 0)
            gone.connect(f"tcp://127.0.0.1:{port}")
            gone.send_multipart([struct.pack("<BBI", 2, ord("T"), 7)])
            gone.close()
        garbled = groot_request(port, "S", b"\xff" * 3)  # an odd payload is answered, not fatal
        assert len(garbled[0]) == 22
        tree = groot_request(port, "T")
        assert b"<root" in tree[1] and len(tree[0]) == 22
    finally:
        publisher.close()


def test_a_live_run_outlives_a_groot2_client_killed_while_it_watches(write_tree):
    path = write_tree("""
        name: watched
        scene: {preset: drawer}
        root: {wait: {name: waiting, duration: 10}}
        """)
    port = free_port_pair()
    run = subprocess.Popen([sys.executable, "-m", "handlebt", "run", str(path), "--groot", str(port), "--no-record"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        watcher = subprocess.Popen(["btview", "echo", "--port", str(port)], stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
        time.sleep(2.0)
        watcher.kill()  # mid-stream, no goodbye
        watcher.wait(timeout=10)
        snapshot, deadline = "", time.monotonic() + 60
        while "RUNNING" not in snapshot and time.monotonic() < deadline:  # another client is served
            snapshot = subprocess.run(["btview", "snapshot", "--port", str(port), "--no-color"], capture_output=True,
                                      text=True, timeout=30).stdout
            time.sleep(0.3)
        assert any("waiting" in line and "RUNNING" in line for line in snapshot.splitlines()), snapshot
        out, err = run.communicate(timeout=60)
    finally:
        run.kill()
    assert run.returncode == 0, err
    assert "1/1 episodes succeeded" in out and "Traceback" not in err


@needs_dev_full
def test_a_recording_on_a_full_disk_is_refused_before_anything_runs(tmp_path, capsys):
    (tmp_path / "full.rrd").symlink_to("/dev/full")
    assert main(["run", OPEN_DRAWER, "--record", str(tmp_path / "full.rrd")]) == 2
    assert f"--record: cannot write {tmp_path / 'full.rrd'}: No space left on device" in capsys.readouterr().err
    (tmp_path / "log.btlog").symlink_to("/dev/full")
    assert main(["run", OPEN_DRAWER, "--record", str(tmp_path / "log.rrd")]) == 2
    assert "cannot write the replay log" in capsys.readouterr().err


def test_a_recording_folder_that_cannot_be_made_is_refused(tmp_path, capsys):
    (tmp_path / "a-file").write_text("not a folder")
    assert main(["run", OPEN_DRAWER, "--record", str(tmp_path / "a-file" / "run.rrd")]) == 2
    assert "--record: cannot write" in capsys.readouterr().err


LIMIT = 4_500_000  # bytes: past the robot's meshes, into the first episode's data


def _file_size_limit() -> None:  # a disk that fills: every file this process writes stops at LIMIT
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (LIMIT, LIMIT))


def test_a_disk_that_fills_mid_run_ends_the_recording_not_the_run(tmp_path):
    path = tmp_path / "run.rrd"
    done = subprocess.run([sys.executable, "-m", "handlebt", "run", OPEN_DRAWER, "--episodes", "3", "--record",
                           str(path)], preexec_fn=_file_size_limit, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "3/3 episodes succeeded" in done.stdout and "Traceback" not in done.stderr
    assert f"recording to {path} stopped: rerun could not write all of it" in done.stderr
    assert path.stat().st_size == LIMIT  # what fitted stays; mended, every whole message in it reads back
    rows, _ = rows_by_entity(mend_recording(path).out)  # type: ignore[arg-type]
    assert rows["/tree"] >= 1 and rows["/world/robot/head_camera/shape2"] >= 1  # the tree, the robot, ...
    log = read_btlog(path.with_suffix(".btlog"))  # the replay log, small, is whole: every episode's transitions
    assert len(log.transitions) > 30


def test_the_recorder_stops_before_it_fills_the_disk(tmp_path, monkeypatch, capsys):
    from handlebt.executive.observers import recorder

    monkeypatch.setattr(recorder, "DISK_RESERVE", 2**62)  # no disk has this much left
    report = handlebt.run("open_drawer", episodes=2, record=tmp_path / "run.rrd")
    assert report.success_rate == 1.0
    err = capsys.readouterr().err
    assert err.count("stopped: its disk has") == 1 and "the run goes on" in err
    rows_by_entity(tmp_path / "run.rrd")  # a finished file, not a broken one


def _hold_lock(store: Path) -> subprocess.Popen:
    """Another process that holds the store's write lock until it is killed."""
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sqlite3, sys, time\n"
        f"db = sqlite3.connect({str(store)!r}, isolation_level=None)\n"
        "db.execute('BEGIN EXCLUSIVE')\n"
        "print('locked', flush=True)\n"
        "time.sleep(120)\n")], stdout=subprocess.PIPE, text=True)
    assert holder.stdout is not None and holder.stdout.readline().strip() == "locked"
    return holder


def test_a_store_another_process_holds_stops_the_collection_cleanly_and_keeps_its_rows(tmp_path, monkeypatch,
                                                                                         capsys):
    from handlebt.models import experience

    store = tmp_path / "store.sqlite"
    assert main(["collect", OPEN_DRAWER, "--episodes", "1", "--store", str(store)]) == 0
    monkeypatch.setattr(experience, "LOCK_WAIT", 1.0)
    holder = _hold_lock(store)
    try:
        assert main(["collect", OPEN_DRAWER, "--episodes", "2", "--seed", "5", "--store", str(store),
                     ]) == 2
    finally:
        holder.kill()
        holder.wait()
    err = capsys.readouterr().err
    assert f"cannot add the episode of seed 5 to {store}: it stayed locked by another process for 1 s" in err
    db = sqlite3.connect(store)
    assert db.execute("pragma integrity_check").fetchone() == ("ok",)
    assert db.execute("select count(*) from rollouts").fetchone() == (1,)  # the first collection's row, intact
