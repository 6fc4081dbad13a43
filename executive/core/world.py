"""What the runner needs from a world, and the small Protocols for what a world may optionally do.

Implement ``World`` to run trees against something other than the PyBullet simulation (the
tests use a fake one, a real robot's driver would be another). The optional abilities are checked
with ``isinstance``: a world that has a referee (``Refereed``), takes injected faults
(``FaultInjectable``); the recorder has its own Protocol for worlds it can draw.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable


@runtime_checkable
class World(Protocol):
    """What the runner calls: advance one control step, close."""

    control_dt: float

    def step(self) -> None:
        """Advance the world by one control step (``control_dt`` seconds of simulation)."""

    def close(self) -> None:
        """Release the world's resources."""


@runtime_checkable
class Report(Protocol):
    """A world's account of an episode, merged into the episode's result."""

    def to_json(self) -> dict[str, Any]: ...

    def summary(self) -> str: ...


@runtime_checkable
class Refereed(Protocol):
    """A world that scores what the skills attempt from ground truth (a simulator; a real robot has none).

    ``attempt_started`` is called when a skill begins an attempt (the previous one is then over);
    ``report`` once the episode has ended, with every attempt scored.
    """

    def attempt_started(self, attempt: Any) -> None: ...

    def report(self) -> Report: ...


@runtime_checkable
class FaultInjectable(Protocol):
    """A world that can make its own parts fail on purpose (see ``handlebt.executive.core.faults``): it takes the
    episode's faults (all of them, by name; it acts on those it knows) and their random stream."""

    def inject_faults(self, faults: dict[str, Any], rng: Any) -> None: ...


@runtime_checkable
class Sensing(Protocol):
    """A world whose robot's senses follow a declared sensor model (the simulator's ``sensors:`` block, see
    ``handlebt fields sensors``): it takes the episode's block (validated; empty: its default) before the
    first step."""

    def use_sensors(self, sensors: dict[str, Any]) -> None: ...


@runtime_checkable
class Embodied(Protocol):
    """A world with a robot in it: the skills act through ``robot_interface()`` (see ``handlebt.behaviours.robot``)."""

    def robot_interface(self) -> Any: ...


@runtime_checkable
class HasGroundTruth(Protocol):
    """A world that can tell the truth for ablations (the oracle detector): a simulator."""

    def ground_truth(self) -> Any: ...


WorldFactory = Callable[[dict[str, Any], int], World]
"""Builds the world of one episode from a tree's ``scene:`` block and the episode's seed."""
