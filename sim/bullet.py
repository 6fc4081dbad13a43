"""Import PyBullet without its banner (``--json`` output must stay parseable, ``validate`` quiet).

Use ``from handlebt.sim.bullet import p`` everywhere in ``sim`` instead of ``import pybullet``.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys


@contextlib.contextmanager
def _redirected(fds: tuple[int, ...], target_fd: int):
    """Point the C-level file descriptors ``fds`` at ``target_fd`` for the duration."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(fd) for fd in fds]
    try:
        for fd in fds:
            os.dup2(target_fd, fd)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)  # C's buffers may still hold text meant for the redirected fds
        for fd, copy in zip(fds, saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


_devnull = os.open(os.devnull, os.O_WRONLY)
with _redirected((1, 2), _devnull):  # the "pybullet build time" banner
    import pybullet as p
os.close(_devnull)


def connect(gui: bool = False) -> int:
    """A new physics client (DIRECT unless ``gui``); anything PyBullet prints goes to stderr."""
    with _redirected((1,), 2):
        return p.connect(p.GUI if gui else p.DIRECT)
