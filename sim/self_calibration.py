"""The robot calibrating its head camera against its own arm, as a real robot does before it works.

Use ``camera_correction`` for the correction a robot's senses carry (``SensorModel.self_calibration``, on by
default): the first world a process builds for a robot of a fleet (``SensorModel.robot``) runs ``self_calibrate``
once, in a scene with nothing in the arm's reach, and every later world of that robot and engine reuses it, so
every episode starts from the same calibration whatever ran before it. The routine uses only what the robot
senses: it holds its arm in ``HAND_TARGETS`` in front of its camera, and at each it reads its joints and a depth
frame, renders its own kinematic model from where it believes its camera is, and fits the camera's pose that lays
the measured depth on the predicted one (``handlebt.models.camera_calibration``). The depth's noise and the
joints' are in what it fits; the truth of its camera's error is read only by tests (labelled so).
"""

from __future__ import annotations

from dataclasses import fields, replace
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.models.camera_calibration import CameraCorrection, SelfView, fit_camera_correction
from handlebt.sim.bullet import p
from handlebt.sim.camera import HeadCamera
from handlebt.sim.robot import ARM_JOINTS, BASE_JOINTS, FINGER_JOINTS, READY_POSE, _kinematic_model
from handlebt.sim.robot_interface import planar
from handlebt.sim.sensors import SensorModel

CALIBRATION_SCENE = {"preset": "drawer", "distance": 1.5, "randomize": False}
"""Where the robot calibrates: a cabinet 1.5 m ahead, out of the arm's reach (it swings in front of the robot)."""
HAND_TARGETS = (  # (x, y, z in the base frame, m; the hand's turn about the vertical from ahead, deg)
    (0.55, -0.15, 0.95, -25.0), (0.55, 0.15, 0.95, 25.0), (0.70, 0.00, 1.10, 0.0),
    (0.50, 0.00, 0.80, 15.0), (0.65, -0.20, 1.15, 20.0), (0.65, 0.20, 0.80, -20.0),
)
"""Where the hand is held for each view: spread over the camera's view and turned, so that the arm's surfaces
face the camera in different directions and fix all six degrees of the camera's pose."""
SETTLE_MAX = 4.0  # s: the most the arm is given to reach a posture and come to rest
STILL = 2e-3  # rad/s: the arm's joints slower than this are at rest

_corrections: dict[tuple[str, SensorModel], CameraCorrection] = {}


def camera_correction(world_type: type, model: SensorModel) -> np.ndarray:
    """The 4×4 correction (camera frame) the robot's own calibration puts on its believed camera pose: identity
    when it does not calibrate (``model.self_calibration`` false) or has no error to find."""
    if not model.self_calibration or (model.camera_offset == 0 and model.camera_tilt == 0):
        return np.eye(4)
    key = (world_type.__qualname__, _calibration_key(model))
    if key not in _corrections:
        _corrections[key] = self_calibrate(world_type, model)
    return _corrections[key].transform.copy()


CALIBRATED_FROM = ("depth", "encoders", "camera")
"""The senses the calibration uses (``SENSES``): the depth it fits, the joints it renders the arm at, the camera's
error it finds. The wrist's, the base's and the colour's parameters change nothing of it."""


def _calibration_key(model: SensorModel) -> SensorModel:
    """What of the sensor model the calibration depends on: the fields of ``CALIBRATED_FROM``'s senses (every other
    sense's at its ideal value, so that models differing only there share one calibration)."""
    return replace(model, **{f.name: f.metadata["ideal"] for f in fields(model)
                             if f.metadata.get("sense", "") not in ("", *CALIBRATED_FROM)})


def self_calibrate(world_type: type, model: SensorModel) -> CameraCorrection:
    """Build the calibration scene for the robot ``model.robot`` in ``world_type`` (``SimWorld`` or ``MujocoWorld``),
    hold its arm in each of ``HAND_TARGETS``, and fit the camera correction to what it saw."""
    from handlebt.sim.scene_config import scene_from_dict

    seed = model.robot
    world = world_type(scene_from_dict(CALIBRATION_SCENE, seed), seed,
                       sensors=replace(model, self_calibration=False))
    try:
        robot = world.robot_interface()
        views = []
        _hold(world, robot, np.array(READY_POSE))
        _, ready = robot.ee_pose()
        for x, y, z, turn in HAND_TARGETS:
            base = robot.base_pose
            yaw = float(base[2])
            ahead = Rotation.from_euler("z", yaw)
            position = np.array([base[0], base[1], 0.0]) + ahead.apply([x, y, z])
            orientation = (Rotation.from_euler("z", np.radians(turn)) * Rotation.from_quat(ready)).as_quat()
            solution = robot.solve_ik(position, orientation, seed=np.array(READY_POSE))
            if not solution.ok:
                continue
            _hold(world, robot, np.asarray(solution.joints, dtype=float))
            views.append(_view(robot, HeadCamera()))
        return fit_camera_correction(views)
    finally:
        world.close()


def _hold(world: Any, robot: Any, joints: np.ndarray) -> None:
    """Command the arm to ``joints`` and step the world until it is at rest there (or ``SETTLE_MAX`` passed)."""
    robot.command_arm(joints)
    steps = int(SETTLE_MAX / world.control_dt)
    for step in range(steps):
        world.step()
        if step * world.control_dt > 0.5 and np.max(np.abs(robot.arm_velocities())) < STILL:
            break


def _view(robot: Any, camera: HeadCamera) -> SelfView:
    """What the camera measures of the arm now, and what the robot's model predicts it would from the camera's
    believed pose, at the joints its encoders read."""
    frame = robot.camera_frame()
    camera_in_base = np.linalg.inv(planar(robot.base_pose)) @ frame.camera_to_world
    predicted, mask = render_own_model(robot.arm_positions, robot.finger_positions(), camera_in_base, camera)
    measured = np.where(frame.depth < frame.far * 0.99, frame.depth, np.inf)
    return SelfView(measured, predicted, mask, frame.intrinsics, camera.intrinsics)


def render_own_model(arm: np.ndarray, fingers: np.ndarray, camera_in_base: np.ndarray,
                     camera: HeadCamera) -> tuple[np.ndarray, np.ndarray]:
    """The depth (m) the robot's kinematic model predicts from a camera at ``camera_in_base`` (4×4, the base's
    frame, OpenCV axes) with its arm at ``arm`` and fingers at ``fingers``, and where the robot is in that view."""
    client, body = _kinematic_model()
    names = {p.getJointInfo(body, j, physicsClientId=client)[1].decode(): j
             for j in range(p.getNumJoints(body, physicsClientId=client))}
    values = {**dict.fromkeys(BASE_JOINTS, 0.0), **dict(zip(ARM_JOINTS, arm, strict=True)),
              **dict(zip(FINGER_JOINTS, fingers, strict=True))}
    for name, value in values.items():
        p.resetJointState(body, names[name], float(value), physicsClientId=client)
    rotation = camera_in_base[:3, :3]  # OpenCV axes (x right, y down, z ahead) -> the camera link's (x ahead)
    link = np.column_stack([rotation[:, 2], -rotation[:, 0], -rotation[:, 1]])
    frame = camera.capture(client, camera_in_base[:3, 3], Rotation.from_matrix(link).as_quat())
    mask = (frame.segmentation >= 0) & ((frame.segmentation & 0xFFFFFF) == body)
    return np.where(mask, frame.depth, np.inf), mask
