"""Composites and decorators: py_trees' control flow, with timeouts on simulation time.

These are the built-in structure nodes of every tree. ``sequence`` and ``selector`` default to
``memory: true`` because a non-memory selector over long-running actions livelocks.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import ParallelPolicy, Status

from handlebt.executive.core.behaviour import FailureReason
from handlebt.executive.core.context import EpisodeContext
from handlebt.executive.core.params import BlackboardRef, Param
from handlebt.executive.core.registry import node
from handlebt.executive.core.ticking import DecoratorTick

MEMORY = Param("memory", "bool", "Resume from the running child on the next tick (true) instead of "
                                 "re-evaluating earlier children every tick.", True, blackboard=False)


@node("sequence", kind="composite", params=(MEMORY,), category="composites")
def sequence(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
    """Run children in order; fail on the first failure, succeed when all succeed."""
    return py_trees.composites.Sequence(name, memory=params["memory"], children=children)


@node("selector", kind="composite", params=(MEMORY,), category="composites")
def selector(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
    """Try children in order until one succeeds (a fallback); fail when all fail."""
    return py_trees.composites.Selector(name, memory=params["memory"], children=children)


@node("parallel", kind="composite", category="composites", params=(
    Param("policy", "str", "success_on_all: succeed when every child has; success_on_one: when any has.",
          "success_on_all", choices=("success_on_all", "success_on_one"), blackboard=False),
    Param("synchronise", "bool", "Do not re-tick children that already succeeded.", True, blackboard=False),
))
def parallel(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
    """Tick all children every tick; any failure fails it, success follows `policy`."""
    policy: ParallelPolicy.Base
    if params["policy"] == "success_on_all":
        policy = ParallelPolicy.SuccessOnAll(synchronise=params["synchronise"])
    else:
        policy = ParallelPolicy.SuccessOnOne()
    return py_trees.composites.Parallel(name, policy=policy, children=children)


MIN_CASES, MAX_CASES = 2, 6  # BehaviorTree.CPP's Switch2 ... Switch6


def switch_case_text(value: Any) -> str:
    """A value as a switch compares it: its text, as BehaviorTree.CPP's SwitchN compares its ports' strings
    (1.0 and "1.0" are the same case; numbers are written as YAML writes them)."""
    if isinstance(value, bool):
        return str(value).lower()
    return str(value)


def _check_switch(params: dict[str, Any]) -> str | None:
    cases = params["cases"]
    if not isinstance(cases, list) or not MIN_CASES <= len(cases) <= MAX_CASES:
        return (f"cases must be a list of {MIN_CASES} to {MAX_CASES} values (as BehaviorTree.CPP's Switch2 ... "
                "Switch6; one case is a `selector` over a `condition`)")
    if any(isinstance(c, dict | list) or c is None for c in cases):
        return "each case must be a single value (a string, a number or a boolean)"
    texts = [switch_case_text(c) for c in cases]
    if len(set(texts)) != len(texts):
        return f"cases must differ from one another: {', '.join(texts)}"
    return None


def _check_switch_children(params: dict[str, Any], count: int) -> str | None:
    cases = params["cases"]
    if count != len(cases) + 1:
        return (f"needs {len(cases) + 1} children, one per case ({', '.join(map(switch_case_text, cases))}) and "
                f"the default last; found {count}")
    return None


class Switch(py_trees.composites.Composite):
    """Run the one child whose case the variable's value is (the last child when it is none); its status is the
    switch's. The value is read when the switch starts."""

    def __init__(self, name: str, children: list[Behaviour], ctx: EpisodeContext, variable: Any, cases: list[Any]):
        super().__init__(name, children)
        self.ctx, self.variable, self.cases = ctx, variable, [switch_case_text(c) for c in cases]
        self.chosen: Behaviour | None = None

    def _choose(self) -> Behaviour:
        value = self.variable
        if isinstance(value, BlackboardRef):
            value = self.ctx.blackboard.get(value.key, None)
        text = switch_case_text(value)
        index = self.cases.index(text) if text in self.cases else len(self.cases)
        self.feedback_message = (f"case {text!r}" if index < len(self.cases)
                                 else f"{text!r} is none of the cases: the default")
        return self.children[index]

    def tick(self) -> Iterator[Behaviour]:
        if self.status != Status.RUNNING or self.chosen is None:
            for child in self.children:
                if child.status != Status.INVALID:
                    child.stop(Status.INVALID)
            self.chosen = self._choose()
        self.current_child = self.chosen
        yield from self.chosen.tick()
        status = self.chosen.status
        if status == Status.RUNNING:
            self.status = status
        else:
            self.stop(status)
        yield self

    def stop(self, new_status: Status = Status.INVALID) -> None:
        if new_status == Status.INVALID:
            self.chosen = None
        super().stop(new_status)


@node("switch", kind="composite", category="composites", check=_check_switch,
      check_children=_check_switch_children, params=(
          Param("variable", "any", "The value that chooses the child: a blackboard key (\"{target}\"), read when the "
                                   "switch starts, or a tree parameter (\"${target}\")."),
          Param("cases", "any", "The values, in the children's order (2 to 6; compared as text, as "
                                "BehaviorTree.CPP's SwitchN compares them).", blackboard=False),
      ))
def switch(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
    """Run the child of the case the variable's value is, or the last child (the default) when it is none of
    them; fail or succeed as it does."""
    return Switch(name, children, ctx, params["variable"], list(params["cases"]))


class Retry(DecoratorTick, py_trees.decorators.Retry):
    """py_trees' Retry, ticked leanly (see ``handlebt.executive.core.ticking``)."""


class Repeat(DecoratorTick, py_trees.decorators.Repeat):
    """py_trees' Repeat, ticked leanly."""


@node("retry", kind="decorator", category="decorators", params=(
    Param("attempts", "int", "How many times the child may run before the failure stands.", 3,
          minimum=1, maximum=1000, blackboard=False),
))
def retry(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
    """Run the child again after it fails, up to `attempts` times in all."""
    return Retry(name, children[0], num_failures=params["attempts"])


@node("repeat", kind="decorator", category="decorators", params=(
    Param("times", "int", "How many successes to collect; -1 repeats until the child fails.", 2,
          minimum=-1, maximum=1_000_000, blackboard=False),
))
def repeat(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
    """Run the child again after it succeeds; fail as soon as it fails."""
    return Repeat(name, children[0], num_success=params["times"])


class SimTimeout(DecoratorTick, py_trees.decorators.Decorator):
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
def timeout(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
    """Fail the child (with reason "timeout") when it runs longer than `duration` sim seconds."""
    return SimTimeout(name, children[0], params["duration"], ctx)


class ForEach(py_trees.decorators.Decorator):
    """Run the child once per item of a list, writing each item to a blackboard key first."""

    def __init__(self, name: str, child: Any, ctx: EpisodeContext, params: dict[str, Any]):
        super().__init__(name=name, child=child)
        self.ctx, self.params = ctx, params
        self.items: list[Any] = []
        self.index = 0
        self.succeeded = self.failed = 0
        self.problem = ""

    def initialise(self) -> None:
        self.index, self.succeeded, self.failed, self.problem = 0, 0, 0, ""
        items = self.params["items"]
        if isinstance(items, BlackboardRef):
            items = self.ctx.blackboard.get(items.key, None)
        if not isinstance(items, list):
            self.problem = f"items must be a list (e.g. \"{{detections}}\"), got {type(items).__name__}"
            self.items = []
            return
        self.items = list(reversed(items)) if self.params["reverse"] else list(items)
        if self.items:
            self.ctx.blackboard.set(self.params["item"], self.items[0])

    def tick(self) -> Iterator[Behaviour]:
        """As a decorator ticks, except that an empty list (or no list) never runs the child."""
        if self.status != Status.RUNNING:
            self.initialise()
        if self.problem or not self.items:
            self.stop(self._verdict())
            yield self
            return
        yield from self.decorated.tick()
        status = self.update()
        if status != Status.RUNNING:
            self.stop(status)
        self.status = status
        yield self

    def update(self) -> Status:
        status = self.decorated.status
        if status not in (Status.SUCCESS, Status.FAILURE):
            self.feedback_message = f"item {self.index + 1} of {len(self.items)}"
            return Status.RUNNING
        if status == Status.SUCCESS:
            self.succeeded += 1
        else:
            self.failed += 1
            if self.params["on_failure"] == "stop":
                return Status.FAILURE
        self.index += 1
        if self.index >= len(self.items):
            return self._verdict()
        self.ctx.blackboard.set(self.params["item"], self.items[self.index])
        self.decorated.stop(Status.INVALID)  # the next tick runs it afresh, on the next item
        return Status.RUNNING

    def _verdict(self) -> Status:
        if self.problem:
            self.ctx.blackboard.set("failure", {"reason": str(FailureReason.BAD_PARAMETER), "node": self.name,
                                                "message": self.problem})
            return Status.FAILURE
        self.feedback_message = f"{self.succeeded} of {len(self.items)} succeeded"
        policy = self.params["succeed_if"]
        ok = (policy == "always" or (policy == "all" and self.failed == 0)
              or (policy == "any" and self.succeeded > 0))
        if not ok and not self.items:
            self.ctx.blackboard.set("failure", {"reason": str(FailureReason.MISSING_INPUT), "node": self.name,
                                                "message": "there were no items"})
        return Status.SUCCESS if ok else Status.FAILURE


@node("for_each", kind="decorator", category="decorators", params=(
    Param("items", "any", "The list to go through, e.g. \"{detections}\".", "{detections}", value_type="list"),
    Param("item", "str", "Blackboard key each item is written to before the child runs.", "item",
          blackboard=False, direction="out"),
    Param("reverse", "bool", "Go through the list from its end (detections: bottom to top).", False,
          blackboard=False),
    Param("on_failure", "str", "When the child fails on an item: continue with the next, or stop (and fail).",
          "continue", choices=("continue", "stop"), blackboard=False),
    Param("succeed_if", "str", "all: every item's run succeeded; any: at least one did; always.", "all",
          choices=("all", "any", "always"), blackboard=False),
))
def for_each(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
    """Run the child once for each item of a blackboard list, the item written to `item` first."""
    return ForEach(name, children[0], ctx, params)


def _status_decorator(type_name: str, cls: type, summary: str) -> None:
    lean = type(cls.__name__, (DecoratorTick, cls), {"__doc__": cls.__doc__, "__module__": __name__})

    def build(ctx: EpisodeContext, name: str, params: dict[str, Any], children: list[Behaviour]) -> Any:
        return lean(name=name, child=children[0])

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
