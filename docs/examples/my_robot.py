"""Run a tree on your own robot: a driver implements handlebt.Robot, a world steps it, handlebt.run ticks the tree.

This driver is a stand-in for a real one: a base that moves toward its goal at its top speed and an arm that
holds still. Replace each method's body with a call to your robot's own driver. Run it: python my_robot.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import handlebt

CONTROL_DT = 1 / 60  # s: one control step; the tree is ticked once per step


class MyRobot:
    """The robot interface (handlebt.Robot): what the robot senses of itself and the world, and its commands."""

    control_dt = CONTROL_DT
    finger_open = 0.04
    base_footprint = (0.30, 0.25)  # m: half the base's length and width

    def __init__(self) -> None:
        self._base = np.zeros(3)  # x, y, yaw by odometry
        self._goal = np.zeros(3)
        self._speed = 0.0
        self._arm = np.zeros(7)

    # -- what it senses of itself: read your encoders, odometry and force-torque sensor here
    @property
    def arm_positions(self) -> np.ndarray:
        return self._arm.copy()

    @property
    def arm_setpoint(self) -> np.ndarray:
        return self._arm.copy()  # the joints your arm's controller was last told to hold

    def arm_velocities(self) -> np.ndarray:
        return np.zeros(7)

    def arm_efforts(self) -> np.ndarray:
        return np.zeros(7)

    def holding_efforts(self, arm_joints: np.ndarray, wrist_load: np.ndarray) -> np.ndarray:
        return np.zeros(7)  # your arm's dynamics model: gravity's torques at arm_joints, less J^T wrist_load

    def finger_positions(self) -> np.ndarray:
        return np.full(2, self.finger_open)

    def finger_efforts(self) -> np.ndarray:
        return np.zeros(2)

    def finger_gap(self) -> float:
        return 2 * self.finger_open

    def wrist_wrench(self) -> np.ndarray:
        return np.zeros(6)

    @property
    def wrist_range(self) -> tuple[float, float]:
        return (290.0, 10.0)  # N, N·m: your sensor's rated range (its datasheet); readings clip there

    @property
    def base_pose(self) -> np.ndarray:
        return self._base.copy()

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self._base + np.array([0.5, 0.0, 0.9]), np.array([0.0, 0.0, 0.0, 1.0])

    # -- what it senses of the world: your camera's RGB-D frame, posed by your kinematics
    def camera_frame(self):
        raise NotImplementedError("this stand-in robot has no camera")

    # -- its kinematic model
    def posture(self, name: str) -> np.ndarray:
        return np.zeros(7)

    def solve_ik(self, position, orientation, base_pose=None, seed=None):
        raise NotImplementedError("this stand-in robot has no arm model")

    def reachable(self, position, orientation, base_pose=None):
        raise NotImplementedError("this stand-in robot has no arm model")

    def forward_kinematics(self, joints, base_pose=None):
        raise NotImplementedError("this stand-in robot has no arm model")

    # -- its commands: send them to your driver; raise handlebt.DriverError when it refuses one
    def command_arm(self, joints: np.ndarray, max_velocity: float = 1.5) -> None:
        self._arm = np.asarray(joints, dtype=float)

    def command_base(self, pose, max_velocity: float = 0.5) -> None:
        self._goal, self._speed = np.asarray(pose, dtype=float), max_velocity

    def command_gripper(self, opening: float, force: float) -> None:
        pass

    # -- what the world calls once per control step (a real driver's own loop does this)
    def advance(self) -> None:
        error = self._goal - self._base
        step = self._speed * CONTROL_DT
        self._base = self._goal.copy() if np.linalg.norm(error) <= step else self._base + error / np.linalg.norm(
            error) * step


class MyWorld:
    """A world (handlebt.executive.core.world.World) that steps the robot and hands the skills its interface."""

    control_dt = CONTROL_DT

    def __init__(self, scene: dict, seed: int) -> None:
        self.robot = MyRobot()

    def robot_interface(self) -> MyRobot:
        return self.robot

    def step(self) -> None:
        self.robot.advance()

    def close(self) -> None:
        pass


TREE = """
name: step-aside
root:
  sequence:
    children:
      - move_base: {forward: 0.5, speed: 0.25}
      - move_base: {left: 0.3, turn: 90}
"""

if __name__ == "__main__":
    assert isinstance(MyRobot(), handlebt.Robot)  # every part of the interface is there
    path = Path("step_aside.yaml")
    path.write_text(TREE)
    report = handlebt.run(path, world=MyWorld)
    episode = report.episodes[0]
    print(f"{report.summary()}; {episode.sim_time:.1f} s of robot time")
