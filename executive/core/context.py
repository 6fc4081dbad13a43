"""What a behaviour gets from the executive: the robot, the sim clock, seeded randomness, the blackboard.

Use ``EpisodeContext`` inside behaviours instead of globals: the runner makes a fresh one per
episode, so episodes never leak state into each other.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import py_trees

from handlebt.executive.core.faults import fault_rng as fault_stream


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
            if not isinstance(value, dict) and callable(getattr(value, "to_json", None)):
                value = value.to_json()  # a typed value (a handle, a grasp) by its JSON form's keys: handle.class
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


@dataclass
class EpisodeRecord:
    """What the skills report about the episode for its summary and the experience store.

    A skill that begins an attempt (``sample_grasp``) appends it to ``attempts``; the runner tells the
    world's referee, when it has one, on the same tick, and the referee scores it from ground truth
    when it is over. Every typed failure on the way is in ``events``.
    """

    attempts: list[Any] = field(default_factory=list)
    events: list[str] = field(default_factory=list)
    false_condition: dict[str, str] | None = None
    """The last condition found false (``failure``'s form): the episode's failure when no node failed."""

    def begin_attempt(self, attempt: Any) -> None:
        self.attempts.append(attempt)


@dataclass
class EpisodeContext:
    """Everything a node may use while it runs. ``robot`` is ``None`` when a tree is only displayed.

    ``robot`` is what the skills act through (for the simulator, an interface that gives no path to
    its ground truth); ``ground_truth`` is the world's truth for ablations (the oracle detector), None
    where the world has none.
    """

    robot: Any
    clock: SimClock
    rng: np.random.Generator
    blackboard: BlackboardView
    tree_dir: Path
    seed: int = 0
    record: EpisodeRecord = field(default_factory=EpisodeRecord)
    sensors: dict[str, Any] = field(default_factory=dict)
    """The latest data each sensor gave a behaviour (e.g. ``head_camera`` → frame, for recorders; ``wrist_tare``
    → the wrist's unloaded reading, for the skills that read its force)."""
    faults: dict[str, Any] = field(default_factory=dict)
    """Injected faults (see ``handlebt.executive.core.faults``) with their own random stream, ``fault_rng``."""
    fault_rng: np.random.Generator = field(default_factory=lambda: fault_stream(0))
    ground_truth: Any = None

    def resolve_path(self, path: str) -> Path:
        """A path written in a tree, relative to the tree file (or absolute)."""
        candidate = Path(path)
        return candidate if candidate.is_absolute() else self.tree_dir / candidate
