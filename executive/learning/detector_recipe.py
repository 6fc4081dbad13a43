"""The shipped detector weights' recipe: which frames train it, how long, and which scenes evaluate it.

Kept apart from the training code so that the CLI can state its defaults without importing torch.
"""

from handlebt.executive.learning.splits import BLOCK, Split, seeds

TRAIN_SEED, EVAL_SEED = 1, 100_000  # gallery scenes: training and evaluation never share a seed
FRAMES, STEPS = 8000, 24000  # rendered gallery frames; batches of 32 random crops
# The shipped dense network: a fresh one trained so on ideal frames (`--sensors ideal`, 0.2's weights), then
# trained on for ADAPT_STEPS on realistic frames (`--init` those weights), the refiner trained over it afresh.
ADAPT_STEPS = 6000
WIDTH = 8  # the dense network's first layer's channels (its deeper layers have 2, 4 and 6 times as many)
ROBOT_VIEWS = 2000  # frames from the robot's own camera in its own scenes (training-split seeds only)
ROBOT_VIEW_OFFSET = 5000  # where in the training split's first block those scenes start

# The optional second stage (models/refiner.py): trained on the dense network's candidates in frames it
# never saw, gallery frames of their own seed and robot views of training scenes after the dense network's.
REFINER_SEED = TRAIN_SEED + 1
REFINER_FRAMES, REFINER_STEPS = 14000, 6000  # gallery frames; batches of 256 candidates
REFINER_ROBOT_VIEWS = 3000
REFINER_ROBOT_VIEW_OFFSET = 7000
MAX_ROBOT_VIEWS = REFINER_ROBOT_VIEW_OFFSET - ROBOT_VIEW_OFFSET  # the dense network's, up to the refiner's
MAX_REFINER_ROBOT_VIEWS = BLOCK - REFINER_ROBOT_VIEW_OFFSET  # the seeds left in that block


def robot_view_seeds(count: int, refiner: bool = False) -> list[int]:
    """The training scenes whose robot views train the dense network (or, ``refiner``, its second stage):
    ``count`` of them, the refiner's after every one the dense network may take, so it never trains on frames
    the network learned. ValueError past the recipe's maximum."""
    most, offset = (MAX_REFINER_ROBOT_VIEWS, REFINER_ROBOT_VIEW_OFFSET) if refiner else (MAX_ROBOT_VIEWS,
                                                                                          ROBOT_VIEW_OFFSET)
    if count > most:
        raise ValueError(f"at most {most} robot views for the {'refiner' if refiner else 'dense network'} (the "
                         f"training block's seeds left), got {count}")
    return seeds(Split.TRAINING, count, offset=offset)
