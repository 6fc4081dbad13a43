"""``handlebt bench recording``: what recording costs a run, measured in the same run.

Runs the same episodes without and with a recorder, alternately, ``repeats`` times. It reports the
time the recorder itself takes on the run's thread as a share of the rest of the run (robust to a
noisy machine: both are measured in one run), and the plain ratio of the best wall times with and
without (which also counts rerun's background threads).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.runner import EpisodeResult, run_episodes
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.observers.recorder import Recorder
from handlebt.executive.shipped import SHIPPED_TREES
from handlebt.executive.simulation import simulated_world

TREE = SHIPPED_TREES / "open_drawer.yaml"


class _Timed(Observer):
    """Wraps a recorder and adds up the time spent in it."""

    def __init__(self, recorder: Recorder):
        self.recorder, self.seconds = recorder, 0.0

    def tick(self, info: TickInfo) -> None:
        start = time.perf_counter()
        self.recorder.tick(info)
        self.seconds += time.perf_counter() - start

    def episode_end(self, result: EpisodeResult) -> None:
        start = time.perf_counter()
        self.recorder.episode_end(result)
        self.seconds += time.perf_counter() - start


def bench_recording(episodes: int = 3, seed: int = 0, repeats: int = 5, tree_path: Path = TREE) -> dict[str, Any]:
    tree = load_tree(tree_path)
    plain, recorded, shares, size = [], [], [], 0
    with tempfile.TemporaryDirectory() as scratch:
        for repeat in range(repeats):
            start = time.perf_counter()
            list(run_episodes(tree, seed, episodes, simulated_world))
            plain.append(time.perf_counter() - start)
            path = Path(scratch) / f"run-{repeat}.rrd"
            start = time.perf_counter()
            timed = _Timed(Recorder(path))
            list(run_episodes(tree, seed, episodes, simulated_world, observers=(timed,)))
            close = time.perf_counter()
            timed.recorder.close()
            timed.seconds += time.perf_counter() - close
            total = time.perf_counter() - start
            recorded.append(total)
            shares.append(timed.seconds / (total - timed.seconds))
            size = path.stat().st_size
    shares.sort()
    return {"tree": tree.name, "episodes": episodes, "repeats": repeats,
            "recorder_share": round(shares[len(shares) // 2], 4),  # the median run
            "seconds_without": round(min(plain), 3), "seconds_with": round(min(recorded), 3),
            "wall_ratio": round(min(recorded) / min(plain), 3), "recording_mb": round(size / 1e6, 2)}
