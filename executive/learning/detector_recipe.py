"""The shipped detector weights' recipe: which frames train it, how long, and which scenes evaluate it.

Kept apart from the training code so that the CLI can state its defaults without importing torch.
"""

TRAIN_SEED, EVAL_SEED = 1, 100_000  # training and evaluation scenes never share a seed
FRAMES, STEPS = 5000, 6000  # rendered frames, batches of 32 random crops
