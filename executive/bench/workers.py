"""``handlebt bench workers``: how much faster collection runs with a process pool, measured in one run.

Collects the same seeds with 1 and with N workers into two scratch stores, prints both wall times,
their ratio, and whether the two stores hold the same rows (they must: episodes are seeded).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.learning.collect import collect
from handlebt.executive.shipped import SHIPPED_TREES
from handlebt.models.experience import ExperienceStore

TREE = SHIPPED_TREES / "grasp_and_pull.yaml"
COMPARED = ("seed", "outcome", "gx", "gy", "gz", "opened", "attempts", "ticks")


def bench_workers(episodes: int = 24, workers: int = 2, seed: int = 0) -> dict[str, Any]:
    tree = load_tree(TREE)
    seeds = [seed + i for i in range(episodes)]
    timings, rows = {}, {}
    with tempfile.TemporaryDirectory() as scratch:
        for count in (1, workers):
            with ExperienceStore(Path(scratch) / f"workers-{count}.sqlite") as store:
                start = time.perf_counter()
                collect(tree, seeds, store, count, progress=False)
                timings[count] = time.perf_counter() - start
                rows[count] = sorted(tuple(r[k] for k in COMPARED) for r in store.rows())
    return {"episodes": episodes, "workers": workers, "seconds_1": round(timings[1], 2),
            f"seconds_{workers}": round(timings[workers], 2), "speedup": round(timings[1] / timings[workers], 2),
            "same_rows": rows[1] == rows[workers]}
