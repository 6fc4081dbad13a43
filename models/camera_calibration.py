"""A camera's pose corrected from views of the robot's own body: depth where its model says its arm is.

Use ``fit_camera_correction`` when a robot can see its own arm and knows where the arm is (its kinematic model
at its joint readings): each view pairs the depth the camera measured with the depth a render of the robot's
model from the camera's believed pose predicts. Where the believed pose is wrong by a few millimetres or tenths
of a degree, the measured surface sits off the predicted one by as much; the correction is the rigid motion, in
the camera's frame, that lays the one on the other over every view (point-to-plane ICP with projective
association, as in KinectFusion's tracking: Newcombe et al. 2011, "KinectFusion: real-time dense surface mapping
and tracking"). This is hand-eye self-calibration as robots do it against their own arm (Pradeep, Konolige &
Berger 2010, "Calibrating a multi-arm multi-sensor robot: a bundle adjustment approach"). Pure NumPy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

INTERIOR = 2  # px: only pixels this far inside the predicted silhouette are matched (edges read worst)
MATCH_WITHIN = 0.02  # m: a measured point this far off the predicted surface, or farther, is another surface
ROBUST_SCALE = 0.003  # m: residuals beyond this are down-weighted (Huber): the depth's noise at a metre is ~2 mm
STEPS = 30  # Gauss-Newton steps at most; it stops earlier once a step moves less than ``CONVERGED``
CONVERGED = 1e-6  # m (or rad) of one step's motion


@dataclass(frozen=True)
class SelfView:
    """One view of the robot's own body: the ``measured`` depth (m, along the optical axis, H×W; no reading:
    ``inf`` or 0) through the camera's ``intrinsics`` (3×3), the ``predicted`` depth of its model rendered from the
    believed pose through ``predicted_intrinsics`` (the renderer's, where its pixel grid differs), and where that
    render shows the robot (``mask``, H×W bool)."""

    measured: np.ndarray
    predicted: np.ndarray
    mask: np.ndarray
    intrinsics: np.ndarray
    predicted_intrinsics: np.ndarray | None = None

    @property
    def model_intrinsics(self) -> np.ndarray:
        return self.intrinsics if self.predicted_intrinsics is None else self.predicted_intrinsics


@dataclass(frozen=True)
class CameraCorrection:
    """The camera's pose, corrected: its calibrated pose is the believed one times ``transform`` (4×4, in the
    believed camera's frame). ``points`` were matched over ``views`` views, their surfaces ``rms`` (m) apart
    after it (the depth's noise: a metre away, ~2 mm)."""

    transform: np.ndarray
    points: int
    views: int
    rms: float

    @property
    def shift(self) -> float:
        """How far the correction moves the camera (m)."""
        return float(np.linalg.norm(self.transform[:3, 3]))

    @property
    def turn(self) -> float:
        """How far it turns the camera (deg)."""
        cosine = (np.trace(self.transform[:3, :3]) - 1) / 2
        return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))


def fit_camera_correction(views: Sequence[SelfView]) -> CameraCorrection:
    """The rigid correction of the believed camera pose that best lays each measured surface on the predicted one.

    ValueError when the views hold too few matched points to fix six degrees of freedom (the arm out of view,
    or nearer than the camera reads)."""
    models = [_model_surface(view) for view in views]
    measured = [_measured_points(view) for view in views]
    transform = np.eye(4)
    used, rms = 0, float("nan")
    for _ in range(STEPS):
        rows, residuals = [], []
        for (points, normals, index), (observed, view) in zip(models, zip(measured, views, strict=True),
                                                                strict=True):
            if len(observed) == 0:
                continue
            moved = observed @ transform[:3, :3].T + transform[:3, 3]
            pixel = _project(moved, view.model_intrinsics, view.mask.shape)
            found = pixel >= 0
            found[found] = index.ravel()[pixel[found]] >= 0
            target = index.ravel()[pixel[found]]
            here, on, normal = moved[found], points[target], normals[target]
            residual = np.einsum("ij,ij->i", here - on, normal)
            near = np.abs(residual) < MATCH_WITHIN
            here, normal, residual = here[near], normal[near], residual[near]
            rows.append(np.column_stack([np.cross(here, normal), normal]))
            residuals.append(residual)
        if not rows or sum(len(r) for r in residuals) < 200:
            raise ValueError("too few points of the robot's own body matched in its views to calibrate the camera "
                             "(is the arm in view, farther than the camera's nearest depth?)")
        jacobian, residual = np.vstack(rows), np.concatenate(residuals)
        weight = np.minimum(1.0, ROBUST_SCALE / np.maximum(np.abs(residual), 1e-12))  # Huber
        normal_matrix = jacobian.T @ (weight[:, None] * jacobian)
        step = np.linalg.solve(normal_matrix + 1e-9 * np.eye(6), -jacobian.T @ (weight * residual))
        transform = _exp(step) @ transform
        used, rms = len(residual), float(np.sqrt(np.mean(residual**2)))
        if np.linalg.norm(step) < CONVERGED:
            break
    return CameraCorrection(transform, used, len(views), rms)


def _model_surface(view: SelfView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The predicted surface's points and normals (camera frame) on the silhouette's interior, and for each pixel
    the index of its point (-1: none)."""
    depth, mask = view.predicted, view.mask.copy()
    for _ in range(INTERIOR):  # erode: a pixel whose four neighbours are all the robot's
        mask[1:-1, 1:-1] &= mask[:-2, 1:-1] & mask[2:, 1:-1] & mask[1:-1, :-2] & mask[1:-1, 2:]
        mask[[0, -1], :] = False
        mask[:, [0, -1]] = False
    points = _back_project(depth, view.model_intrinsics)
    right, down = points[1:-1, 2:] - points[1:-1, :-2], points[2:, 1:-1] - points[:-2, 1:-1]
    normals = np.zeros_like(points)
    normals[1:-1, 1:-1] = np.cross(right, down)
    length = np.linalg.norm(normals, axis=2)
    smooth = np.zeros_like(mask)  # no normal across a step in depth (a link's edge over another)
    smooth[1:-1, 1:-1] = (np.abs(right[..., 2]) < 0.01) & (np.abs(down[..., 2]) < 0.01)
    mask &= smooth & (length > 1e-12)
    normals[mask] /= length[mask][:, None]
    index = np.full(mask.shape, -1)
    index[mask] = np.arange(int(mask.sum()))
    return points[mask], normals[mask], index


def _measured_points(view: SelfView) -> np.ndarray:
    """The measured points (camera frame) where the predicted silhouette is, with a reading near it."""
    depth = view.measured
    readable = np.isfinite(depth) & (depth > 0) & view.mask
    readable[readable] = np.abs(depth[readable] - view.predicted[readable]) < 2 * MATCH_WITHIN
    return _back_project(depth, view.intrinsics)[readable]


def _back_project(depth: np.ndarray, intrinsics: np.ndarray) -> np.ndarray:
    rows, columns = np.indices(depth.shape)
    fx, fy, cx, cy = intrinsics[0, 0], intrinsics[1, 1], intrinsics[0, 2], intrinsics[1, 2]
    z = np.where(np.isfinite(depth), depth, 0.0)
    return np.stack([(columns - cx) * z / fx, (rows - cy) * z / fy, z], axis=-1)


def _project(points: np.ndarray, intrinsics: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """Each point's pixel as a flat index into an image of ``shape`` (-1: outside it, or behind the camera)."""
    z = points[:, 2]
    ahead = z > 1e-6
    u = np.full(len(points), -1)
    v = np.full(len(points), -1)
    u[ahead] = np.rint(intrinsics[0, 0] * points[ahead, 0] / z[ahead] + intrinsics[0, 2]).astype(int)
    v[ahead] = np.rint(intrinsics[1, 1] * points[ahead, 1] / z[ahead] + intrinsics[1, 2]).astype(int)
    inside = ahead & (u >= 0) & (u < shape[1]) & (v >= 0) & (v < shape[0])
    return np.where(inside, v * shape[1] + u, -1)


def _exp(step: np.ndarray) -> np.ndarray:
    """The rigid motion of a small twist (rotation vector, translation)."""
    rotation_vector, translation = step[:3], step[3:]
    angle = float(np.linalg.norm(rotation_vector))
    transform = np.eye(4)
    if angle > 1e-12:
        axis = rotation_vector / angle
        skew = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        transform[:3, :3] = np.eye(3) + np.sin(angle) * skew + (1 - np.cos(angle)) * skew @ skew
    transform[:3, 3] = translation
    return transform
