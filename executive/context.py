"""What a behaviour gets from the executive: the world, the sim clock, seeded randomness, the blackboard.

Use :class:`EpisodeContext` inside behaviours instead of globals: the runner makes a fresh one per
episode, so episodes never leak state into each other.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import py_trees


class SimClock:
    """Simulation time, advanced by the runner one control step per tick."""

    def __init__(self, dt: float):
        self.dt = dt
        self.ticks = 0

    @property
    def now(self) -> float:
        return self.ticks * self.dt

    def advance(self) -> None:
        self.ticks += 1


class BlackboardView:
    """Read and write the py_trees blackboard by key, with dotted paths into mappings.

    ``get("grasp.source")`` reads ``storage["/grasp"]["source"]`` (or the attribute ``source``).
    """

    _missing = object()

    def get(self, key: str, default: Any = _missing) -> Any:
        head, *rest = key.split(".")
        storage = py_trees.blackboard.Blackboard.storage
        name = "/" + head
        if name not in storage:
            if default is self._missing:
                raise KeyError(key)
            return default
        value = storage[name]
        for part in rest:
            if isinstance(value, dict) and part in value:
                value = value[part]
            elif not isinstance(value, dict) and hasattr(value, part):
                value = operator.attrgetter(part)(value)
            else:
                if default is self._missing:
                    raise KeyError(key)
                return default
        return value

    def exists(self, key: str) -> bool:
        absent = object()
        return self.get(key, absent) is not absent

    def set(self, key: str, value: Any) -> None:
        if "." in key:
            head, rest = key.split(".", 1)
            container = self.get(head, None)
            if not isinstance(container, dict):
                container = {}
            *path, last = rest.split(".")
            node = container
            for part in path:
                node = node.setdefault(part, {})
            node[last] = value
            key, value = head, container
        py_trees.blackboard.Blackboard.set("/" + key, value)

    def items(self) -> dict[str, Any]:
        return {k.lstrip("/"): v for k, v in py_trees.blackboard.Blackboard.storage.items()}

    @staticmethod
    def clear() -> None:
        py_trees.blackboard.Blackboard.clear()


OUTCOME_LEVELS = ("fail", "grasp", "grasp+pull")
"""The paper's three outcome levels of a grasp attempt, worst first."""


@dataclass
class EpisodeRecord:
    """What behaviours report about the episode for its summary and the experience store.

    A behaviour that starts a grasp attempt calls :meth:`begin_attempt` with the attempt's record and
    a function that fills in its ``outcome`` from ground truth once the attempt is over (when the
    next one begins, or when the episode ends).
    """

    attempts: int = 0
    grasps: list[dict[str, Any]] = field(default_factory=list)
    events: list[str] = field(default_factory=list)
    _settle: Callable[[], None] | None = None

    def begin_attempt(self, grasp: dict[str, Any], settle: Callable[[dict[str, Any]], None]) -> None:
        self.settle_attempt()
        grasp.setdefault("outcome", "fail")
        self.grasps.append(grasp)
        self.attempts += 1
        self._settle = lambda: settle(grasp)

    def settle_attempt(self) -> None:
        """Score the attempt in progress, if any (the runner calls this when the episode ends)."""
        if self._settle is not None:
            settle, self._settle = self._settle, None
            settle()

    def best_outcome(self) -> str:
        return max((g["outcome"] for g in self.grasps), key=OUTCOME_LEVELS.index, default="fail")


@dataclass
class EpisodeContext:
    """Everything a node may use while it runs. ``world`` is ``None`` when a tree is only displayed."""

    world: Any
    clock: SimClock
    rng: np.random.Generator
    blackboard: BlackboardView
    tree_dir: Path
    seed: int = 0
    record: EpisodeRecord = field(default_factory=EpisodeRecord)
    sensors: dict[str, Any] = field(default_factory=dict)
    """The latest data each sensor gave a behaviour (e.g. ``head_camera`` → frame), for recorders."""
    faults: dict[str, Any] = field(default_factory=dict)
    """Injected faults (see :mod:`executive.faults`) with their own random stream, ``fault_rng``."""
    fault_rng: np.random.Generator | None = None

    def resolve_path(self, path: str) -> Path:
        """A path written in a tree, relative to the tree file (or absolute)."""
        candidate = Path(path)
        return candidate if candidate.is_absolute() else self.tree_dir / candidate
