"""What counts in the handle-opening task: a grasp attempt, its outcome levels, and how far open is opened.

Use ``GraspAttempt`` for one attempt from ``sample_grasp`` through the referee to an episode's
result and the experience store, ``Outcome`` for the paper's three outcome levels, and
``format_opening`` whenever an opening is shown to a person (metres for drawers, degrees for doors).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field, fields
from enum import StrEnum
from typing import Any


class Outcome(StrEnum):
    """The paper's outcome levels of a grasp attempt, worst first: compare them with ``level``."""

    FAIL = "fail"
    GRASP = "grasp"  # both fingers held the handle
    GRASP_PULL = "grasp+pull"  # held, and its drawer or door opened far enough during the attempt

    @property
    def level(self) -> int:
        return list(Outcome).index(self)

    @staticmethod
    def best(outcomes: Iterable[Outcome | str]) -> Outcome:
        """The best of some outcomes (``fail`` when there are none)."""
        return max((Outcome(o) for o in outcomes), key=lambda o: o.level, default=Outcome.FAIL)


class ArticulationKind(StrEnum):
    """What a handle opens: a drawer slides (metres), a door swings (radians)."""

    DRAWER = "drawer"
    DOOR = "door"


OPEN_ENOUGH = {ArticulationKind.DRAWER: 0.25, ArticulationKind.DOOR: math.radians(60.0)}
"""How far open counts as opened (the task's success): drawers in metres, doors in radians."""


def format_opening(value: float, kind: str | None, digits: int = 3) -> str:
    """An opening as a person reads it: ``0.301 m`` for a drawer, ``74.9 deg`` for a door."""
    if kind == ArticulationKind.DOOR:
        return f"{math.degrees(value):.1f} deg"
    return f"{value:.{digits}f} m"


@dataclass
class GraspAttempt:
    """One grasp attempt: where ``sample_grasp`` put it and, once it is over, what the referee scored.

    ``position`` is in the handle's frame (x out of the panel, y along the bar), ``world`` in the
    world frame, both in metres. ``source`` is ``gaussian`` (``model_id`` says which model) or
    ``uniform`` (``fallback`` says why). ``judged`` is the robot's own verdict (``verify`` raises it);
    the referee fills ``outcome``, ``articulation`` (what the grasp was on, from ground truth),
    ``held_s``, ``opened`` and ``peak_force`` (the most net contact force between the robot and the furniture
    over any control step of the attempt, N) when the attempt is over, and ``needed_force`` (the least force at
    the handle that starts what it was aimed at opening, by the mechanism's declaration, N) as it begins.
    """

    position: list[float]
    world: list[float]
    source: str
    handle_class: str | None
    model_id: str | None = None
    fallback: str | None = None
    judged: Outcome = Outcome.FAIL  # the robot's own verdict, from its senses (verify)
    outcome: Outcome = Outcome.FAIL  # the referee's, from ground truth
    articulation: str | None = None
    held_s: float | None = None
    opened: float | None = None
    detector: str | None = None  # which detector saw the handle the grasp was sampled on
    peak_force: float | None = None  # N, the referee's (ground truth)
    needed_force: float | None = None  # N, the referee's (ground truth)

    def to_json(self) -> dict[str, Any]:
        """The attempt as ``run --json`` and the store write it (unset optional fields left out)."""
        data = asdict(self)
        for name in ("model_id", "fallback", "articulation", "held_s", "opened", "detector", "peak_force",
                     "needed_force"):
            if data[name] is None:
                del data[name]
        data["outcome"], data["judged"] = str(self.outcome), str(self.judged)
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> GraspAttempt:
        """An attempt read back from the store (keys it does not know are ignored)."""
        known = {f.name for f in fields(cls)}
        values = {k: v for k, v in data.items() if k in known}
        values["outcome"] = Outcome(values.get("outcome", Outcome.FAIL))
        values["judged"] = Outcome(values.get("judged", Outcome.FAIL))
        return cls(**values)


OPENED_KEY = "opened_handles"
"""Blackboard key of the robot's own record of what it opened this episode (``pull`` appends to it)."""


@dataclass
class PullMeasurement:
    """What the robot measured of a pull (or a push), from its own hand's travel: what moved (``kind``), how far
    (``opened``: m for a drawer, rad for a door), where the handle was when it began (``handle``), where the hand
    left it (``handle_end``), and the line or hinge it moved along as last estimated (``model``: an
    ``ArticulationModel``, which a later skill on the same door, ``push_door``, starts from)."""

    kind: ArticulationKind
    opened: float
    handle: list[float]
    handle_end: list[float]
    model: Any = None  # ArticulationModel | None (models.articulation imports this module)

    @property
    def opened_enough(self) -> bool:
        return self.opened >= OPEN_ENOUGH[self.kind]

    def to_json(self) -> dict[str, Any]:
        data = {"kind": str(self.kind), "opened": round(float(self.opened), 5), "handle": list(self.handle),
                "handle_end": list(self.handle_end)}
        if self.model is not None:
            data["model"] = self.model.to_json()
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> PullMeasurement:
        from handlebt.models.articulation import ArticulationModel  # a cycle at import time: the model needs the kind

        model = ArticulationModel.from_json(data["model"]) if data.get("model") else None
        return cls(ArticulationKind(data["kind"]), float(data["opened"]), list(data["handle"]),
                   list(data.get("handle_end", data["handle"])), model)


@dataclass
class EpisodeReport:
    """The referee's account of an episode, from the simulator's ground truth (never the robot's senses).

    ``opened`` is how far the most-opened drawer (m) or door (rad) is, ``articulation`` and ``kind``
    say which; ``grasped``: both fingers held a handle at some point; ``openings``: every articulation;
    ``scene``: every scene parameter the episode ran with, the drawn ones included; ``collisions``: how many
    times the robot's base and its arm (the hand aside, whose touches are its work) came into contact with the
    furniture, a wall or the clutter, by part; ``engine``: the physics engine that ran it.
    """

    grasped: bool = False
    opened: float = 0.0
    articulation: str | None = None
    kind: str | None = None
    openings: dict[str, float] = field(default_factory=dict)
    scene: dict[str, Any] = field(default_factory=dict)
    grasps: list[GraspAttempt] = field(default_factory=list)
    collisions: dict[str, int] = field(default_factory=dict)
    engine: str = "pybullet"

    @property
    def outcome(self) -> Outcome:
        """The best outcome of the episode's attempts."""
        return Outcome.best(a.outcome for a in self.grasps)

    @property
    def first_attempt_opened(self) -> bool:
        return bool(self.grasps) and self.grasps[0].outcome == Outcome.GRASP_PULL

    def best_attempt(self) -> GraspAttempt | None:
        """The earliest attempt with the episode's best outcome (None when there was none)."""
        best = self.outcome
        return next((a for a in self.grasps if a.outcome == best), None)

    def to_json(self) -> dict[str, Any]:
        return {"grasped": self.grasped, "opened": self.opened, "articulation": self.articulation,
                "kind": self.kind, "openings": dict(self.openings),
                "scene": {k: list(v) if isinstance(v, tuple) else v for k, v in self.scene.items()},  # JSON's lists
                "grasps": [a.to_json() for a in self.grasps], "outcome": str(self.outcome),
                "collisions": dict(self.collisions), "engine": self.engine}

    def summary(self) -> str:
        return f"grasped={self.grasped} opened={format_opening(self.opened, self.kind)}"


def agreement(reports: Iterable[EpisodeReport | None]) -> float | None:
    """The fraction of attempts whose robot's verdict (``judged``) is the referee's (``outcome``); None
    without attempts."""
    attempts = [a for report in reports if report is not None for a in report.grasps]
    return round(sum(a.judged == a.outcome for a in attempts) / len(attempts), 4) if attempts else None


def peak_forces(reports: Iterable[EpisodeReport | None]) -> dict[str, float] | None:
    """The median and maximum of the attempts' peak contact forces with the furniture (N, by the referee:
    ground truth, for scoring); None without a measured attempt."""
    peaks = [a.peak_force for report in reports if report is not None for a in report.grasps
             if a.peak_force is not None]
    return {"median": round(statistics.median(peaks), 1), "max": round(max(peaks), 1)} if peaks else None
