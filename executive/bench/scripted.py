"""Scripted open-the-handle episodes without a behaviour tree: for benchmarks, sweeps and tests.

Use ``scripted_open`` to measure what a grasp placed at a given point of the handle frame achieves: the
shortest sequence (pre-grasp, straight approach, close, a stiff pull by moving the base), so physics alone
decides whether it holds. Use ``scripted_skills`` to time what the tree itself costs: the shipped trees' skills'
own motions, in their order and with their settings (settle, guarded approach, centring close, compliant pull
with its contact watch), as a plain script. Both aim at the true handle and read the true hinge (ground truth):
they measure the simulator and the motions, not a robot.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.behaviours.articulation import MAX_HELD_AT
from handlebt.behaviours.compliance import ArticulationTracker, CentringClose, CompliantFollow, GuardedSqueeze
from handlebt.behaviours.contact import ContactWatch, GuardedMove
from handlebt.behaviours.grasping import hand_drawn_in, ready_clear_of
from handlebt.behaviours.motions import (
    BaseMove,
    CartesianMove,
    FollowWithBase,
    GripperMove,
    JointMove,
    Motion,
    MotionState,
    Settle,
    door_path,
    drawer_path,
    grasp_orientation,
    standing_choice,
)
from handlebt.behaviours.sensing import wrist_reading
from handlebt.executive.core.registry import default_registry
from handlebt.models.articulation import ArticulationModel
from handlebt.models.task import ArticulationKind

PRE_GRASP = 0.10  # m out from the grasp point along the handle's x axis
BAR_HANDLES = ("horizontal_bar", "vertical_bar")  # what ``scripted_skills`` grasps and pulls as the skills do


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


def _run_watched(world, motion: Motion, watch: ContactWatch, max_ticks: int = 3000) -> MotionState:
    """``_run`` with the pull's contact watch checked every step, as the pull skill does: stop on contact."""
    for _ in range(max_ticks):
        state = motion.step()
        if motion.finished:
            return state
        if watch.touched() is not None:
            motion.stop()
            return MotionState.FAILED
        world.step()
    return MotionState.FAILED


def _default(node_type: str, param: str) -> float:
    """A node type's declared default: the script uses the skills' settings from where they are declared."""
    return float(default_registry()[node_type].declared(param).default)


def scripted_skills(world, pull: float | None = None) -> ScriptedResult:
    """The skills' own motions for opening the target handle, in the order a shipped tree runs them and with their
    declared defaults (``approach``: ready posture, pre-grasp, settle, guarded approach; ``grasp``: centring close,
    then squeeze; ``pull``: compliant, its contact watch on), with the true handle and hinge where the tree has
    perception's: a tree episode's time less this is what the tree, perception and the sensing around them cost.

    ``pull`` is metres for a drawer or radians for a door (default: the pull skill's ``distance`` or ``angle``).
    For a bar handle (a drawer's, a fridge's); a knob or a lever is turned or pressed first, by skills of their own.
    """
    speed, pre_grasp = _default("approach", "speed"), _default("approach", "pre_grasp")
    touch_force, grip_force = _default("grasp", "touch_force"), _default("grasp", "force")
    squeeze_limit = _default("grasp", "squeeze_limit")
    pull_speed = _default("pull", "speed")
    art = world.target
    if art.handle_class not in BAR_HANDLES:
        raise ValueError(f"scripted_skills opens a bar handle, not a {art.handle_class}")
    box = world.handle_box(art)
    robot = world.robot_interface()
    out = box.rotation[:, 0]
    ready = robot.posture("ready")
    choice = standing_choice(robot, box.centre, box.rotation, pre_grasp, ready)  # as the approach skill chooses
    if choice is None:
        return ScriptedResult(False, False, world.opening(art), "unreachable", world.sim_time)
    orientation, standing = choice
    tare = np.zeros(6)

    def draw_in() -> Motion | None:
        drawn = hand_drawn_in(robot, standing, box.centre, out, pre_grasp)
        return None if drawn is None else CartesianMove(robot, drawn, robot.ee_pose()[1], speed=0.4)

    def guarded_approach() -> Motion:
        tare[:] = wrist_reading(robot)  # on the settled arm, the hand touching nothing: as the approach skill tares
        return GuardedMove(robot, box.centre, orientation, tare.copy(), speed=speed)

    steps: list[tuple[str, Callable[[], Motion | None]]] = [
        ("open", lambda: GripperMove(robot, close=False)),
        ("ready", lambda: JointMove(robot, ready_clear_of(robot, ready, box.centre, out, pre_grasp))),
        ("draw_in", draw_in),
        ("reposition", lambda: BaseMove(robot, standing)),
        ("pre_grasp", lambda: CartesianMove(robot, box.centre + pre_grasp * out, orientation, speed=0.4)),
        ("settle", lambda: Settle(robot)),
        ("approach", guarded_approach),
        ("close", lambda: CentringClose(robot, min(touch_force, grip_force), tare.copy())),
        ("squeeze", lambda: GuardedSqueeze(robot, touch_force, grip_force, squeeze_limit, tare.copy())
         if grip_force > touch_force else None),
    ]
    for name, make in steps:
        motion = make()
        if motion is not None and _run(world, motion) != MotionState.DONE:
            return ScriptedResult(False, False, world.opening(art), name, world.sim_time)
    grasped = world.is_grasped(art)
    hand_position, hand_orientation = robot.ee_pose()
    approach_axis = Rotation.from_quat(hand_orientation).as_matrix()[:, 2]
    held_at = float(np.clip((box.centre - hand_position) @ approach_axis, 0.0, MAX_HELD_AT))  # as the pull finds it
    if art.kind == ArticulationKind.DRAWER:
        model = ArticulationModel(ArticulationKind.DRAWER, axis=out.copy(), evidence="the true drawer")
        goal = _default("pull", "distance") if pull is None else pull
    else:
        model = ArticulationModel(ArticulationKind.DOOR, hinge_point=np.asarray(art.hinge_point_world, dtype=float),
                                  hinge_axis=np.asarray(art.hinge_axis_world, dtype=float), evidence="the true hinge")
        goal = float(np.radians(_default("pull", "angle"))) if pull is None else pull
    tracker = ArticulationTracker(model, hand_position + approach_axis * held_at)
    length = tracker.arc_length(goal)
    follow = CompliantFollow(robot, tracker, goal, pull_speed, tare.copy(), held_at,
                             timeout=5.0 + 2 * length / pull_speed)
    failed_at = "" if _run_watched(world, follow, ContactWatch(robot, tare.copy())) == MotionState.DONE else "pull"
    return ScriptedResult(grasped, world.is_grasped(art), world.opening(art), failed_at, world.sim_time)
