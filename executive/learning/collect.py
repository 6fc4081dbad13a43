"""Run many episodes of a tree, in one process or a pool, and append each to the experience store.

Use ``collect`` (``handlebt collect`` does), or ``collect_batches`` for several batches in one
pass of the workers (none waits for another's last episode). Workers (processes, or Ray tasks) only run episodes;
the calling process writes every finished episode to the store as it arrives, in its own transaction,
so an interrupted collection keeps every episode that finished. Episodes are independent and seeded,
so any number of workers, or Ray, gives the same set of rows for the same seeds.
"""

from __future__ import annotations

import atexit
import multiprocessing
import os
import signal
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.runner import DEFAULT_MAX_SIM_TIME, EpisodeResult, run_episode
from handlebt.executive.core.tree_loader import TreeSpec
from handlebt.executive.observers.progress import Progress
from handlebt.executive.simulation import DEFAULT_ENGINE, engine_world

Job = tuple[TreeSpec, int, "dict[str, Any] | None", float, "dict[str, Any] | None", str]
"""One episode to run: the tree, its seed, the scene override, the sim-time limit, the faults, the engine."""


def _episode(job: Job) -> EpisodeResult:
    tree, seed, scene_override, max_sim_time, faults, engine = job
    return run_episode(tree, seed, engine_world(engine), scene_override=scene_override, max_sim_time=max_sim_time,
                       faults=faults)


def _numbered_episode(numbered: tuple[int, Job]) -> tuple[int, EpisodeResult]:
    return numbered[0], _episode(numbered[1])


def start_worker() -> None:
    """A worker process's set-up (any pool running episodes for this process): the parent handles signals,
    torch keeps to one core."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what an interrupt means
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    os.environ["OMP_NUM_THREADS"] = "1"  # one core per worker: the CNN's torch must not spread over all


def run_many(tree: TreeSpec, seeds: list[int], workers: int = 1, scene_override: dict[str, Any] | None = None,
             max_sim_time: float = DEFAULT_MAX_SIM_TIME, faults: dict[str, Any] | None = None,
             ray_address: str | None = None, engine: str = DEFAULT_ENGINE) -> Iterator[EpisodeResult]:
    """Episodes for ``seeds``: in order with one worker, as they finish with several or on Ray.

    ``ray_address`` runs each episode as a Ray task: ``"local"`` starts a Ray instance on this machine
    (``workers`` CPUs), anything else is the address of a running cluster (``"auto"``, ``"ray://host:10001"``).
    """
    jobs = [(tree, seed, scene_override, max_sim_time, faults, engine) for seed in seeds]
    for _, result in _run_jobs(jobs, workers, ray_address):
        yield result


def _run_jobs(jobs: list[Job], workers: int, ray_address: str | None) -> Iterator[tuple[int, EpisodeResult]]:
    """Each job's index in ``jobs`` and its episode: in order with one worker, as they finish with several."""
    if ray_address is not None:
        yield from _on_ray(jobs, ray_address, workers)
        return
    if workers <= 1 or len(jobs) <= 1:
        for index, job in enumerate(jobs):
            yield index, _episode(job)
        return
    pool, finished = _pool(workers), False
    try:
        yield from pool.imap_unordered(_numbered_episode, enumerate(jobs))
        finished = True
    finally:
        if not finished:  # interrupted, stopped early or failed: nothing keeps running for nobody
            _discard_pool(workers)


_pools: dict[tuple[int, int], Any] = {}  # (process, workers): the pool this process's next run reuses


def _pool(workers: int) -> Any:
    """A pool of ``workers`` spawned processes, kept for this process's later runs: starting one (Python,
    torch, PyBullet, the robot's meshes, the detector) costs seconds, and bench paper runs dozens of
    batches. A worker's world runs an episode exactly as a new process's would (tests/test_sim_world.py)."""
    key = (os.getpid(), workers)
    if key not in _pools:
        context = multiprocessing.get_context("spawn")  # no PyBullet state is inherited
        _pools[key] = context.Pool(workers, initializer=start_worker)
    return _pools[key]


def _discard_pool(workers: int) -> None:
    pool = _pools.pop((os.getpid(), workers), None)
    if pool is not None:
        pool.terminate()
        pool.join()


@atexit.register
def _close_pools() -> None:
    for key in [key for key in _pools if key[0] == os.getpid()]:
        _discard_pool(key[1])


RAY_RETRIES = 3
"""How many times Ray runs an episode again whose worker died before it finished (an exception inside the
episode is the episode's own result and is not retried: every failure a tree meets is typed)."""


def _on_ray(jobs: list[Job], address: str, workers: int) -> Iterator[tuple[int, EpisodeResult]]:
    """Each episode a Ray task; results come back to this process (which writes the store) as they finish."""
    try:
        import ray
    except ImportError:
        raise InputError.at("--ray", "Ray is not installed: pip install 'handlebt[ray]'", line=0) from None
    started = not ray.is_initialized()
    if started:
        try:
            if address == "local":
                ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)
            else:
                ray.init(address=address, log_to_driver=False)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise InputError.at("--ray", f"cannot reach a Ray cluster at {address!r}: {exc}", line=0) from None
    pending: list[Any] = []
    try:
        # a worker that dies (killed, out of memory, its node lost) has its episode run again elsewhere; the result
        # comes back once, and only this process writes it: none lost, none twice
        task = ray.remote(max_retries=RAY_RETRIES, retry_exceptions=False)(_numbered_episode)
        pending = [task.remote(numbered) for numbered in enumerate(jobs)]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        for ref in pending:  # interrupted: nothing keeps running for nobody
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


@dataclass(frozen=True)
class Batch:
    """Episodes of one tree on some seeds, stored under one batch id (see ``collect_batches``)."""

    tree: TreeSpec
    seeds: list[int]
    name: str
    scene_override: dict[str, Any] | None = None


def collect(tree: TreeSpec, seeds: list[int], store: Any, workers: int = 1,
            scene_override: dict[str, Any] | None = None, max_sim_time: float = DEFAULT_MAX_SIM_TIME,
            batch: str | None = None, progress: bool = True,
            on_result: Callable[[EpisodeResult], None] | None = None,
            faults: dict[str, Any] | None = None, ray_address: str | None = None,
            engine: str = DEFAULT_ENGINE) -> tuple[str, list[EpisodeResult]]:
    """Run the episodes and store each; return the batch id and the results (in the order they finished)."""
    name = batch or f"{tree.name}-{uuid.uuid4().hex[:10]}"
    results = collect_batches([Batch(tree, seeds, name, scene_override)], store, workers, max_sim_time, progress,
                              on_result, faults, ray_address, engine)
    return name, results[name]


def collect_batches(batches: list[Batch], store: Any, workers: int = 1, max_sim_time: float = DEFAULT_MAX_SIM_TIME,
                    progress: bool = True, on_result: Callable[[EpisodeResult], None] | None = None,
                    faults: dict[str, Any] | None = None,
                    ray_address: str | None = None, engine: str = DEFAULT_ENGINE) -> dict[str, list[EpisodeResult]]:
    """Run several batches' episodes in one pass and store each under its batch; each batch's results (in
    the order they finished), by batch id. Use it for batches that do not wait on one another: the workers
    stay busy to the end of all of them, not idle at the end of each."""
    names = [b.name for b in batches]
    if len(set(names)) != len(names):
        raise ValueError(f"batch ids must differ: {names}")
    jobs = [(b.tree, seed, b.scene_override, max_sim_time, faults, engine) for b in batches for seed in b.seeds]
    owners = [b for b in batches for _ in b.seeds]
    label = names[0] if len(names) == 1 else f"{names[0]} and {len(names) - 1} more batches"
    bar = Progress(len(jobs), f"collect {label}") if progress else None
    results: dict[str, list[EpisodeResult]] = {name: [] for name in names}
    try:
        for index, result in _run_jobs(jobs, workers, ray_address):
            owner = owners[index]
            store.add(result, owner.tree, owner.name)
            results[owner.name].append(result)
            if bar:
                bar.advance(result.succeeded)
            if on_result:
                on_result(result)
    finally:
        if bar:
            bar.close()
    return results
