"""py_trees' tick for leaves and decorators, less its per-tick overhead.

A tree ticks once per control step, and py_trees' ``Behaviour.tick`` and ``Decorator.tick`` spend more
on bookkeeping than a typical leaf's update does: each formats a debug message whether or not debug
logging is on, and checks the new status by building ``list(Status)`` (an enum scan, ~1.4 µs). Mix
``LeafTick`` into a leaf class, or ``DecoratorTick`` into a decorator class (before the py_trees
base), to tick the same way without them: the same calls in the same order (``initialise`` when not
RUNNING, ``update``, ``stop`` when the status is final) and the same nodes yielded.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from py_trees.common import Status


def _settle(node: Any, new_status: Any) -> None:
    """What both ticks do after ``update``: refuse a non-status, stop on a final one, record it."""
    if not isinstance(new_status, Status):
        node.logger.error(f"A behaviour returned an invalid status, setting to INVALID [{new_status}][{node.name}]")
        new_status = Status.INVALID
    if new_status != Status.RUNNING:
        node.stop(new_status)
    node.status = new_status


class LeafTick:
    """``Behaviour.tick`` for a leaf, without the per-tick debug message and enum scan."""

    def tick(self: Any) -> Iterator[Any]:
        if self.status != Status.RUNNING:
            self.initialise()
        _settle(self, self.update())
        yield self


class DecoratorTick:
    """``Decorator.tick``: tick the child, then this node, without the per-tick debug message and enum scan."""

    def tick(self: Any) -> Iterator[Any]:
        if self.status != Status.RUNNING:
            self.initialise()
        yield from self.decorated.tick()
        _settle(self, self.update())
        yield self
