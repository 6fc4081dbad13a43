"""``handlebt bench speed``: where a tree episode's time goes, beside a scripted rollout of the same task.

On the same randomised drawer scenes and seeds: the median wall time of an ``open_drawer`` episode
(world set-up, perception and the learned grasp model included), of a scripted rollout of the same skills'
motions (``scripted_skills``: no tree, no perception; it grasps the true handle), their ratio, how many of the
scripted rollouts opened their drawer (a rollout that fails early is no baseline), the world's set-up time,
the share of the tree episodes' time spent stepping physics, and where the difference goes (the median
episode's physics for both, and the tree's camera renders), all after one untimed episode and rollout (the
process's one-off loading). Use it before and after work on speed, on the same machine.

Each seed's episode and rollout run in turn ``repeats`` times and each counts its fastest run. A virtual machine's
speed drifts by a third within an hour, and within one run of this bench the two sides' physics (nearly the same steps)
was measured 14 % apart; other work only ever slows a run down, so the fastest of several is the estimate of what
the work itself costs (as ``timeit``'s documentation advises). A seed does the same work every time (checked: the
same ticks and outcome), and ``ratio_per_round`` gives each round's ratio of medians, the spread one run shows.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from typing import Any

from handlebt.executive.bench.scripted import scripted_skills
from handlebt.executive.core.registry import default_registry
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.shipped import SHIPPED_TREES
from handlebt.sim.world import SimWorld, build_world

TREE = SHIPPED_TREES / "open_drawer.yaml"


@dataclass
class _EpisodeTimes:
    """Where one episode's wall time went (s)."""

    wall: float = 0.0
    physics: float = 0.0  # stepping the simulation
    render: float = 0.0  # the head camera's renders (the tree's looks; a scripted rollout has none)


class _TimedWorlds:
    """A world factory that times building each world, stepping its physics and rendering its camera, per
    episode: call ``episode`` before each."""

    def __init__(self) -> None:
        self.build_s: list[float] = []
        self.episodes: list[_EpisodeTimes] = []

    def episode(self) -> _EpisodeTimes:
        self.episodes.append(_EpisodeTimes())
        return self.episodes[-1]

    def __call__(self, scene: dict[str, Any], seed: int) -> SimWorld:
        start = time.perf_counter()
        world = build_world(scene, seed)
        self.build_s.append(time.perf_counter() - start)
        times = self.episodes[-1]
        step, capture = world.step, world.capture

        def timed_step() -> None:
            begun = time.perf_counter()
            step()
            times.physics += time.perf_counter() - begun

        def timed_capture() -> Any:
            begun = time.perf_counter()
            try:
                return capture()
            finally:
                times.render += time.perf_counter() - begun

        world.step, world.capture = timed_step, timed_capture  # type: ignore[method-assign]  # time them, change nothing else
        return world


def _scripted_rollout(world_factory: Any, scene: dict[str, Any], seed: int) -> bool:
    """One scripted rollout; whether it opened the drawer as far as ``verify`` asks of the tree."""
    world = world_factory(scene, seed)
    try:
        result = scripted_skills(world)
    finally:
        world.close()
    return not result.failed_at and result.opened >= default_registry()["verify"].declared("min_distance").default


def _warm_up(tree: Any, seed: int) -> None:
    """One untimed episode and rollout first: a process's first episode also loads the detector's networks
    and the grasp model and lays the stage (seconds, once), which would swamp the physics share."""
    run_episode(tree, seed, build_world)
    _scripted_rollout(build_world, tree.scene, seed)


def bench_speed(episodes: int = 10, seed: int = 0, repeats: int = 3) -> dict[str, Any]:
    """Run both on ``episodes`` seeds, each ``repeats`` times; the figures ``handlebt bench speed --json`` prints."""
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1, not {repeats}")
    tree = load_tree(TREE)
    _warm_up(tree, seed)
    tree_worlds, scripted_worlds = _TimedWorlds(), _TimedWorlds()
    fastest_tree, fastest_scripted, tree_cpu, scripted_opened = [], [], [], 0
    rounds: list[list[tuple[float, float]]] = [[] for _ in range(repeats)]
    for episode_seed in range(seed, seed + episodes):
        runs, outcomes, opened = [], set(), set()
        for round_times in rounds:
            times = tree_worlds.episode()
            start, cpu = time.perf_counter(), time.process_time()
            result = run_episode(tree, episode_seed, tree_worlds)
            times.wall = time.perf_counter() - start
            cpu = time.process_time() - cpu  # every thread's: the detector's runtime may use more than one
            outcomes.add((result.status, result.ticks, result.attempts))
            scripted = scripted_worlds.episode()
            start = time.perf_counter()
            opened.add(_scripted_rollout(scripted_worlds, tree.scene, episode_seed))
            scripted.wall = time.perf_counter() - start
            runs.append((times, cpu, scripted))
            round_times.append((times.wall, scripted.wall))
        if len(outcomes) > 1 or len(opened) > 1:
            raise RuntimeError(f"seed {episode_seed} did not do the same work each time ({sorted(outcomes)}, "
                               f"scripted opened: {sorted(opened)}): the timings would not compare")
        times, cpu, _ = min(runs, key=lambda run: run[0].wall)
        fastest_tree.append(times)
        tree_cpu.append(cpu)
        fastest_scripted.append(min((run[2] for run in runs), key=lambda episode: episode.wall))
        scripted_opened += opened.pop()

    def median(episodes_: list[_EpisodeTimes], part: str) -> float:
        return statistics.median(getattr(episode, part) for episode in episodes_)

    tree_s, scripted_s = median(fastest_tree, "wall"), median(fastest_scripted, "wall")
    physics_share = sum(episode.physics for episode in fastest_tree) / sum(episode.wall for episode in fastest_tree)
    return {"episodes": episodes, "repeats": repeats, "tree_episode_s": round(tree_s, 3),
            "scripted_episode_s": round(scripted_s, 3), "ratio": round(tree_s / scripted_s, 3),
            "ratio_per_round": [round(statistics.median(tree_wall for tree_wall, _ in walls)
                                      / statistics.median(scripted_wall for _, scripted_wall in walls), 3)
                                for walls in rounds],
            "scripted_opened": scripted_opened,
            "world_build_s": round(statistics.median(tree_worlds.build_s), 3),
            "physics_share": round(physics_share, 3),
            "tree_physics_s": round(median(fastest_tree, "physics"), 3),
            "tree_render_s": round(median(fastest_tree, "render"), 3),
            "scripted_physics_s": round(median(fastest_scripted, "physics"), 3),
            "tree_cpu_s": round(statistics.median(tree_cpu), 3),
            "rollouts_per_core_hour": round(3600 * episodes / sum(tree_cpu))}
