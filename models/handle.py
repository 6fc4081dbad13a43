"""The values the skills pass each other on the blackboard: a perceived handle and a grasp sampled on it.

Use ``Handle`` for what ``detect_handle`` saw (a list of them) and ``select_handle`` chose, and
``GraspSample`` for where ``sample_grasp`` put the next grasp. Both are typed values with a JSON
form (``to_json`` / ``from_json``): the form recordings, Groot2's blackboard, ``run --json`` and tree
tests see and write, with the keys they always had (``class``, ``box``, ``opens``; ``world``,
``source``, ...), so a tree's dotted keys (``handle.class``) read the same. A value equals the JSON
round trip of itself: the kinematic estimate is kept at its JSON precision.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from handlebt.models.articulation import ArticulationModel
from handlebt.models.geometry import OrientedBox
from handlebt.models.task import GraspAttempt


@dataclass(frozen=True)
class Handle:
    """One handle the robot perceived: its class and detector score, its 2D box in the head camera's image
    (pixels), its 3D box (world frame, m), its distance from the camera, what it estimated the handle opens
    (``opens``: a drawer's axis or a door's hinge, from the panel around it; None when not estimated) and
    its ``index`` among the handles of its frame (top to bottom, then left to right)."""

    handle_class: str
    score: float
    detector: str
    box2d: tuple[int, int, int, int]
    pixels: int
    box: OrientedBox
    distance: float
    opens: ArticulationModel | None = None
    index: int | None = None

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "class": self.handle_class, "score": self.score, "detector": self.detector, "box2d": list(self.box2d),
            "pixels": self.pixels, "box": self.box.as_dict(), "distance": self.distance,
            "opens": self.opens.to_json() if self.opens is not None else None}
        if self.index is not None:
            data["index"] = self.index
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Handle:
        """A handle from its JSON form (a tree test's, a recording's); KeyError, TypeError or ValueError when
        it is not one."""
        opens = data.get("opens")
        box2d = tuple(int(v) for v in data.get("box2d", (0, 0, 0, 0)))
        if len(box2d) != 4:
            raise ValueError("box2d must be four pixel coordinates")
        return cls(str(data["class"]), float(data.get("score", 1.0)), str(data.get("detector", "unknown")),
                   (box2d[0], box2d[1], box2d[2], box2d[3]), int(data.get("pixels", 0)),
                   OrientedBox.from_dict(data["box"]), float(data.get("distance", np.inf)),
                   ArticulationModel.from_json(opens) if isinstance(opens, dict) else None,
                   None if data.get("index") is None else int(data["index"]))


@dataclass(frozen=True)
class GraspSample:
    """Where the next grasp goes: ``position`` in the handle box's frame and ``world`` (m), sampled from the
    W-MLE Gaussian (``source: gaussian``, ``model_id`` and ``gaussian`` say which) or uniformly in the
    inflated box (``uniform``, ``fallback`` says why), on a handle of ``handle_class`` that ``detector`` saw,
    whose ``box`` it was sampled in."""

    position: tuple[float, float, float]
    world: tuple[float, float, float]
    source: str
    box: OrientedBox
    handle_class: str | None = None
    model_id: str | None = None
    fallback: str | None = None
    detector: str | None = None
    gaussian: dict[str, Any] | None = None
    """The Gaussian it was drawn from (``mean``, ``covariance`` in the handle frame), for recordings."""

    @classmethod
    def of(cls, attempt: GraspAttempt, box: OrientedBox, gaussian: dict[str, Any] | None = None) -> GraspSample:
        """The sample an attempt begins with (its verdicts come later)."""
        return cls.from_json({**attempt.to_json(), "box": box.as_dict(),
                              **({"gaussian": gaussian} if gaussian is not None else {})})

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"position": list(self.position), "world": list(self.world), "source": self.source,
                                "handle_class": self.handle_class}
        for name in ("model_id", "fallback", "detector"):
            if getattr(self, name) is not None:
                data[name] = getattr(self, name)
        data["box"] = self.box.as_dict()
        if self.gaussian is not None:
            data["gaussian"] = self.gaussian
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> GraspSample:
        """A sample from its JSON form; KeyError, TypeError or ValueError when it is not one."""
        position, world = (tuple(float(v) for v in data[key]) for key in ("position", "world"))
        if len(position) != 3 or len(world) != 3:
            raise ValueError("position and world must be three numbers each")
        return cls((position[0], position[1], position[2]), (world[0], world[1], world[2]),
                   str(data.get("source", "uniform")), OrientedBox.from_dict(data["box"]),
                   data.get("handle_class"), data.get("model_id"), data.get("fallback"), data.get("detector"),
                   data.get("gaussian"))


def json_form(value: Any) -> Any:
    """A blackboard value as its JSON form: typed values (anything with ``to_json``) converted, in lists too;
    plain data as it is. For recorders and reports, which show what the skills passed each other."""
    if hasattr(value, "to_json"):
        return value.to_json()
    if isinstance(value, list):
        return [json_form(item) for item in value]
    return value
