"""Seed splits: which scenes train a model, which choose its settings, which report how good it is.

Use ``seeds`` wherever episodes are drawn for learning or for a reported figure (``bench paper``,
``train --rounds``, ``run --learn`` from ``bench paper``, the fault and speed benches): training,
validation and test seeds come from ranges that never overlap, and each experiment takes its own
block inside a range (``replicate`` k takes the k-th), so replications share no scene either.
Settings are chosen on ``validation``; ``test`` rows are reported and used for nothing else.
"""

from __future__ import annotations

from enum import StrEnum


class Split(StrEnum):
    TRAINING = "training"
    VALIDATION = "validation"
    TEST = "test"


RANGES: dict[Split, range] = {
    Split.TRAINING: range(0, 100_000),
    Split.VALIDATION: range(100_000, 200_000),
    Split.TEST: range(200_000, 300_000),
}
BLOCK = 10_000
"""Seeds per experiment inside a split: replicate k of an experiment uses the k-th block."""
REPLICATES = len(RANGES[Split.TRAINING]) // BLOCK


def seeds(split: Split, count: int, replicate: int = 0, offset: int = 0) -> list[int]:
    """``count`` seeds of ``split`` for replicate ``replicate``, from ``offset`` within its block.

    An experiment with several phases (training rounds, say) gives each phase its own ``offset`` so
    that no two phases share a scene. ValueError when the block cannot hold them.
    """
    if not 0 <= replicate < REPLICATES:
        raise ValueError(f"replicate must be in [0, {REPLICATES}), got {replicate}")
    if offset < 0 or offset + count > BLOCK:
        raise ValueError(f"{count} seeds from offset {offset} do not fit a block of {BLOCK}")
    start = RANGES[Split(split)].start + replicate * BLOCK + offset
    return list(range(start, start + count))


def split_of(seed: int) -> Split | None:
    """The split a seed belongs to (None above the last range)."""
    return next((split for split, span in RANGES.items() if seed in span), None)
