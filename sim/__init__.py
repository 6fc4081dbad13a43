"""The PyBullet world: scenes with drawers and doors, a mobile manipulator, camera and probes.

Nothing here knows about behaviour trees.
"""

if __name__ != "handlebt.sim":  # one name per module: a second name would load a second registry
    raise ImportError(f"import handlebt.sim, not {__name__}: handlebt's layers install under handlebt only")
