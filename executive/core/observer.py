"""Observers of a running tree: called after every tick and at the end of each episode.

Subclass ``Observer`` to watch episodes without changing them (the rerun recorder, a progress
line, a Groot2 logger), as BehaviorTree.CPP's ``StatusChangeLogger`` or py_trees' visitors do. Pass
observers to ``handlebt.executive.core.runner.run_episode``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import py_trees

from handlebt.executive.core.context import EpisodeContext

if TYPE_CHECKING:
    from handlebt.executive.core.runner import EpisodeResult


@dataclass
class TickInfo:
    """What an observer sees after a tick: the py_trees tree, the episode's context, its index in the run,
    and the world itself (an observer may read the simulator's truth to record it; a skill may not)."""

    tree: py_trees.trees.BehaviourTree
    ctx: EpisodeContext
    episode: int
    world: Any


class Observer:
    """Watches episodes; override what you need. Observers must not change the tree or the world."""

    def tick(self, info: TickInfo) -> None:
        """After every tick of the tree (the first tick of an episode included)."""

    def episode_end(self, result: EpisodeResult) -> None:
        """Once an episode has ended, with its result."""

    def close(self) -> None:
        """After the run (or when it is interrupted): write out whatever is buffered."""


