"""The base of every leaf that moves the robot: motions run in phases, one control tick at a time.

Subclass ``MotionBehaviour`` and return the phases from ``MotionBehaviour.phases``: each is a
name and a function that starts a ``handlebt.behaviours.motions.Motion`` (or returns ``None`` to skip the phase,
or raises ``PhaseFailure``). The behaviour is RUNNING while a motion runs, fails with a typed
reason when one fails, and holds the robot still when the tree interrupts it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any

from py_trees.common import Status

from handlebt.behaviours.motions import Motion, MotionState
from handlebt.behaviours.skill import Skill
from handlebt.executive.core.behaviour import FailureReason
from handlebt.executive.core.context import EpisodeContext

Phase = tuple[str, Callable[[], Motion | None]]


class PhaseFailure(Exception):
    """A phase cannot start: ``reason`` is one of the typed failure reasons."""

    def __init__(self, reason: FailureReason, message: str):
        super().__init__(message)
        self.reason = reason


class MotionBehaviour(Skill):
    """A leaf that runs its motion phases in order and succeeds when the last one is done."""

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self._pending: Iterator[Phase] = iter(())
        self._motion: Motion | None = None
        self._phase = ""
        self._failed: Status | None = None

    def phases(self) -> Iterable[Phase]:
        """The phases in order: a list, or a generator that decides the next once the last is done."""
        raise NotImplementedError

    @property
    def motion(self) -> Motion:
        """The motion running now (in ``monitor``, which is called only while one runs)."""
        if self._motion is None:
            raise RuntimeError(f"{self.name}: no motion is running")
        return self._motion

    def monitor(self) -> Status | None:
        """Checked every tick while a motion runs; return a status to end the behaviour early."""
        return None

    def finished(self) -> Status:
        """Called once the last phase is done; the behaviour's status (override to measure or record)."""
        return Status.SUCCESS

    def start(self) -> None:
        self._pending = iter(self.phases())
        self._motion = None
        self._phase = ""
        self._failed = None
        self._next_phase()

    def _next_phase(self) -> None:
        self._motion = None
        for name, begin in self._pending:
            self._phase = name
            try:
                motion = begin()
            except PhaseFailure as exc:
                self._failed = self.fail(exc.reason, f"{name}: {exc}")
                return
            if motion is not None:
                self._motion = motion
                return

    def step(self) -> Status:
        while self._failed is None and self._motion is not None:
            state = self._motion.step()
            if state == MotionState.FAILED:
                motion = self._motion
                reason = motion.reason or FailureReason.INTERNAL_ERROR
                return self.fail(reason, f"{self._phase}: {reason}: {motion.detail}")
            if state != MotionState.DONE:
                self.feedback_message = f"{self._phase} ({self._motion.elapsed:.1f} s)"
                return self.monitor() or Status.RUNNING
            self._next_phase()
        return self._failed or self.finished()

    def terminate(self, new_status: Status) -> None:
        motion = self._motion
        if new_status == Status.INVALID and motion is not None and not motion.finished:
            motion.stop()
        self._motion = None

