"""Run a tree for one or more episodes on simulation time.

Use ``run_episode`` (or ``run_episodes``) to execute a loaded tree: the runner owns the
clock, seeds every random source from the seed, gives each episode a fresh blackboard, world and
tree, and ticks until the root finishes or the episode's sim-time limit runs out.
"""

from __future__ import annotations

import gc
import random
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import py_trees
from py_trees.common import Status

from handlebt.executive.core.behaviour import FailureReason
from handlebt.executive.core.builder import build_tree
from handlebt.executive.core.context import BlackboardView, EpisodeContext, EpisodeRecord, SimClock
from handlebt.executive.core.faults import fault_rng
from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.registry import Registry
from handlebt.executive.core.tree_loader import TreeSpec
from handlebt.executive.core.world import (
    Embodied,
    FaultInjectable,
    HasGroundTruth,
    Refereed,
    Report,
    Sensing,
    WorldFactory,
)

DEFAULT_MAX_SIM_TIME = 120.0


@dataclass
class EpisodeResult:
    """The outcome of one episode, as printed by ``handlebt run --json``.

    ``status`` is the root's (``SUCCESS`` or ``FAILURE``), ``failure`` the typed reason when it failed,
    ``events`` each typed failure on the way (``node: reason: message``), recovered or not;
    ``attempts`` how many attempts the skills began; ``time_in`` the sim time (s) each category of node was
    the one running (``perception``: looking; ``base``: turning and stepping; ``navigation``: driving to a
    handle; ``grasping`` and ``articulation``: opening). ``report`` is the world's own account (for the
    simulator, its referee's ground truth: what was grasped and opened, and every attempt scored); its fields
    are merged into the JSON.
    """

    seed: int
    status: str
    attempts: int
    ticks: int
    sim_time: float
    wall_time: float
    failure: dict[str, Any] | None = None
    events: list[str] = field(default_factory=list)
    report: Report | None = None
    time_in: dict[str, float] = field(default_factory=dict)

    @property
    def succeeded(self) -> bool:
        return self.status == "SUCCESS"

    def to_json(self) -> dict[str, Any]:
        data = {"seed": self.seed, "status": self.status, "attempts": self.attempts, "ticks": self.ticks,
                "sim_time": self.sim_time, "wall_time": self.wall_time, "failure": self.failure,
                "events": list(self.events), "time": {k: round(v, 3) for k, v in sorted(self.time_in.items())}}
        if self.report is not None:
            data.update(self.report.to_json())
        return data

    def summary(self) -> str:
        """One line for a person: seed, status, what the world reports, attempts, time, and why it failed."""
        reason = f"  reason={self.failure.get('reason')} at {self.failure.get('node')!r}" if self.failure else ""
        report = f"{self.report.summary()}  " if self.report is not None else ""
        return (f"seed={self.seed}: {self.status}  {report}attempts={self.attempts}  ticks={self.ticks} "
                f"sim={self.sim_time:.2f}s wall={self.wall_time:.2f}s{reason}")


def seed_everything(seed: int) -> np.random.Generator:
    """Seed Python's, NumPy's and (when loaded) torch's global generators; return the episode's RNG."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    if "torch" in sys.modules:
        sys.modules["torch"].manual_seed(seed)
    return np.random.default_rng(seed)


def scene_for(written: dict[str, Any], override: dict[str, Any] | None) -> dict[str, Any]:
    """The scene an episode runs on: the tree's ``scene:`` block with ``override`` on top. An override that
    names another preset than the block does replaces the block (its parameters were the other scene's)."""
    override = override or {}
    if "preset" in written and override.get("preset", written["preset"]) != written["preset"]:
        return dict(override)
    return {**written, **override}


def run_episode(
    tree: TreeSpec,
    seed: int,
    world_factory: WorldFactory,
    *,
    scene_override: dict[str, Any] | None = None,
    max_sim_time: float = DEFAULT_MAX_SIM_TIME,
    observers: tuple[Observer, ...] = (),
    episode: int = 0,
    faults: dict[str, Any] | None = None,
    registry: Registry | None = None,
) -> EpisodeResult:
    """Build a world and the tree, tick to the end, return the episode's result.

    ``faults`` (see ``handlebt.executive.core.faults``) replace the tree's own ``faults:`` when given;
    the tree's ``sensors:`` block goes to a world that senses (``Sensing``);
    ``registry`` (default: every registered node type) builds the tree.
    """
    wall_start = time.perf_counter()
    BlackboardView.clear()
    rng = seed_everything(seed)
    faults = dict(tree.faults if faults is None else faults)
    scene = scene_for(tree.scene, scene_override)
    if faults.get("slippery") is not None:
        scene["handle_friction"] = faults["slippery"]
    world = world_factory(scene, seed)
    try:
        referee = world if isinstance(world, Refereed) else None
        faults_rng = fault_rng(seed)
        if isinstance(world, Sensing):
            world.use_sensors(dict(tree.sensors))
        if isinstance(world, FaultInjectable):
            world.inject_faults(faults, faults_rng)
        ctx = EpisodeContext(world.robot_interface() if isinstance(world, Embodied) else None,
                             SimClock(world.control_dt), rng, BlackboardView(), tree.path.parent, seed,
                             record=EpisodeRecord(), faults=faults, fault_rng=faults_rng,
                             ground_truth=world.ground_truth() if isinstance(world, HasGroundTruth) else None)
        for key, value in tree.blackboard.items():
            ctx.blackboard.set(key, value)
        behaviour_tree = py_trees.trees.BehaviourTree(build_tree(tree.root, ctx, registry))
        root = behaviour_tree.root
        info = TickInfo(behaviour_tree, ctx, episode, world)
        refereed = 0
        time_in: dict[str, float] = {}
        while True:
            for _ in root.tick():  # BehaviourTree.tick less its walk over every node for visitors: none here
                pass
            if referee is not None:  # attempts the skills began this tick, scored from now on
                for attempt in ctx.record.attempts[refereed:]:
                    referee.attempt_started(attempt)
                refereed = len(ctx.record.attempts)
            for observer in observers:
                observer.tick(info)
            if root.status in (Status.SUCCESS, Status.FAILURE):
                break
            if ctx.clock.now >= max_sim_time:
                root.stop(Status.INVALID)
                ctx.blackboard.set("failure", {"reason": str(FailureReason.EPISODE_TIMEOUT), "node": root.name,
                                               "message": f"still running after {max_sim_time:g} s of sim time"})
                break
            running = getattr(root.tip(), "node_category", None)
            if running is not None:
                time_in[running] = time_in.get(running, 0.0) + world.control_dt
            world.step()
            ctx.clock.advance()
        status = "SUCCESS" if root.status == Status.SUCCESS else "FAILURE"
        result = EpisodeResult(
            seed=seed,
            status=status,
            attempts=len(ctx.record.attempts),
            ticks=ctx.clock.ticks + 1,
            sim_time=round(ctx.clock.now, 6),
            wall_time=round(time.perf_counter() - wall_start, 4),
            failure=None if status == "SUCCESS" else ctx.blackboard.get("failure", ctx.record.false_condition),
            events=ctx.record.events,
            report=referee.report() if referee is not None else None,
            time_in=time_in,
        )
        for observer in observers:
            observer.episode_end(result)
        return result
    finally:
        world.close()
        BlackboardView.clear()
        _freeze_long_lived_objects()


_long_lived_frozen = False


def _freeze_long_lived_objects() -> None:
    """Once per process, after its first episode: collect that episode's garbage, then move every object
    still alive (modules, the detector's networks, the physics stage, caches) out of the cyclic garbage
    collector's sight. Without this, each full collection walks those ~200 000 objects: a 0.1-0.2 s pause
    inside the control loop about once in ten drawer episodes. Objects made later are collected as ever."""
    global _long_lived_frozen
    if not _long_lived_frozen:
        _long_lived_frozen = True
        gc.collect()
        gc.freeze()


def episode_seeds(seed: int, episodes: int) -> list[int]:
    """The seed of each episode of a run: ``seed``, ``seed + 1``, …"""
    return [seed + i for i in range(episodes)]


def run_episodes(tree: TreeSpec, seed: int, episodes: int, world_factory: WorldFactory,
                 **kwargs: Any) -> Iterator[EpisodeResult]:
    """The episodes of a run, one after the other (seeds ``seed`` … ``seed + episodes - 1``)."""
    for index, episode_seed in enumerate(episode_seeds(seed, episodes)):
        yield run_episode(tree, episode_seed, world_factory, episode=index, **kwargs)
