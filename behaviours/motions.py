"""Non-blocking motions of the robot, advanced one control step at a time, through its commands alone.

Use a motion by creating it, then calling ``Motion.step`` once per control tick until its
``state`` is ``done`` or ``failed`` (with a typed ``reason``: ``unreachable``, ``timeout``, and a
``detail``). They command the robot only as a real one is commanded (joint and base setpoints, the
gripper, IK on its kinematic model) and read only its joint states. Behaviours wrap these; scripted
episodes (benchmarks, sweeps) drive them in a plain loop. A motion streams its setpoints, one a step, so a
command the driver refuses (``DriverError``) is superseded by the next: it rides through refusals for up to
``RIDE_THROUGH`` and fails with ``driver_error`` when the driver keeps refusing.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.behaviours.robot import DriverError, Robot
from handlebt.executive.core.behaviour import FailureReason
from handlebt.models import quaternions


class MotionState(StrEnum):
    RUNNING = "running"
    DONE = "done"
    FAILED = "failed"


RIDE_THROUGH = 0.25
"""s: how long a motion holds on while the driver refuses its setpoints (the robot keeps the last one it took)
before it fails with ``driver_error``: 15 steps of a 60 Hz stream, long enough for a lost packet or a
controller's brief refusal, short enough that a driver that is down stops the skill at once."""

TRACKING_LAG = 0.015  # m: a path advances only while the robot is within this of where it should be


class Motion:
    """Base class: ``state`` is running, done or failed; ``reason`` and ``detail`` say why it failed."""

    def __init__(self, robot: Robot, timeout: float):
        self.robot = robot
        self.state = MotionState.RUNNING
        self.reason: FailureReason | None = None
        self.detail = ""
        self.elapsed = 0.0
        self.timeout = timeout
        self.refused_for = 0.0  # s the driver has refused this motion's setpoints without a break

    @property
    def finished(self) -> bool:
        return self.state != MotionState.RUNNING

    def fail(self, reason: FailureReason, detail: str = "") -> MotionState:
        self.state, self.reason, self.detail = MotionState.FAILED, reason, detail
        return self.state

    ends_at_timeout = False
    """Whether running out of time ends the motion as done rather than failed (one that waits for something that
    may not quite happen, and whose result is checked after it)."""

    def step(self) -> MotionState:
        if self.state != MotionState.RUNNING:
            return self.state
        if self.ends_at_timeout and self.elapsed + self.robot.control_dt > self.timeout:
            self.state = MotionState.DONE
            return self.state
        self.elapsed += self.robot.control_dt
        if self.elapsed > self.timeout:
            return self.fail(FailureReason.TIMEOUT, f"not finished after {self.timeout:g} s")
        try:
            state = self._step()
        except DriverError as exc:
            self.refused_for += self.robot.control_dt
            if self.refused_for > RIDE_THROUGH:
                return self.fail(FailureReason.DRIVER_ERROR, f"{exc}, for {self.refused_for:.2f} s on end")
            return self.state
        self.refused_for = 0.0
        return state

    def _step(self) -> MotionState:
        raise NotImplementedError

    def stop(self) -> None:
        """Hold where the robot is now (called when a motion is interrupted)."""
        self.robot.command_arm(self.robot.arm_positions)
        self.robot.command_base(self.robot.base_pose)


def grasp_orientation(rotation: np.ndarray) -> np.ndarray:
    """The hand quaternion that approaches a handle along its -x axis, fingers closing along its z.

    A parallel gripper closes the same either way round; of the two, take the one whose finger axis
    points down (as in the ready posture), so reaching a grasp never twists the wrist half a turn.
    """
    approach = -rotation[:, 0]
    fingers = rotation[:, 2] if rotation[2, 2] <= 0 else -rotation[:, 2]
    return Rotation.from_matrix(np.column_stack([np.cross(fingers, approach), fingers, approach])).as_quat()


def grasp_orientations(rotation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``grasp_orientation``, then the same grasp with the hand turned half a turn about its approach axis (a
    parallel gripper holds the same either way round): for a vertical bar, whose fingers close level, the
    first may put the wrist past its joint's limit where the second does not."""
    first = grasp_orientation(rotation)
    return first, (Rotation.from_quat(first) * Rotation.from_rotvec([0.0, 0.0, np.pi])).as_quat()


class PathMove(Motion):
    """Base class: carry the hand along a path of poses, the arm alone, by IK at every control step.

    Subclasses set ``start``, ``goal`` (the path's last position), ``duration``, ``tolerance`` and
    ``pose_at``. The path waits for a hand that has fallen behind (a stalled controller, a handle
    that will not move), and is done once the hand is within ``tolerance`` of the goal.
    """

    path_name = "the path"
    start: np.ndarray
    goal: np.ndarray
    duration: float
    tolerance: float
    progress: float

    def pose_at(self, fraction: float) -> tuple[np.ndarray, np.ndarray]:
        """The hand's position and quaternion after ``fraction`` (0 to 1) of the path."""
        raise NotImplementedError

    def advance(self) -> float:
        """The share of the path to move on by this control step (a subclass may slow parts of it)."""
        return self.robot.control_dt / self.duration

    def _step(self) -> MotionState:
        hand, _ = self.robot.ee_pose()
        if quaternions.length(hand - self.pose_at(self.progress)[0]) < TRACKING_LAG:
            self.progress = min(1.0, self.progress + self.advance())
        waypoint, orientation = self.pose_at(self.progress)
        solution = self.robot.solve_ik(waypoint, orientation)
        if not solution.ok:
            return self.fail(FailureReason.UNREACHABLE, f"no IK solution along {self.path_name}")
        self.robot.command_arm(solution.joints)
        if self.progress >= 1.0 and np.linalg.norm(self.robot.ee_pose()[0] - self.goal) < self.tolerance:
            self.state = MotionState.DONE
        return self.state


class CartesianMove(PathMove):
    """Move the grasp point in a straight line to a pose at ``speed`` m/s."""

    def __init__(self, robot, position, orientation, speed: float = 0.2, tolerance: float = 0.004,
                 timeout: float = 8.0):
        super().__init__(robot, timeout)
        self.goal = np.asarray(position, dtype=float)
        self.goal_orn = np.asarray(orientation, dtype=float)
        self.start, start_orn = self.robot.ee_pose()
        self.distance = float(np.linalg.norm(self.goal - self.start))
        self.start_orn = start_orn / np.linalg.norm(start_orn)
        self.goal_unit = self.goal_orn / np.linalg.norm(self.goal_orn)
        turn = float((Rotation.from_quat(self.goal_orn) * Rotation.from_quat(start_orn).inv()).magnitude())
        self.duration = max(self.distance / speed, turn / 1.0, robot.control_dt)  # 1 rad/s for turning
        self.speed = speed
        self.tolerance = tolerance
        self.progress = 0.0
        final = self.robot.reachable(self.goal, self.goal_orn)
        if not final.ok:
            self.fail(FailureReason.UNREACHABLE, f"IK residual {final.position_error * 1000:.0f} mm" if np.isfinite(
                final.position_error) else "no IK solution")

    def pose_at(self, fraction: float) -> tuple[np.ndarray, np.ndarray]:
        return self.start + fraction * (self.goal - self.start), quaternions.slerp(self.start_orn, self.goal_unit,
                                                                                   fraction)


def straight_line_reachable(robot: Robot, position: np.ndarray, orientation: np.ndarray, samples: int = 6) -> bool:
    """Whether the arm can carry the grasp point in a straight line from where it is to this pose, as
    ``CartesianMove`` does (IK at points along the way, each from the last one's posture): a goal the arm reaches
    may still lie past poses it cannot take from its posture on the way (a wrist at its limit)."""
    start, start_orn = robot.ee_pose()
    seed = robot.arm_positions
    for fraction in np.linspace(0.0, 1.0, samples + 1)[1:]:
        solution = robot.solve_ik(start + fraction * (np.asarray(position) - start),
                                  quaternions.slerp(start_orn / np.linalg.norm(start_orn),
                                                    np.asarray(orientation) / np.linalg.norm(orientation), fraction),
                                  seed=seed)
        if not solution.ok:
            return False
        seed = solution.joints
    return True


class ArcMove(PathMove):
    """Turn the hand about an axis through ``pivot`` by ``angle`` (rad) at ``speed`` rad/s, the arm alone
    (the base still): the hand's position swings round the pivot and its orientation turns with it, as
    when it holds a lever turning on its shaft."""

    path_name = "the arc"

    def __init__(self, robot, pivot, axis, angle: float, speed: float = 0.5, tolerance: float = 0.006,
                 timeout: float = 6.0):
        super().__init__(robot, timeout)
        self.pivot = np.asarray(pivot, dtype=float)
        self.axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        self.angle, self.tolerance = float(angle), tolerance
        self.start, start_orn = self.robot.ee_pose()
        self.start_orn = start_orn / np.linalg.norm(start_orn)
        self.duration = max(abs(self.angle) / speed, robot.control_dt)
        self.progress = 0.0
        self.goal, goal_orn = self.pose_at(1.0)
        final = self.robot.reachable(self.goal, goal_orn)
        if not final.ok:
            self.fail(FailureReason.UNREACHABLE, f"the arc's end is out of reach (IK residual "
                                                 f"{final.position_error * 1000:.0f} mm)")

    def pose_at(self, fraction: float) -> tuple[np.ndarray, np.ndarray]:
        turn = quaternions.from_rotvec(self.axis * self.angle * fraction)
        return self.pivot + quaternions.rotate(turn, self.start - self.pivot), quaternions.multiply(turn,
                                                                                                 self.start_orn)

    def turned(self) -> float:
        """How far the hand has turned about the axis so far (rad), by its own orientation."""
        _, orientation = self.robot.ee_pose()
        relative = quaternions.multiply(orientation / np.linalg.norm(orientation), quaternions.inverse(self.start_orn))
        return float(quaternions.to_rotvec(relative) @ self.axis)


class JointMove(Motion):
    """Drive the arm's joints to a posture (stowing for perception, the ready pose before reaching)."""

    def __init__(self, robot, joints, max_velocity: float = 1.5, tolerance: float = 0.01, timeout: float = 6.0):
        super().__init__(robot, timeout)
        self.goal = np.asarray(joints, dtype=float)
        self.tolerance, self.max_velocity = tolerance, max_velocity
        self.robot.command_arm(self.goal, max_velocity=max_velocity)

    def _step(self) -> MotionState:
        if np.max(np.abs(self.robot.arm_positions - self.goal)) < self.tolerance:
            self.state = MotionState.DONE
        else:
            self.robot.command_arm(self.goal, max_velocity=self.max_velocity)  # a setpoint is held, not sent once
        return self.state


class BaseMove(Motion):
    """Drive the holonomic base to a planar pose (x, y, yaw) in the world, the arm held still."""

    def __init__(self, robot, pose, speed: float = 0.3, tolerance: float = 0.005, timeout: float = 15.0):
        super().__init__(robot, timeout)
        goal = np.asarray(pose, dtype=float).copy()
        yaw = self.robot.base_pose[2]
        goal[2] = yaw + (goal[2] - yaw + np.pi) % (2 * np.pi) - np.pi  # turn the short way
        self.goal, self.tolerance, self.speed = goal, tolerance, speed
        self.hold = self.robot.arm_setpoint
        self.robot.command_base(goal, max_velocity=speed)
        self.robot.command_arm(self.hold)

    def _step(self) -> MotionState:
        error = self.robot.base_pose - self.goal
        turn_left = (error[2] + np.pi) % (2 * np.pi) - np.pi  # odometry reads yaw within ±pi; the goal may lie past
        if np.hypot(error[0], error[1]) < self.tolerance and abs(turn_left) < 0.01:
            self.state = MotionState.DONE
        else:
            self.robot.command_base(self.goal, max_velocity=self.speed)
            self.robot.command_arm(self.hold)
        return self.state


STANDING_DISTANCES = (0.67, 0.62, 0.72, 0.57, 0.52, 0.77)  # grasp point ahead of the base origin, m


def standing_pose(robot, grasp, orientation, out_axis, pre_grasp: float, seed_posture) -> np.ndarray | None:
    """A base pose facing the handle from which the pre-grasp and the grasp are both within reach.

    Tries standing distances nearest the nominal first; ``None`` when none of them reaches.
    """
    grasp = np.asarray(grasp, dtype=float)
    out = np.asarray(out_axis, dtype=float)
    ahead = -np.array([out[0], out[1], 0.0])
    if np.linalg.norm(ahead) < 1e-6:
        return None
    ahead /= np.linalg.norm(ahead)
    yaw = float(np.arctan2(ahead[1], ahead[0]))
    for distance in STANDING_DISTANCES:
        base = np.array([grasp[0] - distance * ahead[0], grasp[1] - distance * ahead[1], yaw])
        if all(robot.solve_ik(target, orientation, base_pose=base, seed=seed_posture).ok
               for target in (grasp + pre_grasp * out, grasp)):
            return base
    return None


def standing_choice(robot, grasp, rotation, pre_grasp: float, seed_posture) -> tuple[np.ndarray, np.ndarray] | None:
    """The hand's orientation and the base pose to grasp a handle whose box turns by ``rotation`` at ``grasp``: the
    first of ``grasp_orientations`` that some ``standing_pose`` reaches, with that pose; ``None`` when none does."""
    out = np.asarray(rotation)[:, 0]
    for orientation in grasp_orientations(rotation):
        pose = standing_pose(robot, grasp, orientation, out, pre_grasp, seed_posture)
        if pose is not None:
            return orientation, pose
    return None


FINGERS_STILL = 2e-4  # m the gap may change in a control step while the fingers are still (a reading's resolution
# and noise: closing fingers move ~3 mm a step)


ARM_STILL = 0.02  # rad/s: an arm whose every joint is slower than this has stopped
STILL_FOR = 3  # control steps the arm stays still before it counts as settled


class Settle(Motion):
    """Hold the arm at its setpoint until it has stopped (every joint slower than ``ARM_STILL`` for ``STILL_FOR``
    steps), or ``timeout`` has passed: use it before reading the wrist's tare, which an arm still stopping
    puts off by the hand's inertia (a kilogram decelerating at 10 m/s² reads 10 N). Running out of time is not
    a failure: the arm holds, and the tare is read as it is."""

    def __init__(self, robot: Robot, timeout: float = 0.5):
        super().__init__(robot, timeout)
        self.held = False  # commanded at the first step, so a refused command rides through like any other
        self.still = 0

    ends_at_timeout = True

    def _step(self) -> MotionState:
        if not self.held:
            self.robot.command_arm(self.robot.arm_setpoint)
            self.held = True
        moving = float(np.max(np.abs(self.robot.arm_velocities())))
        self.still = self.still + 1 if moving < ARM_STILL else 0
        if self.still >= STILL_FOR:
            self.state = MotionState.DONE
        return self.state

    def stop(self) -> None:
        self.robot.command_arm(self.robot.arm_setpoint)


GRIPPER_OPEN = 0.08  # m: the opening commanded to open the fingers (wider than they open: all the way)


class GripperMove(Motion):
    """Open or close the fingers with a force limit; done when the fingers stop moving."""

    def __init__(self, robot, close: bool, force: float = 40.0, timeout: float = 2.0):
        super().__init__(robot, timeout)
        self.robot.command_gripper(0.0 if close else GRIPPER_OPEN, force)
        self.last_gap = self.robot.finger_gap()
        self.still = 0

    # Fingers still creeping after the timeout have closed as far as they will: whether they
    # hold is for the grasp check to say, so running out of time is not a failure here.
    ends_at_timeout = True

    def _step(self) -> MotionState:
        gap = self.robot.finger_gap()
        self.still = self.still + 1 if abs(gap - self.last_gap) < FINGERS_STILL else 0
        self.last_gap = gap
        if self.elapsed > 0.15 and self.still >= 6:
            self.state = MotionState.DONE
        return self.state

    def stop(self) -> None:
        pass


class FollowWithBase(Motion):
    """Carry the hand along a fixed path by moving the base, the arm held still: a stiff pull, for scripted
    episodes that know the true path and for ``pull``'s ``control: stiff`` baseline (``CompliantFollow``,
    in ``handlebt.behaviours.compliance``, yields to the handle instead).

    ``path(s)`` gives the hand's world pose (position, rotation matrix) after ``s`` metres.
    """

    def __init__(self, robot, path, length: float, speed: float, timeout: float = 20.0):
        super().__init__(robot, timeout)
        self.path, self.length, self.speed = path, length, speed
        self.base_in_hand = base_in_hand(self.robot)
        self.hold = self.robot.arm_setpoint
        self.s = 0.0
        self.target: np.ndarray | None = None

    def _step(self) -> MotionState:
        current = self.robot.base_pose
        if self.target is None or quaternions.length(current[:2] - self.target[:2]) < TRACKING_LAG:
            self.s = min(self.length, self.s + self.speed * self.robot.control_dt)  # else wait for the base
        position, rotation = self.path(self.s)
        self.target = base_carrying(self.robot, position, rotation, self.base_in_hand)
        self.robot.command_base(self.target, max_velocity=1.0)
        self.robot.command_arm(self.hold)
        if self.s >= self.length:
            self.state = MotionState.DONE
        return self.state


def base_in_hand(robot: Robot) -> np.ndarray:
    """The base's pose in the hand's frame now (4×4): held fixed while the base carries the hand."""
    hand_pos, hand_orn = robot.ee_pose()
    return np.linalg.inv(_pose(hand_pos, Rotation.from_quat(hand_orn).as_matrix())) @ _planar(robot.base_pose)


def hand_carried_to(robot, base_pose) -> np.ndarray:
    """Where the grasp point would be (odometry frame) with the base at ``base_pose`` (x, y, yaw) and the arm as it
    is now: the hand carried rigidly by the base."""
    return (_planar(base_pose) @ np.linalg.inv(base_in_hand(robot)))[:3, 3]


def base_carrying(robot: Robot, position, rotation, in_hand: np.ndarray) -> np.ndarray:
    """The base pose (x, y, yaw; the yaw the short way from the base's) that puts the hand, the arm as it is
    when ``in_hand`` was taken (``base_in_hand``), at ``position`` with ``rotation``."""
    base = _pose(position, rotation) @ in_hand
    yaw, current = float(np.arctan2(base[1, 0], base[0, 0])), robot.base_pose[2]
    return np.array([base[0, 3], base[1, 3], current + (yaw - current + np.pi) % (2 * np.pi) - np.pi])


def _pose(position, rotation) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = position
    return out


def _planar(base) -> np.ndarray:
    x, y, yaw = base
    return _pose((x, y, 0.0), Rotation.from_euler("z", yaw).as_matrix())


def drawer_path(start_position, start_rotation, direction):
    """A straight pull along ``direction`` (unit vector, world)."""
    direction = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    return lambda s: (np.asarray(start_position) + s * direction, start_rotation)


def door_path(start_position, start_rotation, hinge_point, hinge_axis):
    """An arc about the hinge; ``s`` is arc length at the hand's radius."""
    hinge_point = np.asarray(hinge_point, dtype=float)
    offset = np.asarray(start_position) - hinge_point
    axis = np.asarray(hinge_axis, dtype=float) / np.linalg.norm(hinge_axis)
    radius = float(np.linalg.norm(offset - axis * (offset @ axis)))

    def path(s: float):
        turn = Rotation.from_rotvec(axis * (s / radius)).as_matrix()
        return hinge_point + turn @ offset, turn @ start_rotation

    path.radius = radius
    return path
