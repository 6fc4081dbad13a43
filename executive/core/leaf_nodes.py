"""The engine's built-in leaves, independent of any world: waiting on sim time, the blackboard, fixed outcomes.

Use these to glue skills together: ``condition`` to branch on what a skill wrote (never ``eval``),
``set_blackboard`` to prepare values, ``wait`` to let the world settle.
"""

from __future__ import annotations

import operator
from typing import Any

from py_trees.common import Status

from handlebt.executive.core.behaviour import Action, FailureReason
from handlebt.executive.core.context import EpisodeContext
from handlebt.executive.core.params import Param
from handlebt.executive.core.registry import node


@node("wait", category="generic", params=(
    Param("duration", "float", "How long to wait.", minimum=0.0, maximum=1e6, unit="s"),
))
class Wait(Action):
    """Stay RUNNING for `duration` seconds of simulation time, then succeed."""

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self.until = 0.0

    def start(self) -> None:
        self.until = self.ctx.clock.now + self.param("duration")

    def step(self) -> Status:
        return Status.SUCCESS if self.ctx.clock.now >= self.until - 1e-9 else Status.RUNNING


@node("set_blackboard", category="generic", params=(
    Param("key", "str", "The blackboard key to write (dotted paths write into mappings).", blackboard=False,
          direction="out"),
    Param("value", "any", "The value to write; \"{other}\" copies another key.", None),
))
class SetBlackboard(Action):
    """Write a value to the blackboard and succeed."""

    def step(self) -> Status:
        self.ctx.blackboard.set(self.params["key"], self.param("value"))
        return Status.SUCCESS


def _contains(container: Any, item: Any) -> bool:
    return item in container


_COMPARISONS = {
    "==": operator.eq,
    "!=": operator.ne,
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "in": lambda value, options: _contains(options, value),
    "not_in": lambda value, options: not _contains(options, value),
    "contains": _contains,
}


@node("condition", category="generic", params=(
    Param("key", "str", "The blackboard key to test (dotted paths read into mappings).", blackboard=False),
    Param("op", "str", "The comparison; exists/missing need no value.", "==",
          choices=(*_COMPARISONS, "exists", "missing"), blackboard=False),
    Param("value", "any", "What to compare the key's value with; \"{other}\" reads another key.", None),
))
class Condition(Action):
    """Succeed when a blackboard value passes a comparison, fail otherwise (never RUNNING).

    A false condition is the tree's decision, not the robot's failure: it leaves ``failure`` as the last node
    that failed wrote it, so a branch after a failed skill can test why (``key: failure.reason``) and the
    episode still reports the skill's reason. An episode that fails with no node failed reports the last false
    condition, as ``condition_false``.
    """

    def step(self) -> Status:
        key, op = self.params["key"], self.params["op"]
        present = self.ctx.blackboard.exists(key)
        if op in ("exists", "missing"):
            holds = present if op == "exists" else not present
            return Status.SUCCESS if holds else self._false(f"{key} {op}: {holds}")
        if not present:
            return self._false(f"blackboard key {key!r} is not set")
        actual, expected = self.ctx.blackboard.get(key), self.param("value")
        try:
            holds = bool(_COMPARISONS[op](actual, expected))
        except TypeError:
            return self._false(f"cannot compare {actual!r} {op} {expected!r}")
        if holds:
            self.feedback_message = f"{key}={actual!r} {op} {expected!r}"
            return Status.SUCCESS
        return self._false(f"{key}={actual!r} is not {op} {expected!r}")

    def _false(self, message: str) -> Status:
        self.feedback_message = f"false: {message}"
        self.ctx.record.false_condition = {"reason": str(FailureReason.CONDITION_FALSE), "node": self.name,
                                           "message": message}
        return Status.FAILURE


def _fixed(type_name: str, status: Status) -> None:
    class Fixed(Action):
        def step(self) -> Status:
            if status == Status.FAILURE:
                return self.fail(FailureReason.SCRIPTED, "a `failure` node always fails")
            return status

    Fixed.__name__ = Fixed.__qualname__ = f"Always{status.name.title()}"
    node(type_name, category="generic", summary=f"Always return {status.name}.")(Fixed)


_fixed("success", Status.SUCCESS)
_fixed("failure", Status.FAILURE)
_fixed("running", Status.RUNNING)
