"""The base class for leaf behaviours: parameters resolved at tick time and typed failures.

Subclass ``Action`` for any leaf node. Implement ``start()`` (once when the node begins) and
``step()`` (every tick, returning a status); return ``self.fail(reason, message)`` on failure so
recovery branches and the summary can read ``failure.reason`` from the blackboard.
"""

from __future__ import annotations

import traceback
from enum import StrEnum
from pathlib import Path
from typing import Any, ClassVar

import py_trees
from py_trees.common import Status

from handlebt.executive.core.context import EpisodeContext
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.params import BlackboardRef, Param
from handlebt.executive.core.ticking import LeafTick


class FailureReason(StrEnum):
    """Typed failure reasons a tree can branch on (``condition: {key: failure.reason, ...}``)."""

    NO_DETECTION = "no_detection"
    UNREACHABLE = "unreachable"
    MISSED = "missed"
    SLIPPED = "slipped"
    TIMEOUT = "timeout"
    NOT_OPENED = "not_opened"
    NO_PATH = "no_path"  # no way for the base across the floor it has mapped to where it must stand
    NO_HINGE = "no_hinge"  # the skill works round a door's hinge, and the robot estimated none for this handle
    COLLISION = "collision"  # the arm felt unexpected contact (its joints' torque residual) and stopped
    DRIVER_ERROR = "driver_error"  # the robot's driver refused a command with its own error (not a bug of ours)
    NO_FRAME = "no_frame"  # no fresh camera frame came in time: the driver dropped them, or handed over stale ones
    FT_SATURATED = "ft_saturated"  # the wrist sensor read the end of its range: the force on the hand is unknown
    BAD_PARAMETER = "bad_parameter"
    MISSING_INPUT = "missing_input"
    CONDITION_FALSE = "condition_false"
    SCRIPTED = "scripted"  # a `failure` node
    EPISODE_TIMEOUT = "episode_timeout"  # the runner's sim-time limit
    INTERNAL_ERROR = "internal_error"  # a behaviour raised: a bug, reported as a failure with where it happened


def bug(exc: BaseException) -> str:
    """An exception raised by a behaviour's own code, as a failure's message: its type, text and the file and line
    it was raised at (the innermost frame)."""
    where = traceback.extract_tb(exc.__traceback__)[-1]
    return f"{type(exc).__name__}: {exc} (at {Path(where.filename).name}:{where.lineno})"


class ParameterError(Exception):
    """A parameter read from the blackboard is missing or of the wrong kind."""


class Action(LeafTick, py_trees.behaviour.Behaviour):
    """A leaf node built from validated parameters and an ``EpisodeContext``."""

    declared_params: ClassVar[dict[str, Param]] = {}
    expected_errors: ClassVar[tuple[tuple[type[Exception], FailureReason], ...]] = ()
    """Exceptions that are no bug of the node's (a robot driver's own error, say): raised from ``start()`` or
    ``step()``, each fails the node with its reason instead of ``internal_error``, after ``halt()``."""

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name=name)
        self.params = params
        self.ctx = ctx
        self._start_error: tuple[FailureReason, str] | None = None  # why start() failed: the episode fails so

    @property
    def robot(self) -> Any:
        """The robot interface the skill senses and acts through (see ``handlebt.behaviours.robot``)."""
        return self.ctx.robot

    def param(self, key: str) -> Any:
        """The parameter's value, read from the blackboard when written as ``"{key}"``."""
        value = self.params[key]
        if not isinstance(value, BlackboardRef):
            return value
        if not self.ctx.blackboard.exists(value.key):
            raise ParameterError(f"parameter {key!r} refers to blackboard key {value.key!r}, which is not set")
        raw = self.ctx.blackboard.get(value.key)
        declared = self.declared_params.get(key)
        if declared is None:
            return raw
        checked, problem = declared.check(raw)
        if problem:
            raise ParameterError(f"from blackboard {value}: {problem}")
        return checked

    def fail(self, reason: FailureReason, message: str) -> Status:
        """Record a typed failure on the blackboard and return FAILURE."""
        self.feedback_message = f"{reason}: {message}"
        self.ctx.blackboard.set("failure", {"reason": str(reason), "node": self.name, "message": message})
        self.ctx.record.events.append(f"{self.name}: {reason}: {message}")
        return Status.FAILURE

    def start(self) -> None:
        """Called when the node starts running; override to read parameters and send commands."""

    def halt(self) -> None:
        """Called when one of ``expected_errors`` ends the node; override to leave what it drives at rest."""

    def _expected(self, exc: Exception) -> FailureReason | None:
        reason = next((reason for kind, reason in self.expected_errors if isinstance(exc, kind)), None)
        if reason is not None:
            self.halt()
        return reason

    def step(self) -> Status:
        """Called every tick while the node runs; override to return RUNNING, SUCCESS or FAILURE."""
        return Status.SUCCESS

    def initialise(self) -> None:
        self.feedback_message = ""
        self._start_error = None
        try:
            self.start()
        except ParameterError as exc:
            self._start_error = (FailureReason.BAD_PARAMETER, str(exc))
        except InputError:
            raise
        except Exception as exc:  # a bug, not a bad parameter: named as one, with where it happened
            reason = self._expected(exc)
            self._start_error = ((reason, str(exc)) if reason is not None
                                 else (FailureReason.INTERNAL_ERROR, f"{bug(exc)} while starting"))

    def update(self) -> Status:
        if self._start_error is not None:
            return self.fail(*self._start_error)
        try:
            return self.step()
        except ParameterError as exc:
            return self.fail(FailureReason.BAD_PARAMETER, str(exc))
        except InputError:
            raise  # bad input (a malformed model file) stops the run with its location
        except Exception as exc:  # a bug must end the episode with a reason, not take the run down
            reason = self._expected(exc)
            return self.fail(reason, str(exc)) if reason is not None else self.fail(FailureReason.INTERNAL_ERROR,
                                                                                     bug(exc))
