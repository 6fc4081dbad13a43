"""The robot interface: everything the skills may use, and all a real mobile manipulator offers.

Implement ``Robot`` to run the skills on a robot: the simulator does (``sim/robot_interface.py``),
and a real robot's driver would. It is what a robot senses of itself and of the world (joint states
and efforts, finger positions and efforts, a wrist force-torque sensor, the base's odometry, the
head camera's RGB-D frames posed by the robot's own kinematics), its kinematic model (IK), and its
commands. Nothing in it is ground truth: poses are in the robot's odometry frame, which may drift.

A driver reports its own failures by raising ``DriverError`` (a command refused) or ``NoFrame`` (a camera
frame that did not arrive): a skill then fails with a typed reason the tree can recover from, never
``internal_error``.

``Oracle`` is apart: the simulator's ground truth for the ``oracle`` detector, an ablation, and
labelled so wherever it is used.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from handlebt.models.driver import DriverError, NoFrame

__all__ = ["CameraFrame", "DriverError", "IKSolution", "NoFrame", "Oracle", "Robot"]


class CameraFrame(Protocol):
    """One RGB-D capture of the head camera, posed by the robot's kinematics (odometry frame)."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32, metres along the optical axis
    intrinsics: np.ndarray  # 3×3 K
    camera_to_world: np.ndarray  # 4×4, OpenCV camera axes (x right, y down, z forward)
    stamp: float | None
    """When it was captured, on the skills' clock (s; the episode's time): a frame older than the look that asked
    for it is stale, and is not used. None: the driver does not say (every frame is taken as fresh)."""

    def valid_depth(self) -> np.ndarray:
        """Pixels with a depth reading."""

    def back_project(self, mask: np.ndarray, origin: tuple[int, int] = (0, 0)) -> np.ndarray:
        """Points (N×3, odometry frame) of the pixels where ``mask`` is true; ``mask`` may cover a window of
        the image whose top-left pixel is ``origin`` (row, column)."""


class IKSolution(Protocol):
    joints: np.ndarray
    position_error: float
    ok: bool


@runtime_checkable
class Robot(Protocol):
    """A mobile manipulator with a parallel gripper, a wrist force-torque sensor and a head RGB-D camera."""

    control_dt: float
    """Seconds of one control step (the skills are ticked once per step)."""
    finger_open: float
    """Each finger's travel when the hand is fully open (m)."""
    base_footprint: tuple[float, float]
    """Half the base's length and half its width (m), about the base frame's origin: how close it may stand to a
    wall (``push_door`` keeps it out of a doorway)."""

    # -- what it senses of itself ------------------------------------------------------------
    @property
    def arm_positions(self) -> np.ndarray:
        """The arm's joint positions (rad)."""

    @property
    def arm_setpoint(self) -> np.ndarray:
        """The joint positions (rad) the arm was last commanded to hold. Hold a still arm here, not at
        ``arm_positions``: under gravity and load a joint settles a little short of its setpoint, and the
        encoders read with noise, so re-commanding what they read moves the arm (a held hand sinks onto what
        it holds)."""

    def arm_velocities(self) -> np.ndarray:
        """The arm's joint velocities (rad/s)."""

    def arm_efforts(self) -> np.ndarray:
        """The torques the arm's joint motors apply (N·m)."""

    def holding_efforts(self, arm_joints: np.ndarray, wrist_load: np.ndarray) -> np.ndarray:
        """The torques (N·m) the arm's motors would apply holding it still at ``arm_joints`` (rad) under gravity and
        ``wrist_load`` (N: the wrist's force reading less its unloaded one, in the hand's frame), by the robot's model
        of itself: compare ``arm_efforts`` with it to feel contact elsewhere on the arm."""

    def finger_positions(self) -> np.ndarray:
        """Each finger's opening from the hand's centre (m): left, right."""

    def finger_efforts(self) -> np.ndarray:
        """The force each finger's motor applies now (N, positive when squeezing)."""

    def finger_gap(self) -> float:
        """Distance between the fingers' inner faces (m)."""

    def wrist_wrench(self) -> np.ndarray:
        """The wrist force-torque sensor (Fx, Fy, Fz in N; Mx, My, Mz in N·m), in the hand's frame; not tared."""

    @property
    def wrist_range(self) -> tuple[float, float]:
        """The wrist sensor's range (N for each force axis, N·m for each torque axis), as its datasheet or its
        calibration states it: a reading at it is clipped, and the true load may be anything beyond. A robot that
        does not have it (written for 0.2) is read as one whose sensor never clips."""

    @property
    def base_pose(self) -> np.ndarray:
        """The base's pose (x, y, yaw) by odometry."""

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The grasp point's position and quaternion (x, y, z, w), by forward kinematics from odometry."""

    # -- what it senses of the world ---------------------------------------------------------
    def camera_frame(self) -> CameraFrame:
        """Capture the head camera (slow: tens of ms)."""

    # -- its kinematic model -----------------------------------------------------------------
    def posture(self, name: str) -> np.ndarray:
        """The arm's joints in a named posture: ``stow`` (raised back, out of the camera's view) or
        ``ready``."""

    def solve_ik(self, position: Any, orientation: Any, base_pose: Any = None, seed: Any = None) -> IKSolution:
        """Arm joints that put the grasp point at a pose, from the current posture (or ``seed``)."""

    def reachable(self, position: Any, orientation: Any, base_pose: Any = None) -> IKSolution:
        """Whether any posture reaches the pose (IK from the current posture and fixed restarts)."""

    def forward_kinematics(self, joints: Any, base_pose: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Where the grasp point would be (position, quaternion, odometry frame) with the arm at ``joints`` and
        the base at ``base_pose`` (default: where it is now), by the robot's kinematic model. A robot that does
        not have it (written for 0.2) is not asked: ``approach`` then swings to its ready posture unchecked."""

    # -- its commands ------------------------------------------------------------------------
    def command_arm(self, joints: np.ndarray, max_velocity: float = 1.5) -> None:
        """Hold the arm's joints at these positions (a setpoint, held until the next one)."""

    def command_base(self, pose: Any, max_velocity: float = 0.5) -> None:
        """Drive the base to a pose (x, y, yaw) in the odometry frame."""

    def command_gripper(self, opening: float, force: float) -> None:
        """Drive the fingers toward an opening (m between them; 0 closes) with at most ``force`` N each."""


@runtime_checkable
class Oracle(Protocol):
    """Ground truth, for the ``oracle`` detector (an ablation) alone: which pixels are which handle."""

    def handle_pixels(self) -> list[tuple[str, np.ndarray]]:
        """Each handle in the last captured frame: its class and its pixel mask."""
