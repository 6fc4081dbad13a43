"""The simulated robot as the skills see it: only what a real robot senses, its kinematic model, its commands.

Use ``robot_interface`` (``SimWorld.robot_interface`` does) to get the object the skills act
through. Its methods reach the simulator through closures, so no attribute of it leads to the
PyBullet client, the scene or the ground-truth probes. What it senses passes through the world's sensor
model (``handlebt.sim.sensors``: noise, holes, offsets; exact in the ``ideal`` profile) and the injected
faults. Poses are in the robot's odometry frame, which drifts from the world's with the distance driven
(the base's scale errors and random drift, and an injected ``odometry_noise``); every pose the robot
senses or commands is in that frame, as on a real robot, and the base's controller closes its loop on it.
The driver's own faults (``DriverFaults``: stale and dropped frames, refused commands, a clipping wrist sensor)
reach the skills as a real driver's would: an old frame with its old stamp, ``NoFrame``, ``DriverError``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.models.driver import DriverError, NoFrame
from handlebt.sim.camera import Frame
from handlebt.sim.robot import FINGER_OPEN
from handlebt.sim.robot_model import BASE_SIZE

if TYPE_CHECKING:
    from handlebt.sim.world import SimWorld


def planar(pose: Any) -> np.ndarray:
    """A planar pose (x, y, yaw) as a 4×4 transform.

    Called several times a control step (the odometry, every pose the robot senses), so it builds the rotation
    itself: through the yaw's half-angle quaternion, as scipy's ``Rotation.from_euler("z", yaw).as_matrix()``
    does, to the bit (checked on 150 000 yaws), at a twentieth of its cost."""
    x, y, yaw = pose
    z, w = math.sin(yaw / 2), math.cos(yaw / 2)
    return np.array([[w * w - z * z, -2 * z * w, 0.0, x], [2 * z * w, w * w - z * z, 0.0, y],
                     [0.0, 0.0, z * z + w * w, 0.0], [0.0, 0.0, 0.0, 1.0]])


def pose_of(transform: np.ndarray) -> np.ndarray:
    return np.array([transform[0, 3], transform[1, 3], np.arctan2(transform[1, 0], transform[0, 0])])


@dataclass
class SensorFaults:
    """What is wrong with the robot's senses on purpose (injected faults), with their random stream."""

    odometry_noise: float = 0.0  # error per metre driven (m/m in x and y, rad/m in yaw)
    ft_noise: float = 0.0  # N, standard deviation of each force reading (torques: a tenth, N·m)
    camera_pose_error: np.ndarray = field(default_factory=lambda: np.eye(4))  # fixed extrinsics error
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))  # the faults' own stream


@dataclass
class DriverFaults:
    """What goes wrong in the robot's driver on purpose (injected faults), and how often it did."""

    stale_frame: float = 0.0  # share of frames handed over again from the last capture
    dropped_frame: float = 0.0  # share of frames that never arrive
    driver_error: float = 0.0  # share of commands refused
    ft_saturation: float | None = None  # N: where the wrist sensor clips (torques: a tenth, N·m); None: never
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))  # the faults' own stream
    injected: dict[str, int] = field(default_factory=dict)  # how many of each the episode had

    def happens(self, name: str) -> bool:
        """Whether the fault ``name`` strikes now (drawn only when it is on, so an episode without it is as ever)."""
        rate = getattr(self, name)
        if rate <= 0 or self.rng.random() >= rate:
            return False
        self.struck(name)
        return True

    def struck(self, name: str) -> None:
        """Count one strike of the fault ``name``."""
        self.injected[name] = self.injected.get(name, 0) + 1

    def refuse(self, command: str) -> None:
        """Raise the driver's error for a command, at the fault's rate."""
        if self.happens("driver_error"):
            raise DriverError(f"the robot's driver refused the {command} command (an injected driver_error)")

    @property
    def wrist_range(self) -> tuple[float, float]:
        limit = self.ft_saturation
        return (np.inf, np.inf) if limit is None else (limit, limit / 10)


class Odometry:
    """The base's pose as the robot estimates it: what its wheels sense of each true step."""

    def __init__(self, true_pose: np.ndarray):
        self.belief = np.array(true_pose, dtype=float)
        self.last_true = np.array(true_pose, dtype=float)
        self.world_from_odom = np.eye(4)  # maps the odometry frame into the world
        self.odom_from_world = np.eye(4)  # its inverse, made once per update (every sensed pose is mapped by it)

    def update(self, true_pose: np.ndarray, sense: Callable[[np.ndarray], np.ndarray]) -> None:
        """Advance the belief by what ``sense`` makes of the true step since the last update (base frame)."""
        step = pose_of(np.linalg.inv(planar(self.last_true)) @ planar(true_pose))
        if not np.any(step):
            return
        self.belief = pose_of(planar(self.belief) @ planar(sense(step)))
        self.last_true = np.array(true_pose, dtype=float)
        self.world_from_odom = planar(true_pose) @ np.linalg.inv(planar(self.belief))
        self.odom_from_world = np.linalg.inv(self.world_from_odom)


def clip_wrench(reading: np.ndarray, wrist_range: tuple[float, float]) -> np.ndarray:
    """A wrist reading as a sensor of this range (N on each force axis, N·m on each torque axis) gives it."""
    force, torque = wrist_range
    return np.concatenate([np.clip(reading[:3], -force, force), np.clip(reading[3:], -torque, torque)])


def robot_interface(world: SimWorld) -> Any:
    """The robot interface (``handlebt.behaviours.robot.Robot``) of a simulated world."""
    arm = world.robot
    faults = world.sensor_faults
    driver = world.driver_faults
    senses = world.sensors
    odometry = world.odometry
    last_wrench_at = [world.sim_time]
    readings: dict[str, tuple[int, np.ndarray]] = {}
    last_frame: list[Frame] = []  # the last frame handed over (a stale one is it again)

    def this_step(name: str, read: Callable[[], np.ndarray]) -> np.ndarray:
        """A sensor's message for this control step: read once, and the same to every skill that asks until the
        world steps (a driver publishes each sensor once a cycle; its noise is drawn once a cycle too)."""
        cached = readings.get(name)
        if cached is None or cached[0] != world.steps:
            cached = readings[name] = (world.steps, read())
        return cached[1].copy()

    def read_wrench() -> np.ndarray:
        reading = senses.wrench(world.wrist_load.copy(), world.sim_time - last_wrench_at[0])
        last_wrench_at[0] = world.sim_time
        if faults.ft_noise > 0:
            reading += faults.rng.normal(0.0, faults.ft_noise, 6) * np.array([1, 1, 1, 0.1, 0.1, 0.1])
        reading = clip_wrench(reading, senses.wrist_range)  # the sensor's rated range
        if driver.ft_saturation is not None:
            clipped = clip_wrench(reading, driver.wrist_range)
            if np.any(clipped != reading):
                driver.struck("ft_saturation")
            reading = clipped
        return reading

    def drifting() -> bool:
        return world.odometry_drifts

    def to_odom(transform: np.ndarray) -> np.ndarray:
        return odometry.odom_from_world @ transform if drifting() else transform

    def pose_in_odom(position: np.ndarray, quaternion: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not drifting():
            return position, quaternion
        out = np.eye(4)
        out[:3, :3], out[:3, 3] = Rotation.from_quat(quaternion).as_matrix(), position
        out = to_odom(out)
        # a product of rotations is one to the last bits: scipy's check of that (three times its cost) is skipped
        return out[:3, 3], Rotation.from_matrix(out[:3, :3], assume_valid=True).as_quat()

    class SimRobot:
        """The simulated mobile manipulator's senses, kinematic model and commands (``handlebt.behaviours.robot``)."""

        __slots__ = ()
        control_dt = world.control_dt
        finger_open = FINGER_OPEN
        base_footprint = (BASE_SIZE[0] / 2, BASE_SIZE[1] / 2)

        @property
        def arm_positions(self) -> np.ndarray:
            return this_step("joints", lambda: senses.joints(arm.arm_positions))

        @property
        def arm_setpoint(self) -> np.ndarray:
            return arm.arm_setpoint.copy()

        def arm_velocities(self) -> np.ndarray:
            return np.array([s[1] for s in arm.joint_feedback(arm.arm)])

        def arm_efforts(self) -> np.ndarray:
            return np.array([s[3] for s in arm.joint_feedback(arm.arm)])

        def holding_efforts(self, arm_joints: np.ndarray, wrist_load: np.ndarray) -> np.ndarray:
            return arm.holding_efforts(arm_joints, wrist_load)

        def finger_positions(self) -> np.ndarray:
            return senses.fingers(arm.joint_positions(arm.fingers))

        def finger_efforts(self) -> np.ndarray:
            return -np.array([s[3] for s in arm.joint_feedback(arm.fingers)])

        def finger_gap(self) -> float:
            return float(np.sum(self.finger_positions()))

        def wrist_wrench(self) -> np.ndarray:
            return this_step("wrench", read_wrench)

        @property
        def wrist_range(self) -> tuple[float, float]:
            (rated_force, rated_torque), (fault_force, fault_torque) = senses.wrist_range, driver.wrist_range
            return min(rated_force, fault_force), min(rated_torque, fault_torque)

        @property
        def base_pose(self) -> np.ndarray:
            return odometry.belief.copy() if drifting() else arm.base_pose

        def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
            pose = this_step("ee_pose", lambda: np.concatenate(pose_in_odom(*arm.ee_pose())))  # the arm's state once
            return pose[:3], pose[3:]

        def camera_frame(self) -> Frame:
            if driver.happens("dropped_frame"):
                raise NoFrame("no frame came from the head camera within the driver's wait (an injected "
                              "dropped_frame)")
            if last_frame and driver.happens("stale_frame"):
                return last_frame[0]
            frame = world.capture()
            pose = (to_odom(frame.camera_to_world) @ senses.camera_error @ senses.camera_correction
                    @ faults.camera_pose_error)
            rgb = senses.colour(frame.rgb)
            depth = senses.depth(frame.depth, float(frame.intrinsics[1, 1]), frame.far)
            last_frame[:] = [Frame(rgb, depth, None, frame.intrinsics, pose, frame.far,  # type: ignore[arg-type]
                                   stamp=world.sim_time)]
            return last_frame[0]

        def posture(self, name: str) -> np.ndarray:
            return arm.posture(name)

        def solve_ik(self, position, orientation, base_pose=None, seed=None):
            return arm.solve_ik(position, orientation, self.base_pose if base_pose is None else base_pose, seed)

        def forward_kinematics(self, joints, base_pose=None):
            return arm.forward_kinematics(joints, self.base_pose if base_pose is None else base_pose)

        def reachable(self, position, orientation, base_pose=None):
            return arm.reachable(position, orientation, self.base_pose if base_pose is None else base_pose)

        def command_arm(self, joints: np.ndarray, max_velocity: float = 1.5) -> None:
            driver.refuse("arm")
            arm.command_arm(joints, max_velocity)

        def command_base(self, pose: Any, max_velocity: float = 0.5) -> None:
            driver.refuse("base")
            if drifting():  # the base's controller servos on its odometry: the goal where odometry puts it now
                target = pose_of(odometry.world_from_odom @ planar(pose))
                yaw = arm.base_pose[2]  # the same turn in the world frame, the short way from where it is
                target[2] = yaw + (target[2] - yaw + np.pi) % (2 * np.pi) - np.pi
                pose = target
            arm.command_base(pose, max_velocity)

        def command_gripper(self, opening: float, force: float) -> None:
            driver.refuse("gripper")
            arm.command_gripper(opening, force)

    return SimRobot()
