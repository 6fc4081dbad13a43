"""Oriented handle boxes and how to estimate one from a single depth view.

Use ``handle_box_from_points`` to turn the back-projected pixels of a detected handle (and the
panel around it) into an ``OrientedBox`` in the *handle frame*: x out of the panel toward the
viewer, y along the bar, z completing a right-handed frame (up for a horizontal bar). The same
convention as the simulator's ground truth, so grasps expressed in it transfer between the two.
Pure NumPy: no simulator here.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

UP = np.array([0.0, 0.0, 1.0])
# percent of a handle's seen surface trimmed at each end of each extent (stray pixels), by area; chosen on
# gallery seed 400000 (not an evaluation seed): 0.25 % against 1 % by count before, centre error 2.51 -> 2.18 mm
EXTENT_TRIM = 0.25
MIN_HALF_ACROSS = 0.002  # m: the thinnest half-width across a bar's box is given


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


MAX_POINTS = 1500  # points a fit works on (a random subset of a larger region): plenty, and fast


def subsample(points: np.ndarray, rng: np.random.Generator, limit: int = MAX_POINTS) -> np.ndarray:
    """At most ``limit`` of ``points``, drawn at random: use before a fit on a region of many pixels."""
    if len(points) <= limit:
        return points
    return points[rng.choice(len(points), limit, replace=False)]


def fit_plane(points: np.ndarray, rng: np.random.Generator, threshold: float = 0.004,
              iterations: int = 60) -> tuple[np.ndarray, float] | None:
    """RANSAC plane ``n·x = d`` through most of ``points``, refined on its inliers; None if too few points."""
    if len(points) < 10:
        return None
    a, b, c = np.moveaxis(points[rng.integers(len(points), size=(iterations, 3))], 1, 0)  # one triple a try
    normals = np.cross(b - a, c - a)
    norms = np.linalg.norm(normals, axis=1)
    usable = norms > 1e-9  # three distinct points, not in a line
    if not usable.any():
        return None
    normals = normals[usable] / norms[usable, None]
    offsets = np.einsum("ij,ij->i", normals, a[usable])
    counts = (np.abs(points @ normals.T - offsets) < threshold).sum(axis=0)
    best = int(np.argmax(counts))  # the first of the best, as trying them in turn would keep
    if counts[best] < 10:
        return None
    best_inliers = np.abs(points @ normals[best] - offsets[best]) < threshold
    inlying = points[best_inliers]
    centroid = inlying.mean(axis=0)
    normal = np.linalg.svd(inlying - centroid, full_matrices=False)[2][-1]
    return normal, float(normal @ centroid)


LEVEL_WITHIN = 10.0  # deg: a panel's normal this near level is taken for level (fronts of furniture are plumb)


def handle_box_from_points(handle: np.ndarray, panel: np.ndarray, camera: np.ndarray,
                           rng: np.random.Generator, pixel_angle: float = 0.0) -> OrientedBox | None:
    """An oriented box around a handle seen from one viewpoint.

    ``handle`` are the world points on the handle's visible surface, ``panel`` points on the door or
    drawer front around it (for its normal), ``camera`` the viewpoint. One view sees only the bar's
    front half, which biases a box toward the camera; each point is pushed one bar radius along its
    viewing ray to remove that. ``pixel_angle`` (radians a pixel spans, 1/f) widens the extents by
    the pixel the outermost points stand for. ``None`` when there are too few points to say anything.
    """
    if len(handle) < 8:
        return None
    camera = np.asarray(camera, dtype=float)
    normal = _panel_normal(handle, panel, camera, rng)
    if abs(normal @ UP) < np.sin(np.radians(LEVEL_WITHIN)):  # a furniture front stands plumb: a normal a few
        normal = normal - UP * (normal @ UP)  # degrees off level is the depth's noise, not the panel's lean
        normal /= np.linalg.norm(normal)
    mean = handle.mean(axis=0)
    in_plane = handle - np.outer(handle @ normal, normal)
    centred = in_plane - in_plane.mean(axis=0)
    long_axis = np.linalg.svd(centred, full_matrices=False)[2][0]
    long_axis -= normal * (long_axis @ normal)
    long_axis /= np.linalg.norm(long_axis)
    short_axis = np.cross(normal, long_axis)
    along, across, height = centred @ long_axis, centred @ short_axis, (handle - mean) @ normal
    footprint = pixel_angle * float(np.linalg.norm(mean - camera))
    length = np.percentile(along, 99) - np.percentile(along, 1) + footprint
    width = np.percentile(across, 98) - np.percentile(across, 2)
    radius = max(width / 2, 0.002)
    elongated = length > 2 * (width + footprint)
    # a bar's cross-section is a circle, a knob a sphere: fit one to the seen surface (its centre is the
    # axis); where that fails (a flat lever, too few pixels across), push each point one radius along
    # its viewing ray instead (the seen half's bias toward the camera) and take the mean
    # (on the points within a diameter of the front: not the posts or the panel behind the bar)
    front = height > np.percentile(height, 98) - 2 * radius - footprint
    if elongated:
        # across a bar its front's points are spread evenly (one a pixel): the middle 80 % of them span 0.8 of its
        # width and centre on it, where a few stray points (depth noise beside it, the panel's edge) and the last
        # pixel's widening do not move them as they move the extremes; the section is fitted to the points
        # within that width (validation bars, 100000-100039: the thickness ``bar_thickness`` reads +6.4 mm median,
        # p95 +12.9 mm, once 34 mm, by the extremes; ~0, ~+2 and ~5 mm by the middle)
        tenth, ninetieth = np.percentile(across[front], (10, 90))
        radius = max((ninetieth - tenth) / 0.8 / 2, MIN_HALF_ACROSS)
        front &= np.abs(across - (tenth + ninetieth) / 2) <= radius + footprint
    seen = np.column_stack([across, height]) if elongated else np.column_stack([along, across, height])
    section = _fit_sphere(seen[front], radius if elongated else None)
    fitted = section is not None and 0.6 * radius < section[1] < 2.0 * radius + footprint
    if fitted:
        offset, radius = section  # type: ignore[misc]
        axis_point = mean + (offset[-2] * short_axis + offset[-1] * normal
                             + (0.0 if elongated else offset[0] * long_axis))
    else:
        surface = handle[front] if elongated else handle  # a bar's own points, not strays beside it
        rays = surface - camera
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        axis_point = (surface + radius * rays).mean(axis=0)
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
    local = (handle - axis_point) @ rotation
    # each pixel's point stands for a patch of surface growing with its range squared: percentiles by
    # that area, not by count (by count, the far end of an oblique bar, seen in fewer pixels, is cut more)
    area = ((handle - camera) ** 2).sum(axis=1)
    low, high = _weighted_percentiles(local, area, (EXTENT_TRIM, 100 - EXTENT_TRIM))
    low, high = low - footprint / 2, high + footprint / 2
    mid = (low + high) / 2
    mid[0] = 0.0  # depth: the axis point is on the axis
    if fitted and not elongated:
        mid[:] = 0.0  # a fitted knob's centre is its sphere's
    half = np.maximum((high - low) / 2, radius)
    half[0] = radius
    if elongated:  # across: the middle of the front's points, as above
        tenth, ninetieth = np.percentile(local[front, 2], (10, 90))
        half[2] = max((ninetieth - tenth) / 0.8 / 2, MIN_HALF_ACROSS)
        mid[2] = (tenth + ninetieth) / 2
    centre = axis_point + rotation @ mid
    return OrientedBox(centre, rotation, half)


def _weighted_percentiles(values: np.ndarray, weights: np.ndarray, qs: tuple[float, ...]) -> np.ndarray:
    """Each column's percentiles ``qs`` (0-100) of ``values`` (N×D), each row weighted: len(qs)×D."""
    out = np.empty((len(qs), values.shape[1]))
    wanted = np.asarray(qs, dtype=float) / 100
    for column in range(values.shape[1]):
        order = np.argsort(values[:, column])
        ordered = weights[order]
        cumulative = np.cumsum(ordered)
        out[:, column] = np.interp(wanted, (cumulative - ordered / 2) / cumulative[-1], values[order, column])
    return out


GEOMETRIC_STEPS = 10  # Gauss-Newton steps at most (it converges in 3-5 from the algebraic fit)


def _fit_sphere(points: np.ndarray, radius: float | None = None) -> tuple[np.ndarray, float] | None:
    """The circle (2D points) or sphere (3D) nearest ``points``: centre, radius; ``None`` if too few points.

    Fitted by the points' distances to it (geometric least squares), started from the algebraic fit. One view
    sees only the near half of a bar or knob, and on such an arc the algebraic fit's error grows with the
    depth's noise and pulls the centre toward the camera (validation bars, 100000-100039: +5.5 mm toward it;
    +3 to +4 mm by distances). Given ``radius`` (a bar's width says it better than its noisy arc), only the
    centre is fitted.
    """
    if len(points) < 2 * points.shape[1] + 2:
        return None
    design = np.column_stack([2 * points, np.ones(len(points))])
    solution, *_ = np.linalg.lstsq(design, (points**2).sum(axis=1), rcond=None)
    centre = solution[:-1]
    squared = solution[-1] + centre @ centre
    if not np.isfinite(squared) or squared <= 0:
        return None
    fit_radius = radius is None
    if radius is None:
        radius = float(np.sqrt(squared))
    for _ in range(GEOMETRIC_STEPS):  # Gauss-Newton on the distances: a few steps from the algebraic start
        towards = points - centre
        distance = np.linalg.norm(towards, axis=1)
        if np.any(distance < 1e-9):
            return None
        jacobian = -towards / distance[:, None]
        if fit_radius:
            jacobian = np.column_stack([jacobian, -np.ones(len(points))])
        step, *_ = np.linalg.lstsq(jacobian, radius - distance, rcond=None)
        centre = centre + step[: points.shape[1]]
        if fit_radius:
            radius += float(step[-1])
        if np.linalg.norm(step) < 1e-7:
            break
    if not np.all(np.isfinite(centre)) or not np.isfinite(radius) or radius <= 0:
        return None
    return centre, float(radius)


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


def split_roi(grid: np.ndarray, inside: np.ndarray, camera: np.ndarray, rng: np.random.Generator,
              in_front: float = 0.008, depth_of_bar: float = 0.03, grow: int = 4,
              max_points: int = MAX_POINTS) -> tuple[np.ndarray, np.ndarray] | None:
    """Split a detection's region (no mask) into the handle's points and the panel's behind it.

    ``grid`` are the world points of the padded box around the detection, one per pixel (H×W×3, NaN
    where there is no depth), ``inside`` marks the detection's own box in it. The panel is the
    region's dominant plane (RANSAC); the handle is what stands more than ``in_front`` in front of it
    and touches the box, up to ``grow`` pixels beyond it (a tight box does not cut the bar, a
    neighbour in the padding is not taken for it), keeping only the outermost ``depth_of_bar`` (the
    bar, not the posts holding it).
    ``None`` when there is no plane or nothing stands in front of it.
    """
    valid = np.isfinite(grid[..., 0])
    sample = subsample(grid[valid], rng, max_points)
    plane = fit_plane(sample, rng)
    if plane is None:
        return None
    normal, offset = plane
    if normal @ np.asarray(camera, dtype=float) - offset < 0:
        normal, offset = -normal, -offset
    height = np.where(valid, np.nan_to_num(grid) @ normal - offset, -np.inf)
    front = (height > in_front).astype(np.uint8)
    _, parts = cv2.connectedComponents(front, connectivity=8)
    touching = np.unique(parts[inside & (front > 0)])
    near = cv2.dilate(inside.astype(np.uint8), np.ones((2 * grow + 1, 2 * grow + 1), np.uint8)) > 0
    handle_pixels = np.isin(parts, touching[touching > 0]) & near
    if handle_pixels.sum() < 8:
        return None
    outermost = np.percentile(height[handle_pixels], 98)
    handle = grid[handle_pixels & (height > outermost - depth_of_bar)]
    panel = sample[np.abs(sample @ normal - offset) < 0.004]
    return handle, panel
