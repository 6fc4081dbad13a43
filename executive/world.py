"""The small interface the runner needs from a world, and the default simulated one.

Implement :class:`World` to run trees against something other than the PyBullet simulation
(the tests use a fake one). Behaviours use the richer interface of the world they are written for.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol


class World(Protocol):
    """What the runner calls: advance one control step, report the outcome, close."""

    control_dt: float

    def step(self) -> None:
        """Advance the world by one control step (``control_dt`` seconds of simulation)."""

    def outcome(self) -> dict[str, Any]:
        """Ground-truth facts for the episode summary: ``grasped`` (bool) and ``opened`` (m or rad)."""

    def close(self) -> None:
        """Release the world's resources."""


WorldFactory = Callable[[dict[str, Any], int], World]


def simulated_world(scene: dict[str, Any], seed: int, gui: bool = False) -> World:
    """Build the PyBullet world a tree's ``scene:`` block describes (the runner's default)."""
    from sim.world import build_world

    return build_world(scene, seed, gui=gui)
