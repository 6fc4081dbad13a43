"""The executive: the engine that runs behaviour trees (``core``), and the programs built on it.

``core`` is the engine and imports none of the other layers. Beside it are the programs, which may
use everything: ``cli`` (the ``handlebt`` command, one module per verb), ``learning`` (collecting
rollouts, fitting grasp models, training the detector), ``bench`` (the benchmarks behind the docs' results
figures), ``observers`` (the rerun recorder, progress) and ``simulation`` (the PyBullet world as the
programs build and validate it).
"""

if __name__ != "handlebt.executive":  # one name per module: a second name would load a second registry
    raise ImportError(f"import handlebt.executive, not {__name__}: handlebt's layers install under handlebt only")
