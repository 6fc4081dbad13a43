"""Import PyBullet without its banner on stdout (``--json`` output must stay parseable).

Use ``from sim.bullet import p`` everywhere in ``sim`` instead of ``import pybullet``.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys


@contextlib.contextmanager
def _stdout_to_stderr():
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        os.dup2(2, 1)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)  # C's stdout buffer holds the banner until flushed
        os.dup2(saved, 1)
        os.close(saved)


with _stdout_to_stderr():
    import pybullet as p


def connect(gui: bool = False) -> int:
    """A new physics client (DIRECT unless ``gui``); PyBullet's banner goes to stderr."""
    with _stdout_to_stderr():
        return p.connect(p.GUI if gui else p.DIRECT)
