"""The base of every leaf that moves the robot: motions run in phases, one control tick at a time.

Subclass :class:`MotionBehaviour` and return the phases from :meth:`MotionBehaviour.phases`: each is a
name and a function that starts a :class:`sim.motion.Motion` (or returns ``None`` to skip the phase,
or raises :class:`PhaseFailure`). The behaviour is RUNNING while a motion runs, fails with a typed
reason when one fails, and holds the robot still when the tree interrupts it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

from py_trees.common import Status

from executive.behaviour import TIMEOUT, UNREACHABLE, Action
from sim.motion import DONE, FAILED, Motion

Phase = tuple[str, Callable[[], Motion | None]]


class PhaseFailure(Exception):
    """A phase cannot start: ``reason`` is one of the typed failure reasons."""

    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason


_MOTION_REASONS = {"unreachable": UNREACHABLE, "timeout": TIMEOUT}


class MotionBehaviour(Action):
    """A leaf that runs its motion phases in order and succeeds when the last one is done."""

    def phases(self) -> list[Phase]:
        raise NotImplementedError

    def monitor(self) -> Status | None:
        """Checked every tick while a motion runs; return a status to end the behaviour early."""
        return None

    def start(self) -> None:
        self._pending: Iterator[Phase] = iter(self.phases())
        self._motion: Motion | None = None
        self._phase = ""
        self._failed: Status | None = None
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
            if state == FAILED:
                kind = self._motion.reason.split(":", 1)[0]
                return self.fail(_MOTION_REASONS.get(kind, kind), f"{self._phase}: {self._motion.reason}")
            if state != DONE:
                self.feedback_message = f"{self._phase} ({self._motion.elapsed:.1f} s)"
                return self.monitor() or Status.RUNNING
            self._next_phase()
        return self._failed or Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        motion = getattr(self, "_motion", None)
        if new_status == Status.INVALID and motion is not None and motion.state not in (DONE, FAILED):
            motion.stop()
        self._motion = None

