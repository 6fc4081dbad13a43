"""Labelled RGB-D frames of randomised handles, for training and evaluating a handle detector.

Use :func:`render_frames` with a seed: each frame is a fresh scene — a wall or cabinet front of random
colour, one to five handles of the paper's classes (horizontal and vertical fixed bars, levers, round
knobs) with random sizes and colours, distractor objects that are not handles, random light — seen by
the head camera's optics from 0.6 to 2.5 m at a random angle. Labels (2D boxes and classes) come
from the segmentation mask. The same seed gives the same frames; use disjoint seeds for training and
evaluation.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from models.detector import CLASSES  # the label order the detector is trained on
from sim.bullet import connect, p
from sim.camera import Frame, HeadCamera

MIN_PIXELS = 20  # a handle showing fewer pixels than this is not labelled (and not expected to be found)


@dataclass
class LabelledFrame:
    """One rendered frame and its labels: boxes (N×4, x0 y0 x1 y1 in pixels), class indices (N) and the
    handles' true centres in the world (N×3); ``frame`` is the camera frame (depth, pose, intrinsics)."""

    rgb: np.ndarray
    depth: np.ndarray
    boxes: np.ndarray
    classes: np.ndarray
    centres: np.ndarray
    frame: Frame
    seed: int


def _colour(rng: np.random.Generator, low: float = 0.05, high: float = 0.95) -> list[float]:
    return [*rng.uniform(low, high, 3).tolist(), 1.0]


def _body(client: int, shape: int, position, orientation=(0, 0, 0, 1)) -> int:
    return p.createMultiBody(0, -1, shape, list(position), list(orientation), physicsClientId=client)


def _box(client: int, half, colour) -> int:
    return p.createVisualShape(p.GEOM_BOX, halfExtents=list(half), rgbaColor=colour, physicsClientId=client)


def _handle(client: int, kind: str, centre: np.ndarray, rng: np.random.Generator) -> int:
    """One handle standing off the wall (the wall's normal is -x), as its own body."""
    colour = _colour(rng)
    if kind in ("horizontal_bar", "vertical_bar"):
        length, radius = rng.uniform(0.10, 0.35), rng.uniform(0.006, 0.014)
        shape = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=length, rgbaColor=colour,
                                    physicsClientId=client)
        # a cylinder's axis is its z: turned about x it lies along the wall, else it stands up
        orientation = Rotation.from_euler("x", 90, degrees=True).as_quat() if kind == "horizontal_bar" else (0, 0, 0, 1)
        return _body(client, shape, centre - [rng.uniform(0.03, 0.05), 0, 0], orientation)
    if kind == "lever":
        half = [rng.uniform(0.008, 0.012), rng.uniform(0.04, 0.07), rng.uniform(0.007, 0.012)]
        yaw = Rotation.from_euler("x", rng.uniform(-20, 20), degrees=True).as_quat()
        return _body(client, _box(client, half, colour), centre - [0.03, 0, 0], yaw)
    radius = rng.uniform(0.015, 0.03)
    shape = p.createVisualShape(p.GEOM_SPHERE, radius=radius, rgbaColor=colour, physicsClientId=client)
    return _body(client, shape, centre - [radius + 0.01, 0, 0])


def _scene(client: int, rng: np.random.Generator) -> dict[int, int]:
    """Build one random scene; return the handle bodies with their class index."""
    p.resetSimulation(physicsClientId=client)
    _body(client, _box(client, [2.0, 2.0, 0.01], _colour(rng, 0.2, 0.8)), [1.0, 0, -0.01])  # floor
    wall = _colour(rng)
    _body(client, _box(client, [0.05, 1.2, 1.0], wall), [0.05, 0, 1.0])  # the wall or front, face at x = 0
    for _ in range(rng.integers(0, 4)):  # panel seams and doors' edges: lines that are not handles
        seam = [0.002, rng.uniform(0.1, 0.8), 0.003] if rng.random() < 0.5 else [0.002, 0.003, rng.uniform(0.1, 0.8)]
        _body(client, _box(client, seam, _colour(rng, 0.0, 0.3)), [-0.001, rng.uniform(-0.8, 0.8),
                                                                   rng.uniform(0.3, 1.7)])
    handles = {}
    placed: list[np.ndarray] = []
    for _ in range(rng.integers(1, 6)):
        for _try in range(20):
            centre = np.array([0.0, rng.uniform(-0.7, 0.7), rng.uniform(0.4, 1.6)])
            if all(np.linalg.norm(centre - other) > 0.22 for other in placed):
                break
        else:
            continue
        placed.append(centre)
        kind = int(rng.integers(len(CLASSES)))
        handles[_handle(client, CLASSES[kind], centre, rng)] = kind
    for _ in range(rng.integers(0, 4)):  # distractors on the floor in front of the wall
        half = rng.uniform(0.03, 0.15, 3)
        _body(client, _box(client, half, _colour(rng)), [rng.uniform(-1.5, -0.3), rng.uniform(-0.8, 0.8), half[2]])
    return handles


def render_frames(seed: int, count: int, camera: HeadCamera | None = None) -> Iterator[LabelledFrame]:
    """``count`` labelled frames drawn from ``seed`` (about 50 ms each)."""
    camera = camera or HeadCamera()
    client = connect()
    try:
        for index in range(count):
            rng = np.random.default_rng([seed, index])
            handles = _scene(client, rng)
            distance = rng.uniform(0.6, 2.5)
            yaw, pitch = np.radians(rng.uniform(-30, 30)), np.radians(rng.uniform(-25, 25))
            target = np.array([0.0, rng.uniform(-0.4, 0.4), rng.uniform(0.7, 1.3)])
            eye = target + distance * np.array([-np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw),
                                                np.sin(pitch)])
            forward = (target - eye) / np.linalg.norm(target - eye)
            left = np.cross([0.0, 0.0, 1.0], forward)
            left /= np.linalg.norm(left)
            rotation = np.column_stack([forward, left, np.cross(forward, left)])
            light = [float(v) for v in rng.uniform([-1, -1, 0.5], [1, 1, 2])]
            frame = camera.capture(client, eye, Rotation.from_matrix(rotation).as_quat(), light_direction=light,
                                   light_ambient=float(rng.uniform(0.3, 0.8)),
                                   light_diffuse=float(rng.uniform(0.3, 0.7)))
            boxes, classes, centres = [], [], []
            for body, kind in handles.items():
                rows, cols = np.nonzero(frame.segmentation == body)
                if len(rows) >= MIN_PIXELS:
                    boxes.append([cols.min(), rows.min(), cols.max() + 1, rows.max() + 1])
                    classes.append(kind)
                    centres.append(p.getBasePositionAndOrientation(body, physicsClientId=client)[0])
            yield LabelledFrame(frame.rgb, frame.depth, np.array(boxes, dtype=np.float32).reshape(-1, 4),
                                np.array(classes, dtype=np.int64), np.array(centres, dtype=float).reshape(-1, 3),
                                frame, seed)
    finally:
        p.disconnect(client)
