"""The shipped detector weights' recipe: which frames train it, how long, and which scenes evaluate it.

Kept apart from the training code so that the CLI can state its defaults without importing torch.
"""

from executive.learning.splits import BLOCK

TRAIN_SEED, EVAL_SEED = 1, 100_000  # gallery scenes: training and evaluation never share a seed
FRAMES, STEPS = 8000, 12000  # rendered gallery frames; batches of 32 random crops
ROBOT_VIEWS = 2000  # frames from the robot's own camera in its own scenes (training-split seeds only)
ROBOT_VIEW_OFFSET = 5000  # where in the training split's first block those scenes start
MAX_ROBOT_VIEWS = BLOCK - ROBOT_VIEW_OFFSET  # the seeds left in that block
