"""The referee: scores every grasp attempt and the episode from the simulator's ground truth.

Use ``Referee`` only from the world that owns it (the runner reaches it through
``SimWorld.attempt_started`` and ``SimWorld.report``). It reads what no robot could (which link the
fingers touch, the joints' true positions); the skills never see it, and what it scores is what
``run --json``, the experience store, the recording and the benchmarks report.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from handlebt.models.task import OPEN_ENOUGH, EpisodeReport, GraspAttempt, Outcome

if TYPE_CHECKING:
    from handlebt.sim.scenes import Articulation
    from handlebt.sim.world import SimWorld

HELD_FOR = 0.1  # s: both fingers on the handle this long, the fingers still, is a grasp (the world counts
# only ticks when the fingers have stopped moving: a touch while they close, then lost, is not a grasp)
AIMED_WITHIN = 0.05  # m: a grasp aimed farther than this from every handle was aimed at none


class Referee:
    """Scores attempts as they end (when the next one starts, or at the episode's end)."""

    def __init__(self, world: SimWorld):
        self.world = world
        self.attempts: list[GraspAttempt] = []
        self._open: tuple[GraspAttempt, Articulation | None, int, float] | None = None
        self._peak = 0.0  # N: the most force between the robot and the furniture since the attempt began
        self.collisions = {"base": 0, "arm": 0}
        self._touching: set[tuple[str, int]] = set()  # (part, body) in contact at the last step

    def felt(self, force: float) -> None:
        """The net contact force between the robot and the furniture over the last control step (N): the world
        calls this every step."""
        self._peak = max(self._peak, force)

    def touching(self, now: set[tuple[str, int]]) -> None:
        """What the robot's base and arm (not its hand) touch now, by part and body: the world calls this every
        step; each contact that begins is a collision."""
        for part, _ in now - self._touching:
            self.collisions[part] += 1
        self._touching = now

    def attempt_started(self, attempt: GraspAttempt, true_point: np.ndarray) -> None:
        """``attempt`` began, aimed at ``true_point`` (the world frame: where the robot's odometry-frame point
        truly is)."""
        self._settle()
        art = self.aimed_at(true_point)
        held = self.world.held_ticks[art.name] if art else 0
        opening = self.world.opening(art) if art else 0.0
        if art is not None:
            attempt.needed_force = round(art.needed_force(opening, self.world.handle_box(art).centre), 1)
        self.attempts.append(attempt)
        self._open = (attempt, art, held, opening)
        self._peak = 0.0

    def aimed_at(self, point: np.ndarray) -> Articulation | None:
        """The articulation whose true handle box lies nearest ``point`` (world), within ``AIMED_WITHIN``."""
        best, best_distance = None, AIMED_WITHIN
        for art in self.world.articulations:
            box = self.world.handle_box(art)
            local = box.rotation.T @ (point - box.centre)
            distance = float(np.linalg.norm(local - np.clip(local, -box.half_extents, box.half_extents)))
            if distance <= best_distance:
                best, best_distance = art, distance
        return best

    def _settle(self) -> None:
        if self._open is None:
            return
        attempt, art, held_before, opening_before = self._open
        self._open = None
        attempt.peak_force = round(self._peak, 1)
        if art is None:
            attempt.outcome = Outcome.FAIL
            return
        held = (self.world.held_ticks[art.name] - held_before) * self.world.control_dt
        opened = self.world.opening(art) - opening_before
        attempt.articulation, attempt.held_s, attempt.opened = art.name, round(held, 3), round(opened, 4)
        if held < HELD_FOR:
            attempt.outcome = Outcome.FAIL
        else:
            attempt.outcome = Outcome.GRASP_PULL if opened >= OPEN_ENOUGH[art.kind] else Outcome.GRASP

    def report(self) -> EpisodeReport:
        """The episode's ground truth: the most-opened articulation, whether anything was held, every attempt."""
        self._settle()
        world = self.world
        openings = world.openings()
        art = max(world.articulations, key=lambda a: openings[a.name] / OPEN_ENOUGH[a.kind])
        return EpisodeReport(grasped=any(world.held_ticks.values()), opened=round(float(openings[art.name]), 6),
                             articulation=art.name, kind=art.kind,
                             openings={name: round(float(v), 6) for name, v in openings.items()},
                             scene=dataclasses.asdict(world.config), grasps=list(self.attempts),
                             collisions=dict(self.collisions), engine=world.engine_name)
