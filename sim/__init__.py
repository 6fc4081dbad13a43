"""The PyBullet world: scenes with drawers and doors, a mobile manipulator, camera and probes.

Nothing here knows about behaviour trees.
"""
