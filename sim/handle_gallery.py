"""Labelled RGB-D frames of randomised handles, for training and evaluating a handle detector.

Use ``render_frames`` with a seed: each frame is a fresh scene — a wall or cabinet front of random
colour or a free-standing cabinet's front, one to five handles of the paper's classes (horizontal and
vertical fixed bars on posts, levers on a shaft, often with a rose behind, round knobs, some on a stem)
with random sizes and colours, distractor objects
that are not handles (seams, boxes on the floor, things close below the camera as the robot's own arm
is), random light — seen by
the head camera's optics from 0.6 to 2.5 m at a random angle. Labels (2D boxes and classes) come
from the segmentation mask. The same seed gives the same frames; use disjoint seeds for training and
evaluation.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet_data
from scipy.spatial.transform import Rotation

from handlebt.models.detector import CLASSES  # the label order the detector is trained on
from handlebt.sim.bullet import connect, p
from handlebt.sim.camera import Frame, HeadCamera
from handlebt.sim.sensors import REALISTIC, SensorModel, SensorState, sensed

MIN_PIXELS = 20  # a handle showing fewer pixels than this is not labelled (and not expected to be found)


def mask_box(mask: np.ndarray) -> list[int] | None:
    """The label box (x0, y0, x1, y1 in pixels) of a handle's pixels; None when it shows fewer than
    ``MIN_PIXELS``. Use it for every labelled frame, so that all label their boxes alike."""
    rows, cols = np.nonzero(mask)
    if len(rows) < MIN_PIXELS:
        return None
    return [cols.min(), rows.min(), cols.max() + 1, rows.max() + 1]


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


def _bar(client: int, kind: str, centre: np.ndarray, rng: np.random.Generator, colour: list[float]) -> int:
    """A fixed bar on two posts standing it off the wall (the wall's normal is -x), as one body."""
    length, radius, gap = rng.uniform(0.10, 0.35), rng.uniform(0.006, 0.014), rng.uniform(0.03, 0.05)
    bar = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=length, rgbaColor=colour,
                              physicsClientId=client)
    post = _box(client, [gap / 2, 0.006, 0.006], colour)
    # a cylinder's axis is its z: turned about x it lies along the wall, else it stands up; either way
    # its x points into the wall, along which the posts run
    orientation = Rotation.from_euler("x", 90, degrees=True).as_quat() if kind == "horizontal_bar" else (0, 0, 0, 1)
    ends = [[gap / 2, 0, sign * (length / 2 - 0.012)] for sign in (-1, 1)]
    return p.createMultiBody(0, -1, bar, (centre - [gap, 0, 0]).tolist(), list(orientation), linkMasses=[0, 0],
                             linkCollisionShapeIndices=[-1, -1], linkVisualShapeIndices=[post, post],
                             linkPositions=ends, linkOrientations=[[0, 0, 0, 1]] * 2,
                             linkInertialFramePositions=[[0, 0, 0]] * 2,
                             linkInertialFrameOrientations=[[0, 0, 0, 1]] * 2, linkParentIndices=[0, 0],
                             linkJointTypes=[p.JOINT_FIXED] * 2, linkJointAxis=[[0, 0, 1]] * 2,
                             physicsClientId=client)


def _lever(client: int, centre: np.ndarray, rng: np.random.Generator, colour: list[float]) -> int:
    """A lever: a grip on a shaft at one end, standing off the wall; most levers rest level, some are turned.

    Often there is a rose (a round plate on the wall) behind the shaft: a body of its own, not labelled,
    as on a real door the plate is part of the door, not of the lever.
    """
    half = [rng.uniform(0.008, 0.012), rng.uniform(0.04, 0.07), rng.uniform(0.007, 0.012)]
    tilt = rng.uniform(-5, 5) if rng.random() < 0.5 else rng.uniform(-20, 20)
    standoff = rng.uniform(0.025, 0.04)
    orientation = Rotation.from_euler("x", tilt, degrees=True)
    pivot_side = 1.0 if rng.random() < 0.5 else -1.0
    # the shaft at one end of the grip, from the grip back to the wall (the grip's frame: y along it)
    shaft_at = [standoff / 2, pivot_side * (half[1] - 0.012), 0.0]
    shaft_radius = float(rng.uniform(0.006, 0.01))
    shaft = p.createVisualShape(p.GEOM_CYLINDER, radius=shaft_radius, length=standoff, rgbaColor=colour,
                                physicsClientId=client)
    grip_at = centre - [standoff, 0, 0]
    body = p.createMultiBody(0, -1, _box(client, half, colour), grip_at.tolist(), list(orientation.as_quat()),
                             linkMasses=[0], linkCollisionShapeIndices=[-1], linkVisualShapeIndices=[shaft],
                             linkPositions=[shaft_at], linkOrientations=[Rotation.from_euler("y", 90, degrees=True)
                                                                        .as_quat().tolist()],
                             linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
                             linkParentIndices=[0], linkJointTypes=[p.JOINT_FIXED], linkJointAxis=[[0, 0, 1]],
                             physicsClientId=client)
    if rng.random() < 0.7:
        radius = float(rng.uniform(0.018, 0.03))
        rose = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=0.006,
                                   rgbaColor=colour if rng.random() < 0.6 else _colour(rng), physicsClientId=client)
        at = grip_at + orientation.apply(shaft_at) + [standoff / 2 - 0.003, 0, 0]
        _body(client, rose, at, Rotation.from_euler("y", 90, degrees=True).as_quat())
    return body


def _knob(client: int, centre: np.ndarray, rng: np.random.Generator, colour: list[float]) -> int:
    """A round knob, close to the wall or on a visible stem (the stem is part of the knob)."""
    radius = rng.uniform(0.015, 0.03)
    shape = p.createVisualShape(p.GEOM_SPHERE, radius=radius, rgbaColor=colour, physicsClientId=client)
    if rng.random() < 0.5:
        return _body(client, shape, centre - [radius + 0.01, 0, 0])
    stem = float(rng.uniform(0.015, 0.04))
    stem_shape = p.createVisualShape(p.GEOM_CYLINDER, radius=float(rng.uniform(0.005, 0.008)), length=stem,
                                     rgbaColor=colour, physicsClientId=client)
    return p.createMultiBody(0, -1, shape, (centre - [radius + stem, 0, 0]).tolist(), [0, 0, 0, 1],
                             linkMasses=[0], linkCollisionShapeIndices=[-1], linkVisualShapeIndices=[stem_shape],
                             linkPositions=[[radius + stem / 2, 0, 0]],
                             linkOrientations=[Rotation.from_euler("y", 90, degrees=True).as_quat().tolist()],
                             linkInertialFramePositions=[[0, 0, 0]], linkInertialFrameOrientations=[[0, 0, 0, 1]],
                             linkParentIndices=[0], linkJointTypes=[p.JOINT_FIXED], linkJointAxis=[[0, 0, 1]],
                             physicsClientId=client)


def _handle(client: int, kind: str, centre: np.ndarray, rng: np.random.Generator) -> int:
    """One handle standing off the wall (the wall's normal is -x), as its own body."""
    colour = _colour(rng)
    if kind in ("horizontal_bar", "vertical_bar"):
        return _bar(client, kind, centre, rng, colour)
    if kind == "lever":
        return _lever(client, centre, rng, colour)
    return _knob(client, centre, rng, colour)


def _scene(client: int, rng: np.random.Generator) -> tuple[dict[int, int], tuple[float, float]]:
    """Build one random scene; return the handle bodies with their class index, and the front's half
    width and height.

    The handles are on a wall filling the view, or on a cabinet's or fridge's front with the floor
    and the void around it; the floor is plain or PyBullet's checkered plane (the robot's world).
    """
    p.resetSimulation(physicsClientId=client)
    if rng.random() < 0.5:
        p.loadURDF(str(Path(pybullet_data.getDataPath()) / "plane.urdf"), physicsClientId=client)
    else:
        _body(client, _box(client, [2.0, 2.0, 0.01], _colour(rng, 0.2, 0.8)), [1.0, 0, -0.01])
    if rng.random() < 0.5:  # a wall
        half_width, top, depth = 1.2, 2.0, 0.05
    else:  # a free-standing cabinet or fridge
        half_width, top, depth = rng.uniform(0.25, 0.7), rng.uniform(0.6, 2.0), rng.uniform(0.2, 0.35)
    _body(client, _box(client, [depth, half_width, top / 2], _colour(rng)), [depth, 0, top / 2])  # face at x = 0
    for _ in range(rng.integers(0, 4)):  # panel seams and doors' edges: lines that are not handles
        span = rng.uniform(0.1, 0.8)
        seam = [0.002, span * half_width / 1.2, 0.003] if rng.random() < 0.5 else [0.002, 0.003, span * top / 2]
        _body(client, _box(client, seam, _colour(rng, 0.0, 0.3)), [-0.001, rng.uniform(-0.8, 0.8) * half_width,
                                                                   rng.uniform(0.15, 0.85) * top])
    handles = {}
    placed: list[np.ndarray] = []
    for _ in range(rng.integers(1, 6)):
        for _try in range(20):
            centre = np.array([0.0, rng.uniform(-0.7, 0.7) * half_width / 1.2,
                               rng.uniform(0.4, 1.6) * min(1.0, top / 2.0)])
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
    return handles, (half_width, top)


def _foreground(client: int, eye: np.ndarray, rotation: np.ndarray, rng: np.random.Generator) -> None:
    """Things close below the camera, as the robot's own arm and hand held ready are: not handles."""
    forward, left, up = rotation.T
    for _ in range(rng.integers(1, 3)):
        at = eye + rng.uniform(0.25, 0.6) * forward + rng.uniform(-0.15, 0.15) * left - rng.uniform(0.12, 0.3) * up
        grey = float(rng.uniform(0.1, 1.0))
        colour = [grey, grey, grey, 1.0] if rng.random() < 0.7 else _colour(rng)
        if rng.random() < 0.5:
            shape = p.createVisualShape(p.GEOM_CYLINDER, radius=rng.uniform(0.03, 0.07),
                                        length=rng.uniform(0.05, 0.2), rgbaColor=colour, physicsClientId=client)
        else:
            shape = _box(client, rng.uniform(0.02, 0.08, 3), colour)
        _body(client, shape, at, Rotation.random(random_state=int(rng.integers(2**31))).as_quat())


def render_frames(seed: int, count: int, camera: HeadCamera | None = None,
                  sensors: SensorModel = REALISTIC) -> Iterator[LabelledFrame]:
    """``count`` labelled frames drawn from ``seed`` (about 50 ms each), the images as a camera with the
    ``sensors`` model delivers them (noise, holes; the camera's pose is the true one)."""
    camera = camera or HeadCamera()
    client = connect()
    try:
        for index in range(count):
            rng = np.random.default_rng([seed, index])
            handles, (half_width, top) = _scene(client, rng)
            distance = rng.uniform(0.6, 2.5)
            yaw, pitch = np.radians(rng.uniform(-30, 30)), np.radians(rng.uniform(-25, 25))
            target = np.array([0.0, rng.uniform(-0.4, 0.4) * half_width / 1.2, rng.uniform(0.35, 0.65) * top])
            eye = target + distance * np.array([-np.cos(pitch) * np.cos(yaw), np.cos(pitch) * np.sin(yaw),
                                                np.sin(pitch)])
            forward = (target - eye) / np.linalg.norm(target - eye)
            left = np.cross([0.0, 0.0, 1.0], forward)
            left /= np.linalg.norm(left)
            rotation = np.column_stack([forward, left, np.cross(forward, left)])
            if rng.random() < 0.4:
                _foreground(client, eye, rotation, rng)
            light = [float(v) for v in rng.uniform([-1, -1, 0.5], [1, 1, 2])]
            frame = camera.capture(client, eye, Rotation.from_matrix(rotation).as_quat(), light_direction=light,
                                   light_ambient=float(rng.uniform(0.3, 0.8)),
                                   light_diffuse=float(rng.uniform(0.3, 0.7)))
            boxes, classes, centres = [], [], []
            for body, kind in handles.items():
                box = mask_box(frame.body_mask(body))
                if box is not None:
                    boxes.append(box)
                    classes.append(kind)
                    centres.append(p.getBasePositionAndOrientation(body, physicsClientId=client)[0])
            frame = sensed(frame, SensorState(sensors, (seed, index)))
            yield LabelledFrame(frame.rgb, frame.depth, np.array(boxes, dtype=np.float32).reshape(-1, 4),
                                np.array(classes, dtype=np.int64), np.array(centres, dtype=float).reshape(-1, 3),
                                frame, seed)
    finally:
        p.disconnect(client)
