"""Pace a run on the wall clock, so that a person (Groot2, a live rerun viewer) can watch it.

Use ``Pacer`` as an observer: after each tick it sleeps until the wall clock has caught up with
simulation time divided by ``factor`` (1: real time, 2: twice as fast). Outcomes do not change; the
simulation only waits.
"""

from __future__ import annotations

import time

from handlebt.executive.core.observer import Observer, TickInfo


class Pacer(Observer):
    """Holds simulation time to ``factor`` × the wall clock."""

    def __init__(self, factor: float):
        if factor <= 0:
            raise ValueError("the pace factor must be positive")
        self.factor = factor
        self._episode: int | None = None
        self._start = 0.0

    def tick(self, info: TickInfo) -> None:
        if info.episode != self._episode:
            self._episode, self._start = info.episode, time.perf_counter() - info.ctx.clock.now / self.factor
        ahead = self._start + info.ctx.clock.now / self.factor - time.perf_counter()
        if ahead > 0:
            time.sleep(ahead)
