"""Run many episodes of a tree, in one process or a pool, and append each to the experience store.

Use :func:`collect` (``handlebt collect`` does). Workers (processes, or Ray tasks) only run episodes;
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
from typing import Any

from executive.core.diagnostics import InputError
from executive.core.runner import DEFAULT_MAX_SIM_TIME, EpisodeResult, run_episode
from executive.core.tree_loader import TreeSpec
from executive.observers.progress import Progress
from executive.simulation import simulated_world


def _episode(job: tuple[TreeSpec, int, dict[str, Any] | None, float, dict[str, Any] | None]) -> EpisodeResult:
    tree, seed, scene_override, max_sim_time, faults = job
    return run_episode(tree, seed, simulated_world, scene_override=scene_override, max_sim_time=max_sim_time,
                       faults=faults)


def start_worker() -> None:
    """A worker process's set-up (any pool running episodes for this process): the parent handles signals,
    torch keeps to one core."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what an interrupt means
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    os.environ["OMP_NUM_THREADS"] = "1"  # one core per worker: the CNN's torch must not spread over all


def run_many(tree: TreeSpec, seeds: list[int], workers: int = 1, scene_override: dict[str, Any] | None = None,
             max_sim_time: float = DEFAULT_MAX_SIM_TIME, faults: dict[str, Any] | None = None,
             ray_address: str | None = None) -> Iterator[EpisodeResult]:
    """Episodes for ``seeds``: in order with one worker, as they finish with several or on Ray.

    ``ray_address`` runs each episode as a Ray task: ``"local"`` starts a Ray instance on this machine
    (``workers`` CPUs), anything else is the address of a running cluster (``"auto"``, ``"ray://host:10001"``).
    """
    jobs = [(tree, seed, scene_override, max_sim_time, faults) for seed in seeds]
    if ray_address is not None:
        yield from _on_ray(jobs, ray_address, workers)
        return
    if workers <= 1 or len(jobs) <= 1:
        for job in jobs:
            yield _episode(job)
        return
    pool, finished = _pool(workers), False
    try:
        yield from pool.imap_unordered(_episode, jobs)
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


def _on_ray(jobs: list[tuple], address: str, workers: int) -> Iterator[EpisodeResult]:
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
        task = ray.remote(_episode)
        pending = [task.remote(job) for job in jobs]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield ray.get(done[0])
    finally:
        for ref in pending:  # interrupted: nothing keeps running for nobody
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


def collect(tree: TreeSpec, seeds: list[int], store: Any, workers: int = 1,
            scene_override: dict[str, Any] | None = None, max_sim_time: float = DEFAULT_MAX_SIM_TIME,
            batch: str | None = None, progress: bool = True,
            on_result: Callable[[EpisodeResult], None] | None = None,
            faults: dict[str, Any] | None = None, ray_address: str | None = None) -> tuple[str, list[EpisodeResult]]:
    """Run the episodes and store each; return the batch id and the results (in the order they finished)."""
    batch = batch or f"{tree.name}-{uuid.uuid4().hex[:10]}"
    bar = Progress(len(seeds), f"collect {batch}") if progress else None
    results = []
    try:
        for result in run_many(tree, seeds, workers, scene_override, max_sim_time, faults, ray_address):
            store.add(result, tree, batch)
            results.append(result)
            if bar:
                bar.advance(result.succeeded)
            if on_result:
                on_result(result)
    finally:
        if bar:
            bar.close()
    return batch, results
