"""``handlebt bench speed``: where a tree episode's time goes, beside a scripted rollout of the same task.

On the same randomised drawer scenes and seeds: the median wall time of an ``open_drawer`` episode
(world set-up, perception and the learned grasp model included), of a scripted grasp-and-pull of the
same handle (no tree, no perception: it grasps the true handle), their ratio, the world's set-up time,
and the share of the tree episodes' time spent stepping physics, all after one untimed episode and
rollout (the process's one-off loading). Use it before and after work on speed, on the same machine.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

from executive.bench.scripted import scripted_open
from executive.core.runner import run_episode
from executive.core.tree_loader import load_tree
from executive.shipped import SHIPPED_TREES
from sim.world import SimWorld, build_world

TREE = SHIPPED_TREES / "open_drawer.yaml"


class _TimedWorlds:
    """A world factory that times building each world and stepping its physics."""

    def __init__(self) -> None:
        self.build_s: list[float] = []
        self.physics_s = 0.0

    def __call__(self, scene: dict[str, Any], seed: int) -> SimWorld:
        start = time.perf_counter()
        world = build_world(scene, seed)
        self.build_s.append(time.perf_counter() - start)
        step = world.step

        def timed_step() -> None:
            begun = time.perf_counter()
            step()
            self.physics_s += time.perf_counter() - begun

        world.step = timed_step  # the runner calls world.step(): time it, change nothing else
        return world


def _warm_up(tree: Any, seed: int) -> None:
    """One untimed episode and rollout first: a process's first episode also loads the detector's networks
    and the grasp model and lays the stage (seconds, once), which would swamp the physics share."""
    run_episode(tree, seed, build_world)
    world = build_world(tree.scene, seed)
    try:
        scripted_open(world)
    finally:
        world.close()


def bench_speed(episodes: int = 10, seed: int = 0) -> dict[str, Any]:
    """Run both on ``episodes`` seeds; the figures ``handlebt bench speed --json`` prints."""
    tree = load_tree(TREE)
    _warm_up(tree, seed)
    worlds = _TimedWorlds()
    tree_s, scripted_s = [], []
    for episode_seed in range(seed, seed + episodes):
        start = time.perf_counter()
        run_episode(tree, episode_seed, worlds)
        tree_s.append(time.perf_counter() - start)
        start = time.perf_counter()
        world = build_world(tree.scene, episode_seed)
        try:
            scripted_open(world)
        finally:
            world.close()
        scripted_s.append(time.perf_counter() - start)
    tree_median, scripted_median = statistics.median(tree_s), statistics.median(scripted_s)
    return {"episodes": episodes, "tree_episode_s": round(tree_median, 3),
            "scripted_episode_s": round(scripted_median, 3), "ratio": round(tree_median / scripted_median, 3),
            "world_build_s": round(statistics.median(worlds.build_s), 3),
            "physics_share": round(worlds.physics_s / sum(tree_s), 3)}
