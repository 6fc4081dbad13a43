"""Oriented handle boxes and how to estimate one from a single depth view.

Use :func:`handle_box_from_points` to turn the back-projected pixels of a detected handle (and the
panel around it) into an :class:`OrientedBox` in the *handle frame*: x out of the panel toward the
viewer, y along the bar, z completing a right-handed frame (up for a horizontal bar). The same
convention as the simulator's ground truth, so grasps expressed in it transfer between the two.
Pure NumPy: no simulator here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

UP = np.array([0.0, 0.0, 1.0])


@dataclass
class OrientedBox:
    """A box: centre, rotation (box frame → world; columns are its axes) and half extents (m)."""

    centre: np.ndarray
    rotation: np.ndarray
    half_extents: np.ndarray

    def to_world(self, local) -> np.ndarray:
        return self.centre + self.rotation @ np.asarray(local, dtype=float)

    def to_local(self, world) -> np.ndarray:
        return self.rotation.T @ (np.asarray(world, dtype=float) - self.centre)

    def as_dict(self) -> dict[str, list]:
        """Plain lists, for the blackboard, JSON and recordings."""
        return {"centre": self.centre.tolist(), "rotation": self.rotation.tolist(),
                "half_extents": self.half_extents.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> OrientedBox:
        return cls(np.asarray(data["centre"], dtype=float), np.asarray(data["rotation"], dtype=float),
                   np.asarray(data["half_extents"], dtype=float))


def fit_plane(points: np.ndarray, rng: np.random.Generator, threshold: float = 0.004,
              iterations: int = 60) -> tuple[np.ndarray, float] | None:
    """RANSAC plane ``n·x = d`` through most of ``points``, refined on its inliers; None if too few points."""
    if len(points) < 10:
        return None
    best_inliers = None
    for _ in range(iterations):
        a, b, c = points[rng.choice(len(points), 3, replace=False)]
        normal = np.cross(b - a, c - a)
        norm = np.linalg.norm(normal)
        if norm < 1e-9:
            continue
        normal /= norm
        inliers = np.abs(points @ normal - normal @ a) < threshold
        if best_inliers is None or inliers.sum() > best_inliers.sum():
            best_inliers = inliers
    if best_inliers is None or best_inliers.sum() < 10:
        return None
    inlying = points[best_inliers]
    centroid = inlying.mean(axis=0)
    normal = np.linalg.svd(inlying - centroid, full_matrices=False)[2][-1]
    return normal, float(normal @ centroid)


def handle_box_from_points(handle: np.ndarray, panel: np.ndarray, camera: np.ndarray,
                           rng: np.random.Generator) -> OrientedBox | None:
    """An oriented box around a handle seen from one viewpoint.

    ``handle`` are the world points on the handle's visible surface, ``panel`` points on the door or
    drawer front around it (for its normal), ``camera`` the viewpoint. One view sees only the bar's
    front half, which biases a box toward the camera; each point is pushed one bar radius along its
    viewing ray to remove that. ``None`` when there are too few points to say anything.
    """
    if len(handle) < 8:
        return None
    camera = np.asarray(camera, dtype=float)
    normal = _panel_normal(handle, panel, camera, rng)
    in_plane = handle - np.outer(handle @ normal, normal)
    centred = in_plane - in_plane.mean(axis=0)
    long_axis = np.linalg.svd(centred, full_matrices=False)[2][0]
    long_axis -= normal * (long_axis @ normal)
    long_axis /= np.linalg.norm(long_axis)
    short_axis = np.cross(normal, long_axis)
    along = centred @ long_axis
    across = centred @ short_axis
    length = np.percentile(along, 99) - np.percentile(along, 1)
    width = np.percentile(across, 98) - np.percentile(across, 2)
    radius = max(width / 2, 0.002)
    rays = handle - camera
    rays /= np.linalg.norm(rays, axis=1, keepdims=True)
    corrected = handle + radius * rays
    elongated = length > 2 * width
    x_axis = normal
    if elongated and abs(long_axis @ UP) > 0.7:  # a vertical bar: y runs up along it
        y_axis = long_axis if long_axis @ UP > 0 else -long_axis
        z_axis = np.cross(x_axis, y_axis)
    else:  # a horizontal bar (or a knob): z points up
        z_axis = UP - x_axis * (UP @ x_axis)
        if np.linalg.norm(z_axis) < 1e-6:
            z_axis = short_axis
        z_axis /= np.linalg.norm(z_axis)
        y_axis = np.cross(z_axis, x_axis)
    rotation = np.column_stack([x_axis, y_axis, z_axis])
    local = (corrected - corrected.mean(axis=0)) @ rotation
    low, high = np.percentile(local, 1, axis=0), np.percentile(local, 99, axis=0)
    mid = (low + high) / 2
    mid[0] = 0.0  # depth: the corrected points' mean is the bar's axis
    centre = corrected.mean(axis=0) + rotation @ mid
    half = np.maximum((high - low) / 2, radius)
    half[0] = radius
    return OrientedBox(centre, rotation, half)


def _panel_normal(handle: np.ndarray, panel: np.ndarray, camera: np.ndarray,
                  rng: np.random.Generator) -> np.ndarray:
    """The panel's normal, pointing toward the camera; the handle's own flattest direction without a panel."""
    plane = fit_plane(panel, rng) if len(panel) else None
    if plane is None:
        plane = (np.linalg.svd(handle - handle.mean(axis=0), full_matrices=False)[2][-1], 0.0)
    normal = plane[0]
    if normal @ (camera - handle.mean(axis=0)) < 0:
        normal = -normal
    return normal / np.linalg.norm(normal)


def split_roi(points: np.ndarray, camera: np.ndarray, rng: np.random.Generator,
              in_front: float = 0.008, depth_of_bar: float = 0.03) -> tuple[np.ndarray, np.ndarray] | None:
    """Split the points of a detection's region (no mask) into the handle's and the panel's behind it.

    The panel is the dominant plane (RANSAC); the handle is what stands more than ``in_front`` in
    front of it, keeping only the outermost ``depth_of_bar`` (the bar, not the posts holding it).
    ``None`` when there is no plane or nothing stands in front of it.
    """
    plane = fit_plane(points, rng)
    if plane is None:
        return None
    normal, offset = plane
    if normal @ np.asarray(camera, dtype=float) - offset < 0:
        normal, offset = -normal, -offset
    height = points @ normal - offset
    panel = points[np.abs(height) < 0.004]
    front = height > in_front
    if front.sum() < 8:
        return None
    outermost = np.percentile(height[front], 98)
    handle = points[front & (height > outermost - depth_of_bar)]
    return handle, panel
