"""Where a fixture stands: a planar pose, and its own frame's points and directions in the world's.

Use these wherever a fixture's geometry, written in its own frame (``handlebt.sim.scenes``, ``handlebt.sim.doors``),
is placed in a room (``handlebt.sim.kitchen``).
"""

from __future__ import annotations

import numpy as np

Pose2D = tuple[float, float, float]
"""Where a fixture stands in the world: x, y (m) and yaw (rad) of its own frame, in which the robot's side of it
faces -x (a scene alone stands at the origin, the robot facing it from there)."""

ORIGIN: Pose2D = (0.0, 0.0, 0.0)


def placed(pose: Pose2D, point) -> np.ndarray:
    """A point of a fixture's own frame, in the world's."""
    x, y, yaw = pose
    c, s = np.cos(yaw), np.sin(yaw)
    px, py, pz = (float(v) for v in point)
    return np.array([x + c * px - s * py, y + s * px + c * py, pz])


def turned(pose: Pose2D, vector) -> np.ndarray:
    """A direction of a fixture's own frame, in the world's."""
    return placed((0.0, 0.0, pose[2]), vector)
