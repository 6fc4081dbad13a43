"""An operator soaks the executive before leaving it running all day: episodes one after another in one process,
its memory, open files and threads read as they go, with the recorder, Groot2 and the learner on."""

from __future__ import annotations

import gc
import json
import threading

from handlebt.executive.bench.soak import sample_process
from handlebt.executive.cli import main


def test_the_sampler_sees_a_file_and_a_thread_the_process_opens(tmp_path):
    before = sample_process(0)
    release = threading.Event()
    worker = threading.Thread(target=release.wait)
    with (tmp_path / "held.txt").open("w"):
        worker.start()
        during = sample_process(0)
        release.set()
        worker.join()
    assert during.open_files == before.open_files + 1
    assert during.threads == before.threads + 1
    assert during.rss_mb > 0


class _Garbage:
    """An object that keeps itself alive through a reference cycle: only the garbage collector frees it."""

    def __init__(self):
        self.itself, self.payload = self, bytearray(200)


def test_the_settled_reading_leaves_out_garbage_the_collector_had_not_reached():
    gc.disable()
    try:
        garbage = [_Garbage() for _ in range(300_000)]  # ~100 MB of small objects, held only by their cycles
        del garbage
        sample = sample_process(0)
    finally:
        gc.enable()
    assert sample.rss_mb - sample.settled_rss_mb > 40  # counted as it was, gone once collected and trimmed


def test_a_small_soak_samples_before_the_first_episode_and_after_every_few(capsys):
    assert main(["bench", "soak", "--episodes", "3", "--every", "2", "--split", "validation", "--json"]) == 0
    captured = capsys.readouterr()
    figures = json.loads(captured.out)
    assert [s["episodes"] for s in figures["samples"]] == [0, 2, 3]  # before, every 2, and the last
    assert all(s["settled_rss_mb"] <= s["rss_mb"] + 1 for s in figures["samples"])
    assert figures["episodes"] == 3 and figures["first_seed"] == 100_000
    assert 0 <= figures["success_interval"][0] <= figures["success_rate"] <= figures["success_interval"][1] <= 1
    assert "soak: 2/3 episodes" in captured.err  # progress as it goes


def test_a_soak_with_the_recorder_groot_and_the_learner_keeps_what_they_wrote_where_asked(tmp_path, capsys):
    out = tmp_path / "soak"
    assert main(["bench", "soak", "--episodes", "2", "--every", "1", "--split", "validation", "--record",
                 "--groot", "17345", "--learn", "--out", str(out), "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["record"] and figures["groot"] and figures["learn"]
    assert (out / "soak.rrd").stat().st_size > 0 and figures["recording_mb"] > 0
    assert (out / "soak.sqlite").exists()
    held = figures["samples"][1:]  # from the first episode on: the recorder's, the publisher's threads and sockets
    assert held[0]["threads"] > figures["samples"][0]["threads"] and held[0]["open_files"] > 0
    assert all((s["threads"], s["open_files"]) == (held[0]["threads"], held[0]["open_files"]) for s in held)


def test_soak_options_belong_to_the_soak(capsys):
    assert main(["bench", "speed", "--record"]) == 2
    assert "--record: applies to bench soak only" in capsys.readouterr().err
