"""The mobile manipulator in a running simulation: base, arm, gripper, IK and probes.

Use ``MobileManipulator`` through ``handlebt.sim.world.SimWorld``. Commands (base, arm, gripper
targets) are set once and tracked by PyBullet's motors while the world steps; nothing here blocks.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from handlebt.models import quaternions
from handlebt.sim.bullet import connect, p
from handlebt.sim.robot_model import robot_urdf_path
from handlebt.sim.visual_meshes import visual_meshes

ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
BASE_JOINTS = ("base_x", "base_y", "base_yaw")
ARM_FORCES = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
# A forward posture with the hand level, pointing ahead: the IK seed for horizontal approaches.
READY_POSE = (0.0, -0.8, 0.0, -2.9, 0.0, 3.6, 2.356)
# The arm raised back over the base: the posture to perceive from, out of the head camera's view (no pixel
# of it with every joint up to 0.025 rad off; tests/test_sim_world.py).
STOW_POSE = (0.0, -1.7, 0.0, -2.0, 0.0, 1.8, 0.785)
# The arm folded low in front of the base, its wrist at the bottom of the head camera's view (~2 700 pixels
# of 76 800): the stow posture until 2026-12-18, now an IK seed and the arm the detector's training views
# show (sim/robot_views.py), so that it learns to look past the robot's own arm.
FOLDED_POSE = (0.0, -1.2, 0.0, -2.9, 0.0, 1.8, 0.785)
FINGER_OPEN = 0.04
# Seeds tried in turn when IK from the current posture gets stuck (ready, hand turned either way, folded low).
IK_RESTARTS = (READY_POSE, (0.0, -0.8, 0.0, -2.9, 0.0, 3.6, 0.785), (0.0, -0.5, 0.0, -2.4, 0.0, 3.0, 0.785),
               FOLDED_POSE)


@dataclass
class IKResult:
    """An IK solution and how far it is from the target."""

    joints: np.ndarray
    position_error: float
    orientation_error: float
    ok: bool


class MobileManipulator:
    """The robot's joints and commands on one PyBullet client, plus an IK copy on another."""

    POSTURES: ClassVar[dict[str, tuple[float, ...]]] = {"stow": STOW_POSE, "ready": READY_POSE}
    """Named arm postures: stow raises the arm back, out of the camera's view, ready holds the hand
    level, forward."""
    finger_open = FINGER_OPEN  # m: each finger's travel when the hand is fully open

    def __init__(self, client: int, body: int, base_pose: tuple[float, float, float]):
        """Take charge of the robot ``body`` already loaded on ``client`` (a ``handlebt.sim.stage.Stage``'s),
        in whatever state the last world left it, and reset it to ``base_pose``, stowed, hand open."""
        self.client = client
        self.body = body
        self.joint_index: dict[str, int] = {}
        self.link_index: dict[str, int] = {}
        self.limits: dict[str, tuple[float, float]] = {}
        for j in range(p.getNumJoints(self.body, physicsClientId=client)):
            info = p.getJointInfo(self.body, j, physicsClientId=client)
            self.joint_index[info[1].decode()] = j
            self.link_index[info[12].decode()] = j
            self.limits[info[1].decode()] = (info[8], info[9])
        self.arm = [self.joint_index[n] for n in ARM_JOINTS]
        self.fingers = [self.joint_index[n] for n in FINGER_JOINTS]
        self.base = [self.joint_index[n] for n in BASE_JOINTS]
        self.ee_link = self.link_index["panda_grasptarget"]
        self.camera_link = self.link_index["head_camera"]
        self.finger_links = [self.link_index["panda_leftfinger"], self.link_index["panda_rightfinger"]]
        self.lower = np.array([self.limits[n][0] for n in ARM_JOINTS])
        self.upper = np.array([self.limits[n][1] for n in ARM_JOINTS])
        self.grip_force = 0.0
        self.ik_failure_rate = 0.0  # injected faults (SimWorld.inject_faults)
        self.fault_rng = np.random.default_rng(0)  # inject_faults replaces it; drawn from at a fault's rate only
        for link in self.finger_links:
            p.changeDynamics(self.body, link, lateralFriction=1.0, spinningFriction=0.001,
                             frictionAnchor=True, physicsClientId=client)
        self.meshes = visual_meshes(body, client)  # the costly shapes to draw, and their outlines
        self.reset(base_pose, STOW_POSE)
        self._ik = _IKSolver(self)

    # -- state -------------------------------------------------------------------------------

    def reset(self, base_pose: tuple[float, float, float], arm: tuple[float, ...]) -> None:
        self.stepped = False  # until the world's first physics step (see after_physics_step, joint_feedback)
        for joint, value in zip(self.base, base_pose, strict=True):
            p.resetJointState(self.body, joint, value, physicsClientId=self.client)
        for joint, value in zip(self.arm, arm, strict=True):
            p.resetJointState(self.body, joint, value, physicsClientId=self.client)
        for joint in self.fingers:
            p.resetJointState(self.body, joint, FINGER_OPEN, physicsClientId=self.client)
        self.command_base(base_pose)
        self.command_arm(np.array(arm))
        self.command_gripper(FINGER_OPEN, 20.0)

    def after_physics_step(self) -> None:
        """Call when the world has stepped physics: the efforts PyBullet reports are this world's from now."""
        self.stepped = True

    def posture(self, name: str) -> np.ndarray:
        """The arm's joint positions in a named posture (see ``POSTURES``)."""
        return np.array(self.POSTURES[name])

    def joint_feedback(self, joints: list[int]) -> list[tuple]:
        """PyBullet's state of each joint (position, velocity, reaction wrench, motor effort), the efforts as the
        last physics step measured them: none (zeros) before this world's first step, as on a new stage, where
        a reused stage still holds its last world's. Read efforts through it; ``joint_positions`` for poses."""
        states = p.getJointStates(self.body, joints, physicsClientId=self.client)
        if self.stepped:
            return states
        return [(s[0], s[1], (0.0,) * 6, 0.0) for s in states]

    def joint_positions(self, joints: list[int]) -> np.ndarray:
        states = p.getJointStates(self.body, joints, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    @property
    def arm_positions(self) -> np.ndarray:
        return self.joint_positions(self.arm)

    @property
    def base_pose(self) -> np.ndarray:
        return self.joint_positions(self.base)

    def link_pose(self, link: int) -> tuple[np.ndarray, np.ndarray]:
        state = p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array(state[4]), np.array(state[5])

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Position and quaternion (x, y, z, w) of the grasp point between the fingertips."""
        return self.link_pose(self.ee_link)

    def finger_gap(self) -> float:
        """Distance between the fingers' inner faces (m)."""
        return self.finger_readings()[0]

    def finger_readings(self) -> tuple[float, float]:
        """``finger_gap`` (m) and ``grip_force_measured`` (N) from one query of the finger joints: for
        what samples both at every tick (a recording)."""
        left, right = self.joint_feedback(self.fingers)  # plain floats: np.sum was most of this call's ~25 µs
        return float(left[0] + right[0]), float(abs(left[3]) + abs(right[3]))

    def contacts_with(self, body: int, link: int | None = None) -> list[list[tuple]]:
        """Contact points of each finger with ``body`` (or one of its links)."""
        out = []
        for finger in self.finger_links:
            kwargs = {"linkIndexA": finger, "physicsClientId": self.client}
            if link is not None:
                kwargs["linkIndexB"] = link
            out.append(list(p.getContactPoints(self.body, body, **kwargs)))
        return out

    def grip_force_measured(self) -> float:
        """The force the finger motors apply now (N, summed over both fingers)."""
        return self.finger_readings()[1]

    # -- commands ----------------------------------------------------------------------------

    def command_arm(self, joints: np.ndarray, max_velocity: float = 1.5) -> None:
        self.arm_setpoint = np.array(joints, dtype=float)
        for joint, target, force in zip(self.arm, joints, ARM_FORCES, strict=True):
            p.setJointMotorControl2(self.body, joint, p.POSITION_CONTROL, targetPosition=float(target),
                                    force=force, maxVelocity=max_velocity, physicsClientId=self.client)

    def command_base(self, pose: tuple[float, float, float] | np.ndarray, max_velocity: float = 0.5) -> None:
        for joint, target in zip(self.base, pose, strict=True):
            p.setJointMotorControl2(self.body, joint, p.POSITION_CONTROL, targetPosition=float(target),
                                    force=5000.0, maxVelocity=max_velocity, physicsClientId=self.client)

    def command_gripper(self, opening: float, force: float) -> None:
        """Drive each finger toward ``opening``/2 … or fully closed (0) with at most ``force`` N each."""
        self.grip_force = force
        target = float(np.clip(opening / 2 if opening < FINGER_OPEN else FINGER_OPEN, 0.0, FINGER_OPEN))
        for joint in self.fingers:
            p.setJointMotorControl2(self.body, joint, p.POSITION_CONTROL, targetPosition=target, force=force,
                                    maxVelocity=0.1, physicsClientId=self.client)

    def solve_ik(self, position, orientation, base_pose=None, seed=None) -> IKResult:
        """Arm joints that put the grasp point at ``position`` with ``orientation`` (quaternion).

        ``base_pose`` (default: where the base is now) lets a motion plan the arm for where the base
        is being sent. The result's ``ok`` is false when the target is out of reach.
        """
        base = self.base_pose if base_pose is None else np.asarray(base_pose, dtype=float)
        start = self.arm_positions if seed is None else np.asarray(seed, dtype=float)
        return self._ik.solve(np.asarray(position, float), np.asarray(orientation, float), base, start)

    def forward_kinematics(self, joints, base_pose=None) -> tuple[np.ndarray, np.ndarray]:
        """Where the grasp point would be (position, quaternion) with the arm at ``joints`` and the base at
        ``base_pose`` (default: where it is now), by the robot's kinematic model."""
        base = self.base_pose if base_pose is None else np.asarray(base_pose, dtype=float)
        return self._ik.forward(np.asarray(joints, dtype=float), base)

    def holding_efforts(self, arm: np.ndarray, wrist_load: np.ndarray) -> np.ndarray:
        """The torques (N·m) the arm's motors apply to hold it still at ``arm`` (rad) under gravity and the force
        ``wrist_load`` (N: what the wrist's sensor reads less its unloaded reading, in the hand's frame), by the
        robot's own model (its URDF): what a torque-residual observer compares the measured efforts with."""
        return self._ik.holding_efforts(np.asarray(arm, dtype=float), np.asarray(wrist_load, dtype=float))

    def reachable(self, position, orientation, base_pose=None) -> IKResult:
        """Whether any arm posture reaches the pose: IK from the current posture, then from fixed restarts.

        Use it to check a goal is feasible; follow a path with ``solve_ik`` seeded from the
        current posture so the arm moves continuously.
        """
        if self.ik_failure_rate > 0 and self.fault_rng.random() < self.ik_failure_rate:  # an injected fault
            return IKResult(self.arm_positions, float("inf"), float("inf"), False)
        best = self.solve_ik(position, orientation, base_pose)
        for seed in IK_RESTARTS:
            if best.ok:
                break
            candidate = self.solve_ik(position, orientation, base_pose, seed=seed)
            if candidate.position_error < best.position_error:
                best = candidate
        return best

    def close(self) -> None:
        self._ik.close()


IK_DAMPING = 0.03**2 * np.eye(6)  # damped least squares with damping 0.03 (made once, not per solve)
IK_DAMPING.setflags(write=False)

_kinematic_models: dict[int, tuple[int, int]] = {}


def _kinematic_model() -> tuple[int, int]:
    """The robot's kinematic model on a private DIRECT client (client, body), loaded once per process.

    Every world's IK shares it: loading the robot's meshes is most of what building a world costs, and
    the solver sets every joint it reads before each use, so nothing of one episode reaches the next.
    """
    pid = os.getpid()  # a forked child cannot use its parent's client
    model = _kinematic_models.get(pid)
    if model is None or not p.isConnected(model[0]):
        client = connect()
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=client)  # as the world (stage.py): holding_efforts
        model = (client, p.loadURDF(robot_urdf_path(), useFixedBase=True, physicsClientId=client))
        _kinematic_models[pid] = model
    return model


class _IKSolver:
    """Damped least squares on the Jacobian, with joint-limit clamping, on the process's kinematic model.

    PyBullet's built-in IK is ~5 cm off with limits on; this converges to sub-millimetre.
    """

    def __init__(self, robot: MobileManipulator):
        self.client, self.body = _kinematic_model()
        self.robot = robot
        self.movable = [j for j in range(p.getNumJoints(self.body, physicsClientId=self.client))
                        if p.getJointInfo(self.body, j, physicsClientId=self.client)[2] != p.JOINT_FIXED]
        self.arm_columns = [self.movable.index(j) for j in robot.arm]
        self.joints = [*robot.base, *robot.arm]  # what a solve sets on the kinematic model, in one call

    def close(self) -> None:
        """Nothing to release: the kinematic model stays loaded for the process's next world."""

    def holding_efforts(self, arm: np.ndarray, wrist_load: np.ndarray) -> np.ndarray:
        """See ``MobileManipulator.holding_efforts``: gravity's torques by inverse dynamics at rest, and the
        Jacobian's transpose times the load the wrist carries (the hand's pull on the arm, which the motors hold)."""
        body, link, client = self.body, self.robot.ee_link, self.client
        values = [0.0, 0.0, 0.0, *(float(v) for v in arm), FINGER_OPEN, FINGER_OPEN]
        p.resetJointStatesMultiDof(body, [*self.joints, *self.robot.fingers], [[v] for v in values],
                                   physicsClientId=client)
        state = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=client)
        zeros = [0.0] * len(values)
        gravity = np.array(p.calculateInverseDynamics(body, values, zeros, zeros, physicsClientId=client))
        lin, ang = p.calculateJacobian(body, link, state[2], values, zeros, zeros, physicsClientId=client)
        turn = np.array(state[5])
        load = np.concatenate([quaternions.rotate(turn, wrist_load[:3]), quaternions.rotate(turn, wrist_load[3:])])
        return (gravity + np.array((*lin, *ang)).T @ load)[self.arm_columns]

    def forward(self, arm: np.ndarray, base: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The grasp point's pose (position, quaternion) on the kinematic model at ``arm`` and ``base``."""
        p.resetJointStatesMultiDof(self.body, self.joints, [[float(v)] for v in (*base, *arm)],
                                   physicsClientId=self.client)
        state = p.getLinkState(self.body, self.robot.ee_link, computeForwardKinematics=True,
                               physicsClientId=self.client)
        return np.array(state[4]), np.array(state[5])

    def solve(self, position, orientation, base, start, iterations: int = 150) -> IKResult:
        target = np.asarray(orientation, dtype=float) / np.linalg.norm(orientation)
        lower, upper = self.robot.lower, self.robot.upper
        q = np.clip(start.copy(), lower, upper)
        # an iteration is ~50 µs, most of it PyBullet's and numpy's handling of their arguments: pass them
        # plain floats, made once per solve where they do not change
        body, link, client, columns = self.body, self.robot.ee_link, self.client, self.arm_columns
        base_values = [float(v) for v in base]
        fingers = [FINGER_OPEN, FINGER_OPEN]
        zeros = [0.0] * (len(base_values) + len(q) + len(fingers))
        pos_err = rot_err = np.inf
        for _ in range(iterations):
            arm_values = q.tolist()
            # the kinematic model's base and arm where they are asked to be, in one call
            p.resetJointStatesMultiDof(body, self.joints, [[v] for v in base_values + arm_values],
                                       physicsClientId=client)
            state = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=client)
            ee_pos, ee_orn = np.array(state[4]), np.array(state[5])
            e_pos = position - ee_pos
            e_rot = quaternions.to_rotvec(quaternions.multiply(target, quaternions.inverse(ee_orn)))
            pos_err, rot_err = quaternions.length(e_pos), quaternions.length(e_rot)
            if pos_err < 5e-4 and rot_err < 5e-3:
                break
            lin, ang = p.calculateJacobian(body, link, state[2], base_values + arm_values + fingers, zeros, zeros,
                                           physicsClientId=client)
            jac = np.array((*lin, *ang))[:, columns]
            error = np.concatenate([e_pos, e_rot])
            dq = jac.T @ np.linalg.solve(jac @ jac.T + IK_DAMPING, error)
            norm = quaternions.length(dq)
            if norm > 0.3:
                dq *= 0.3 / norm
            q = np.minimum(np.maximum(q + dq, lower), upper)  # np.clip's result, without its dispatch
        ok = pos_err < 3e-3 and rot_err < 0.03
        return IKResult(q, pos_err, rot_err, ok)
