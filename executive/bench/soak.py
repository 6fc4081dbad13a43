"""``handlebt bench soak``: a thousand episodes in one process, watching what the process holds.

Use it before leaving a robot (or a collection) running all day: it runs the episodes one after the other in
one process, on the world the process reuses between episodes, and every ``every`` episodes reads the
process's resident memory (as it is, and settled: garbage collected, the allocator's free pages given back),
its open file descriptors and its threads (from ``/proc``: Linux). What a run
must keep (its episodes' results, a learner's attempts) grows by kilobytes; anything growing by megabytes, or
a file or thread per episode, is a leak. ``record``, ``groot`` and ``learn`` soak with the recorder, the
Groot2 publisher or the lifelong learner on, each writing under ``out``.
"""

from __future__ import annotations

import contextlib
import ctypes
import gc
import os
import sys
import tempfile
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.shipped import SHIPPED_TREES

TREE = SHIPPED_TREES / "open_drawer.yaml"
EVERY = 100
UNPACED = 1e5
"""The pace of a soak with Groot2 on: as fast as it runs (``run`` paces to real time while Groot2 watches)."""


@dataclass(frozen=True)
class ProcessSample:
    """What the process held after ``episodes`` episodes."""

    episodes: int
    rss_mb: float  # resident memory, as it is
    settled_rss_mb: float  # resident memory once garbage is collected and the allocator gives back its free pages
    open_files: int  # file descriptors: files, sockets, pipes
    threads: int  # the operating system's threads (rerun's and ZeroMQ's native ones too, not only Python's)


def _resident_mb(proc: Path) -> float:
    return round(int((proc / "statm").read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20, 1)


def _release_free_memory() -> None:
    """Collect Python's garbage and hand the C allocator's free pages back to the system (glibc's
    ``malloc_trim``; elsewhere, the collection alone): what resident memory is left is held, not slack."""
    gc.collect()
    with contextlib.suppress(OSError, AttributeError):  # not glibc: the collection alone
        ctypes.CDLL("libc.so.6").malloc_trim(0)


def sample_process(episodes: int) -> ProcessSample:
    """Read this process's resident memory (as it is, then settled), open descriptors and threads from
    ``/proc``. Resident memory as it is counts what the allocators keep free for later; a leak shows in the
    settled figure, slack does not."""
    proc = Path("/proc/self")
    if not (proc / "statm").exists():
        raise InputError.at("bench soak", f"reads the process's memory, files and threads from /proc, which "
                                          f"{sys.platform} does not have; run it on Linux", line=0)
    resident = _resident_mb(proc)
    _release_free_memory()
    descriptors = len(os.listdir(proc / "fd")) - 1  # listing the folder opens one itself
    return ProcessSample(episodes, resident, _resident_mb(proc), descriptors, len(os.listdir(proc / "task")))


def bench_soak(episodes: int = 1000, seed: int = 0, *, every: int = EVERY, tree_path: Path = TREE,
               record: bool = False, groot: int | None = None, learn: bool = False, out: Path | None = None,
               progress: Callable[[ProcessSample, int], None] | None = None) -> dict[str, Any]:
    """Run ``episodes`` episodes of the tree (seeds ``seed``, ...) in this process and sample it before the first
    and after every ``every`` episodes (and the last). ``record`` writes one rerun recording of them all,
    ``groot`` serves Groot2 on that port, ``learn`` refits a lifelong model after every episode; the files go
    under ``out`` (a temporary folder, removed, when None). ``progress`` is told each sample and the successes
    so far."""
    from handlebt.executive.results import wilson
    from handlebt.executive.running import EpisodeDone, run

    samples = [sample_process(0)]
    successes = 0

    def watch(done: EpisodeDone) -> None:
        nonlocal successes
        successes += done.result.succeeded
        count = done.index + 1
        if count % every == 0 or count == done.total:
            samples.append(sample_process(count))
            if progress is not None:
                progress(samples[-1], successes)

    with tempfile.TemporaryDirectory(prefix="handlebt-soak-") as scratch:
        folder = Path(out) if out is not None else Path(scratch)
        folder.mkdir(parents=True, exist_ok=True)
        report = run(tree_path, episodes=episodes, seed=seed, on_episode=watch,
                     record=folder / "soak.rrd" if record else None, groot=groot,
                     pace=UNPACED if groot is not None else None,
                     learn=folder / "soak.sqlite" if learn else None)
        recording_mb = round(sum(part.stat().st_size for part in report.recording_parts) / 1e6, 1) if record else None
    after_first = next(s for s in samples if s.episodes >= min(every, episodes))
    last = samples[-1]
    low, high = wilson(report.succeeded, len(report.episodes))
    return {"tree": report.tree, "episodes": len(report.episodes), "first_seed": seed, "every": every,
            "record": record, "groot": groot is not None, "learn": learn,
            "samples": [asdict(s) for s in samples],
            "success_rate": round(report.success_rate, 4), "success_interval": [round(low, 4), round(high, 4)],
            "rss_growth_mb": round(last.rss_mb - after_first.rss_mb, 1),
            "settled_growth_mb": round(last.settled_rss_mb - after_first.settled_rss_mb, 1),
            "open_files_growth": last.open_files - after_first.open_files,
            "threads_growth": last.threads - after_first.threads,
            "recording_mb": recording_mb, "recording_parts": len(report.recording_parts) if record else None,
            "out": str(out) if out is not None else None}


def format_soak(figures: dict[str, Any]) -> str:
    on = [name for name in ("record", "groot", "learn") if figures[name]] or ["nothing"]
    lines = [f"{figures['tree']}: {figures['episodes']} episodes in one process (seeds {figures['first_seed']}…), "
             f"{', '.join(on)} on",
             f"{'episodes':>8} {'RSS MB':>8} {'settled':>8} {'files':>6} {'threads':>8}"]
    lines += [f"{s['episodes']:>8} {s['rss_mb']:>8.1f} {s['settled_rss_mb']:>8.1f} {s['open_files']:>6} "
              f"{s['threads']:>8}" for s in figures["samples"]]
    low, high = figures["success_interval"]
    lines.append(f"after the first {figures['every']}: memory {figures['rss_growth_mb']:+.1f} MB (settled "
                 f"{figures['settled_growth_mb']:+.1f} MB), files "
                 f"{figures['open_files_growth']:+d}, threads {figures['threads_growth']:+d}; success "
                 f"{figures['success_rate']:.1%} [{low:.1%}, {high:.1%}]")
    return "\n".join(lines)
