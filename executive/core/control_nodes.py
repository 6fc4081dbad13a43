"""Composites and decorators: py_trees' control flow, with timeouts on simulation time.

These are the built-in structure nodes of every tree. ``sequence`` and ``selector`` default to
``memory: true`` because a non-memory selector over long-running actions livelocks.
"""

from __future__ import annotations

from typing import Any

import py_trees
from py_trees.common import ParallelPolicy, Status

from executive.core.behaviour import FailureReason
from executive.core.context import EpisodeContext
from executive.core.params import Param
from executive.core.registry import node

MEMORY = Param("memory", "bool", "Resume from the running child on the next tick (true) instead of "
                                 "re-evaluating earlier children every tick.", True, blackboard=False)


@node("sequence", kind="composite", params=(MEMORY,), category="composites")
def sequence(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list) -> Any:
    """Run children in order; fail on the first failure, succeed when all succeed."""
    return py_trees.composites.Sequence(name, memory=params["memory"], children=children)


@node("selector", kind="composite", params=(MEMORY,), category="composites")
def selector(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list) -> Any:
    """Try children in order until one succeeds (a fallback); fail when all fail."""
    return py_trees.composites.Selector(name, memory=params["memory"], children=children)


@node("parallel", kind="composite", category="composites", params=(
    Param("policy", "str", "success_on_all: succeed when every child has; success_on_one: when any has.",
          "success_on_all", choices=("success_on_all", "success_on_one"), blackboard=False),
    Param("synchronise", "bool", "Do not re-tick children that already succeeded.", True, blackboard=False),
))
def parallel(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list) -> Any:
    """Tick all children every tick; any failure fails it, success follows `policy`."""
    if params["policy"] == "success_on_all":
        policy = ParallelPolicy.SuccessOnAll(synchronise=params["synchronise"])
    else:
        policy = ParallelPolicy.SuccessOnOne()
    return py_trees.composites.Parallel(name, policy=policy, children=children)


@node("retry", kind="decorator", category="decorators", params=(
    Param("attempts", "int", "How many times the child may run before the failure stands.", 3,
          minimum=1, maximum=1000, blackboard=False),
))
def retry(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list) -> Any:
    """Run the child again after it fails, up to `attempts` times in all."""
    return py_trees.decorators.Retry(name, children[0], num_failures=params["attempts"])


@node("repeat", kind="decorator", category="decorators", params=(
    Param("times", "int", "How many successes to collect; -1 repeats until the child fails.", 2,
          minimum=-1, maximum=1_000_000, blackboard=False),
))
def repeat(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list) -> Any:
    """Run the child again after it succeeds; fail as soon as it fails."""
    return py_trees.decorators.Repeat(name, children[0], num_success=params["times"])


class SimTimeout(py_trees.decorators.Decorator):
    """Fail the child if it is still RUNNING after ``duration`` seconds of simulation time."""

    def __init__(self, name: str, child: Any, duration: float, ctx: EpisodeContext):
        super().__init__(name=name, child=child)
        self.duration = duration
        self.ctx = ctx
        self.deadline = 0.0

    def initialise(self) -> None:
        self.deadline = self.ctx.clock.now + self.duration
        self.feedback_message = ""

    def update(self) -> Status:
        now = self.ctx.clock.now
        if self.decorated.status == Status.RUNNING and now >= self.deadline - 1e-9:
            self.feedback_message = f"timed out after {self.duration:g} s of sim time"
            self.decorated.stop(Status.INVALID)
            self.ctx.blackboard.set("failure", {"reason": str(FailureReason.TIMEOUT), "node": self.name,
                                                "message": self.feedback_message})
            return Status.FAILURE
        if self.decorated.status == Status.RUNNING:
            self.feedback_message = f"{self.deadline - now:.2f} s of sim time left"
        return self.decorated.status


@node("timeout", kind="decorator", category="decorators", params=(
    Param("duration", "float", "Simulation time the child may run.", minimum=0.0, maximum=1e6,
          unit="s", blackboard=False),
))
def timeout(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list) -> Any:
    """Fail the child (with reason "timeout") when it runs longer than `duration` sim seconds."""
    return SimTimeout(name, children[0], params["duration"], ctx)


def _status_decorator(type_name: str, cls: type, summary: str) -> None:
    def build(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list) -> Any:
        return cls(name=name, child=children[0])

    node(type_name, kind="decorator", category="decorators", summary=summary)(build)


for _name, _cls, _summary in (
    ("inverter", py_trees.decorators.Inverter, "Swap the child's SUCCESS and FAILURE."),
    ("success_is_failure", py_trees.decorators.SuccessIsFailure, "Report the child's SUCCESS as FAILURE."),
    ("failure_is_success", py_trees.decorators.FailureIsSuccess, "Report the child's FAILURE as SUCCESS."),
    ("failure_is_running", py_trees.decorators.FailureIsRunning, "Report the child's FAILURE as RUNNING."),
    ("success_is_running", py_trees.decorators.SuccessIsRunning, "Report the child's SUCCESS as RUNNING."),
    ("running_is_failure", py_trees.decorators.RunningIsFailure, "Report the child's RUNNING as FAILURE."),
    ("running_is_success", py_trees.decorators.RunningIsSuccess, "Report the child's RUNNING as SUCCESS."),
):
    _status_decorator(_name, _cls, _summary)
