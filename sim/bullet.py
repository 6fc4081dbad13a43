"""Import PyBullet without its banner (``--json`` output must stay parseable, ``validate`` quiet).

Use ``from sim.bullet import p`` everywhere in ``sim`` instead of ``import pybullet``.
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


_idle: dict[int, list[int]] = {}  # per process: DIRECT clients whose world was closed, ready for another


def acquire(gui: bool = False) -> int:
    """A physics client for a new world: one this process closed before, reset (its meshes stay in PyBullet's
    file cache), else a new one. A GUI client is always new."""
    idle = _idle.get(os.getpid(), [])
    while idle and not gui:
        client = idle.pop()
        if p.isConnected(client):
            p.resetSimulation(physicsClientId=client)
            return client
    return connect(gui)


def release(client: int, gui: bool = False) -> None:
    """Hand a closed world's client back for the next world of this process (a GUI client is disconnected)."""
    if not p.isConnected(client):
        return
    if gui:
        p.disconnect(client)
    else:
        _idle.setdefault(os.getpid(), []).append(client)
