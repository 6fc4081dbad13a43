"""Unit quaternions (x, y, z, w, as PyBullet and scipy order them) in plain numpy, for the control loop.

Use these where a rotation is composed or interpolated every control step or IK iteration: scipy's
``Rotation`` does the same arithmetic with ~30 µs of checking per call, which at thousands of calls an
episode was a sixth of its time. Elsewhere scipy's ``Rotation`` reads better.
"""

from __future__ import annotations

import math

import numpy as np


def length(vector: np.ndarray) -> float:
    """A float vector's Euclidean length: ``np.linalg.norm``'s result bit for bit (the same dot product and
    square root), without its ~2 µs of argument handling; for vectors the control loop measures every step."""
    return math.sqrt(vector.dot(vector))


def multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation ``a`` after ``b`` (the Hamilton product a·b)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz])


def inverse(q: np.ndarray) -> np.ndarray:
    """The opposite rotation of a unit quaternion."""
    return np.array([-q[0], -q[1], -q[2], q[3]])


def to_rotvec(q: np.ndarray) -> np.ndarray:
    """The rotation vector (axis × angle in radians, angle ≤ π) of a unit quaternion."""
    q = q if q[3] >= 0 else -q
    sine = length(q[:3])
    angle = 2.0 * np.arctan2(sine, q[3])
    scale = angle / sine if sine > 1e-12 else 2.0  # small angles: 2·v (the limit of angle/sin(angle/2))
    return q[:3] * scale


def from_rotvec(rotvec: np.ndarray) -> np.ndarray:
    """The unit quaternion of a rotation vector."""
    angle = length(np.asarray(rotvec, dtype=float))
    scale = np.sin(angle / 2) / angle if angle > 1e-12 else 0.5
    return np.array([*(np.asarray(rotvec) * scale), np.cos(angle / 2)])


def rotate(q: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``vector`` turned by the unit quaternion ``q``."""
    u, w = q[:3], q[3]
    t = 2.0 * np.cross(u, vector)
    return vector + w * t + np.cross(u, t)


def slerp(a: np.ndarray, b: np.ndarray, fraction: float) -> np.ndarray:
    """The rotation ``fraction`` (0 to 1) of the shortest way from ``a`` to ``b``."""
    step = multiply(b, inverse(a))
    return multiply(from_rotvec(to_rotvec(step) * fraction), a)
