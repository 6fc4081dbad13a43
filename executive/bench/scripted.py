"""A scripted open-the-handle episode without a behaviour tree: for benchmarks, sweeps and tests.

Use ``scripted_open`` to measure what a grasp placed at a given point of the handle frame
achieves; the sequence (pre-grasp, straight approach, close, pull by moving the base) is the one the
behaviours perform, so physics alone decides whether it holds. It aims at the true handle and reads
the true hinge (ground truth): it measures the simulator, not a robot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.behaviours.motions import (
    CartesianMove,
    FollowWithBase,
    GripperMove,
    JointMove,
    MotionState,
    door_path,
    drawer_path,
    grasp_orientation,
)
from handlebt.models.task import ArticulationKind

PRE_GRASP = 0.10  # m out from the grasp point along the handle's x axis


@dataclass
class ScriptedResult:
    grasped: bool
    held_after_pull: bool
    opened: float
    failed_at: str
    sim_time: float


def _run(world, motion, max_ticks: int = 3000) -> MotionState:
    for _ in range(max_ticks):
        state = motion.step()
        if motion.finished:
            return state
        world.step()
    return MotionState.FAILED


def scripted_open(world, grasp_local=(0.0, 0.0, 0.0), pull: float | None = None, speed: float = 0.10,
                  grip_force: float = 40.0) -> ScriptedResult:
    """Grasp the target handle at ``grasp_local`` (handle frame, m) and pull it open.

    ``pull`` is metres for a drawer (default 0.30) or radians for a door (default 75°).
    """
    art = world.target
    box = world.handle_box(art)
    robot = world.robot_interface()
    grasp = box.to_world(grasp_local)
    orientation = grasp_orientation(box.rotation)
    out = box.rotation[:, 0]
    steps = [
        ("ready", lambda: JointMove(robot, robot.posture("ready"))),
        ("open", lambda: GripperMove(robot, close=False)),
        ("pre_grasp", lambda: CartesianMove(robot, grasp + PRE_GRASP * out, orientation, speed=0.4)),
        ("approach", lambda: CartesianMove(robot, grasp, orientation, speed=0.1, timeout=4.0)),
        ("close", lambda: GripperMove(robot, close=True, force=grip_force)),
    ]
    for name, make in steps:
        if _run(world, make()) != MotionState.DONE:
            return ScriptedResult(False, False, world.opening(art), name, world.sim_time)
    grasped = world.is_grasped(art)
    hand_pos, hand_orn = robot.ee_pose()
    hand_rot = Rotation.from_quat(hand_orn).as_matrix()
    if art.kind == ArticulationKind.DRAWER:
        length = 0.30 if pull is None else pull
        path = drawer_path(hand_pos, hand_rot, out)
    else:
        angle = np.radians(75) if pull is None else pull
        path = door_path(hand_pos, hand_rot, art.hinge_point_world, art.hinge_axis_world)
        length = angle * path.radius
    _run(world, FollowWithBase(robot, path, length, speed))
    for _ in range(20):
        world.step()
    return ScriptedResult(grasped, world.is_grasped(art), world.opening(art), "", world.sim_time)
