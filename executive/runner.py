"""Run a tree for one or more episodes on simulation time.

Use :func:`run_episode` (or :func:`run_episodes`) to execute a loaded tree: the runner owns the
clock, seeds every random source from the seed, gives each episode a fresh blackboard, world and
tree, and ticks until the root finishes or the episode's sim-time limit runs out.
"""

from __future__ import annotations

import random
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import py_trees
from py_trees.common import Status

from executive.builder import build_tree
from executive.context import BlackboardView, EpisodeContext, SimClock
from executive.faults import fault_rng
from executive.tree_loader import TreeSpec
from executive.world import World, WorldFactory, simulated_world

DEFAULT_MAX_SIM_TIME = 120.0


@dataclass
class EpisodeResult:
    """The outcome of one episode, as printed by ``handlebt run --json``.

    ``opened`` is how far the most-opened drawer (metres) or door (radians) is open, ``articulation``
    and ``kind`` say which; ``grasped`` is ground truth (both fingers held a handle at some point).
    ``grasps`` lists every attempt: its position in the handle frame and its outcome (``fail``,
    ``grasp``, ``grasp+pull``); ``outcome`` is the best of them. ``events`` lists each typed failure
    on the way (``node: reason: message``), recovered or not; ``scene`` every scene parameter the
    episode ran with (the drawn ones included).
    """

    seed: int
    status: str
    grasped: bool
    opened: float
    attempts: int
    ticks: int
    sim_time: float
    wall_time: float
    failure: dict[str, Any] | None = None
    grasps: list[dict[str, Any]] = field(default_factory=list)
    outcome: str = "fail"
    articulation: str | None = None
    kind: str | None = None
    openings: dict[str, float] = field(default_factory=dict)
    events: list[str] = field(default_factory=list)
    scene: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class TickInfo:
    """Handed to tick observers (the recorder) after every tick.

    An observer may also have ``episode_end(result)``, called with the episode's result.
    """

    tree: py_trees.trees.BehaviourTree
    ctx: EpisodeContext
    episode: int


TickObserver = Callable[[TickInfo], None]


def seed_everything(seed: int) -> np.random.Generator:
    """Seed Python's, NumPy's and (when loaded) torch's global generators; return the episode's RNG."""
    random.seed(seed)
    np.random.seed(seed % 2**32)
    if "torch" in sys.modules:
        sys.modules["torch"].manual_seed(seed)
    return np.random.default_rng(seed)


def run_episode(
    tree: TreeSpec,
    seed: int,
    world_factory: WorldFactory = simulated_world,
    *,
    scene_override: dict[str, Any] | None = None,
    max_sim_time: float = DEFAULT_MAX_SIM_TIME,
    observers: tuple[TickObserver, ...] = (),
    episode: int = 0,
    faults: dict[str, Any] | None = None,
) -> EpisodeResult:
    """Build a world and the tree, tick to the end, return the episode's result.

    ``faults`` (see :mod:`executive.faults`) replace the tree's own ``faults:`` when given.
    """
    wall_start = time.perf_counter()
    BlackboardView.clear()
    rng = seed_everything(seed)
    faults = dict(tree.faults if faults is None else faults)
    scene = {**tree.scene, **(scene_override or {})}
    if faults.get("slippery") is not None:
        scene["handle_friction"] = faults["slippery"]
    world: World = world_factory(scene, seed)
    try:
        ctx = EpisodeContext(world, SimClock(world.control_dt), rng, BlackboardView(), tree.path.parent, seed,
                             faults=faults, fault_rng=fault_rng(seed))
        inject = getattr(world, "inject_faults", None)
        if inject is not None:
            inject(ik_failure=faults.get("ik_failure", 0.0), stall=faults.get("stall", 0.0),
                   stall_time=faults.get("stall_time", 1.0), rng=ctx.fault_rng)
        for key, value in tree.blackboard.items():
            ctx.blackboard.set(key, value)
        behaviour_tree = py_trees.trees.BehaviourTree(build_tree(tree.root, ctx))
        root = behaviour_tree.root
        info = TickInfo(behaviour_tree, ctx, episode)
        while True:
            behaviour_tree.tick()
            for observer in observers:
                observer(info)
            if root.status in (Status.SUCCESS, Status.FAILURE):
                break
            if ctx.clock.now >= max_sim_time:
                root.stop(Status.INVALID)
                ctx.blackboard.set("failure", {"reason": "episode_timeout", "node": root.name,
                                               "message": f"still running after {max_sim_time:g} s of sim time"})
                break
            world.step()
            ctx.clock.advance()
        ctx.record.settle_attempt()
        facts = world.outcome()
        status = "SUCCESS" if root.status == Status.SUCCESS else "FAILURE"
        failure = None if status == "SUCCESS" else ctx.blackboard.get("failure", None)
        result = EpisodeResult(
            seed=seed,
            status=status,
            grasped=bool(facts.get("grasped", False)),
            opened=float(facts.get("opened", 0.0)),
            attempts=ctx.record.attempts,
            ticks=ctx.clock.ticks + 1,
            sim_time=round(ctx.clock.now, 6),
            wall_time=round(time.perf_counter() - wall_start, 4),
            failure=failure,
            grasps=ctx.record.grasps,
            outcome=ctx.record.best_outcome(),
            articulation=facts.get("articulation"),
            kind=facts.get("kind"),
            openings={name: round(float(v), 6) for name, v in facts.get("openings", {}).items()},
            events=ctx.record.events,
            scene=facts.get("scene", scene),
        )
        for observer in observers:
            end = getattr(observer, "episode_end", None)
            if end is not None:
                end(result)
        return result
    finally:
        world.close()
        BlackboardView.clear()


def episode_seeds(seed: int, episodes: int) -> list[int]:
    """The seed of each episode of a run: ``seed``, ``seed + 1``, …"""
    return [seed + i for i in range(episodes)]


def run_episodes(tree: TreeSpec, seed: int, episodes: int, **kwargs: Any) -> Iterator[EpisodeResult]:
    for index, episode_seed in enumerate(episode_seeds(seed, episodes)):
        yield run_episode(tree, episode_seed, episode=index, **kwargs)
