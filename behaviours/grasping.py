"""Grasping skills: where to grasp, reaching it, closing the hand, checking, letting go, backing off.

A grasp attempt is ``sample_grasp`` → ``approach`` → ``grasp`` → ``verify: {check: grasp}``. Each
sample starts a new ``GraspAttempt`` in the episode's record; the world's referee
scores its outcome (``fail``, ``grasp``, ``grasp+pull``) from ground truth when it is over, never from
what the tree believed.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from py_trees.common import Status
from scipy.spatial.transform import Rotation

from handlebt.behaviours.compliance import CentringClose, GuardedSqueeze
from handlebt.behaviours.contact import GuardedMove
from handlebt.behaviours.handles import bar_thickness, grasp_target, handle_of, is_knob, perceived_handle
from handlebt.behaviours.model_files import load_grasp_model
from handlebt.behaviours.motion_behaviour import MotionBehaviour, Phase, PhaseFailure
from handlebt.behaviours.motions import (
    BaseMove,
    CartesianMove,
    GripperMove,
    JointMove,
    MotionState,
    Settle,
    grasp_orientations,
    hand_carried_to,
    standing_choice,
    straight_line_reachable,
)
from handlebt.behaviours.robot import Robot
from handlebt.behaviours.sensing import WRIST_TARE, grip, wrist_reading, wrist_tare
from handlebt.behaviours.skill import Skill
from handlebt.executive.core.behaviour import FailureReason, ParameterError
from handlebt.executive.core.context import EpisodeContext
from handlebt.executive.core.params import Param
from handlebt.executive.core.registry import node
from handlebt.models.grasp_model import MIN_SAMPLES, GraspModel
from handlebt.models.handle import GraspSample
from handlebt.models.task import OPEN_ENOUGH, ArticulationKind, GraspAttempt, Outcome, PullMeasurement, format_opening


@node("sample_grasp", category="grasping", params=(
    Param("handle", "mapping", "The handle to grasp (a detection).", "{handle}", value_type="handle"),
    Param("model", "str", "A W-MLE grasp model file (written by `handlebt train`; relative to the tree, "
                          "else to the working folder). Missing, for another handle class, or fitted on "
                          "too little data: sample uniformly instead.", None, nullable=True),
    Param("min_samples", "int", "Attempts a model must have been fitted on to be used.", MIN_SAMPLES,
          minimum=1, maximum=1_000_000),
    Param("spread", "float", "Scale of the model's standard deviations: 1 samples as fitted (for collecting "
                             "training rollouts), below 1 nearer the mean (for using what was learned).", 1.0,
          minimum=0.05, maximum=3.0),
    Param("margin", "float", "How much the handle's 3D box is inflated on every side; samples stay inside it.",
          0.01, unit="m", minimum=0.0, maximum=0.2),
    Param("output", "str", "Blackboard key the grasp sample is written to.", "grasp", blackboard=False,
          direction="out", value_type="grasp"),
))
class SampleGrasp(Skill):
    """Draw a grasp position in the handle's frame: from the W-MLE Gaussian, or uniformly in the inflated box.

    Writes ``position`` (handle frame), ``world``, ``source`` (gaussian or uniform, and why uniform) and
    the handle box to the blackboard, and starts a new grasp attempt in the episode's record.
    """

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self._models: dict[str, GraspModel | None] = {}
        if isinstance(params["model"], str):
            self._model_at(params["model"])  # a malformed file stops the run before it starts

    def _model_at(self, written: str) -> GraspModel | None:
        """The model file a tree names (None when it does not exist); InputError when malformed."""
        if written not in self._models:
            path = self.ctx.resolve_path(written)
            if not path.is_file() and not Path(written).is_absolute() and Path(written).is_file():
                path = Path(written)
            self._models[written] = load_grasp_model(path, written) if path.is_file() else None
        return self._models[written]

    def _choose_model(self, handle_class: str | None) -> tuple[GraspModel | None, str]:
        written = self.param("model")
        if written is None:
            return None, "no model given"
        model = self._model_at(written)
        if model is None:
            return None, f"no model file at {written}"
        if model.handle_class != handle_class:
            return None, f"{written} is for {model.handle_class} handles, this is a {handle_class}"
        usable, why_not = model.usable(self.param("min_samples"))
        return (model, "") if usable else (None, f"{written} was {why_not}")

    def step(self) -> Status:
        handle = perceived_handle(self)
        box = handle.box
        bounds = box.half_extents + self.param("margin")
        model, why_not = self._choose_model(handle.handle_class)
        if model is not None:
            local = model.sample(self.ctx.rng, bounds, self.param("spread"))
        else:
            local = self.ctx.rng.uniform(-bounds, bounds)
        attempt = GraspAttempt(position=local.round(5).tolist(), world=box.to_world(local).round(5).tolist(),
                               source="gaussian" if model is not None else "uniform",
                               handle_class=handle.handle_class,
                               model_id=model.model_id if model is not None else None,
                               fallback=None if model is not None else why_not, detector=handle.detector)
        self.ctx.record.begin_attempt(attempt)
        gaussian = None if model is None else {"mean": model.mean.tolist(), "covariance": model.covariance.tolist()}
        self.ctx.blackboard.set(self.params["output"], GraspSample.of(attempt, box, gaussian))
        x, y, z = (100 * local).round(1)
        self.feedback_message = f"{attempt.source} sample at ({x}, {y}, {z}) cm in the handle frame"
        return Status.SUCCESS


DRAWN_BEHIND = 0.02  # m: how far behind the pre-grasp's plane the ready hand is drawn before the base moves in


def hand_drawn_in(robot: Robot, base_goal: np.ndarray, grasp: np.ndarray, out: np.ndarray,
                  pre_grasp: float) -> np.ndarray | None:
    """Where to draw the hand in toward the base (odometry frame), the arm alone, before the base drives to
    ``base_goal`` carrying it: so that it stops ``DRAWN_BEHIND`` behind the pre-grasp's plane (``pre_grasp`` out
    of the grasp along ``out``) instead of beyond it, in the handle. ``None`` when it is behind already. A base
    that drove up with the ready hand ahead of that plane struck a fridge's bar with 340 N a finger (measured)."""
    short = pre_grasp + DRAWN_BEHIND - float((hand_carried_to(robot, base_goal) - grasp) @ out)
    if short <= 0:
        return None
    return robot.ee_pose()[0] - short * _base_ahead(robot)


def _base_ahead(robot: Robot) -> np.ndarray:
    """The horizontal unit vector the base faces (odometry frame): the way a hand is drawn back toward it."""
    yaw = robot.base_pose[2]
    return np.array([np.cos(yaw), np.sin(yaw), 0.0])


def ready_clear_of(robot: Robot, ready: np.ndarray, grasp: np.ndarray, out: np.ndarray,
                   pre_grasp: float) -> np.ndarray:
    """The ``ready`` posture, or, where its hand would stop ahead of the pre-grasp's plane (the robot standing near
    the handle already), the same hand drawn back toward the base to ``DRAWN_BEHIND`` behind that plane. The arm
    swings to ready from its stowed posture across whatever stands in front: a ready hand that ended 4 cm from a
    knob struck it on the way with 155 N (validation scene 100011). ``ready`` as it is where the robot has no
    forward kinematics (a ``Robot`` written for 0.2) or IK cannot draw the hand back."""
    forward = getattr(robot, "forward_kinematics", None)
    if forward is None:
        return ready
    hand, orientation = forward(ready)
    short = pre_grasp + DRAWN_BEHIND - float((np.asarray(hand) - grasp) @ out)
    if short <= 0:
        return ready
    ahead = _base_ahead(robot)
    facing = max(float(-(ahead @ out)), 0.5)  # how far drawing back along the base moves the hand off the plane
    solution = robot.solve_ik(np.asarray(hand) - ahead * short / facing, orientation, seed=ready)
    return np.asarray(solution.joints, dtype=float) if solution.ok else ready


@node("approach", category="grasping", params=(
    Param("grasp", "mapping", "The grasp sample to reach.", "{grasp}", value_type="grasp"),
    Param("pre_grasp", "float", "Standoff in front of the grasp, reached first.", 0.10, unit="m",
          minimum=0.03, maximum=0.3),
    Param("speed", "float", "Speed of the final straight approach.", 0.10, unit="m/s", minimum=0.01,
          maximum=0.5),
    Param("reposition", "bool", "First drive the base to a pose from which the grasp is within reach.", True),
))
class Approach(MotionBehaviour):
    """Open the hand, reach the pre-grasp standoff in front of the grasp, then move straight in, stopping short
    where the wrist feels the hand pressed back (its fingertips on the panel behind a bar: ``GuardedMove``).
    The ready hand stops behind the pre-grasp's plane (``ready_clear_of``); where the base must drive in to
    stand within reach, it is first drawn in so that it arrives behind the pre-grasp (``hand_drawn_in``), not in
    the handle.

    Fails with ``unreachable`` when no standing pose (or IK) reaches the grasp, ``timeout`` when the
    hand is held up on its way without being pressed back.
    """

    def phases(self) -> list[Phase]:
        target, box = grasp_target(self)
        candidates = grasp_orientations(box.rotation)
        chosen = [candidates[0]]  # the hand's orientation, once a standing pose is found for one of them
        out = box.rotation[:, 0]
        pre_grasp = target + self.param("pre_grasp") * out
        robot = self.robot

        ready = robot.posture("ready")

        def open_hand():
            return None if robot.finger_gap() > 2 * robot.finger_open - 0.005 else GripperMove(self.robot, close=False)

        standing: list[np.ndarray] = []

        def draw_in():
            if not self.param("reposition"):
                return None
            choice = standing_choice(robot, target, box.rotation, self.param("pre_grasp"), ready)
            if choice is None:
                raise PhaseFailure(FailureReason.UNREACHABLE, "no standing pose puts the grasp within the arm's reach")
            chosen[0], pose = choice
            standing.append(pose)
            drawn = hand_drawn_in(robot, pose, target, out, self.param("pre_grasp"))
            if drawn is None:
                return None
            move = CartesianMove(self.robot, drawn, robot.ee_pose()[1], speed=0.4)
            return None if move.state == MotionState.FAILED else move

        def reposition():
            return BaseMove(self.robot, standing[0]) if standing else None

        return [
            ("open hand", open_hand),
            ("ready posture", lambda: JointMove(self.robot, ready_clear_of(robot, ready, target, out,
                                                                          self.param("pre_grasp")))),
            ("draw in", draw_in),
            ("reposition base", reposition),
            ("pre-grasp", lambda: CartesianMove(self.robot, pre_grasp, chosen[0], speed=0.4)),
            ("settle", lambda: Settle(self.robot)),  # the tare is read on a still arm
            ("approach", lambda: GuardedMove(self.robot, target, chosen[0], self._tare(), speed=self.param("speed"))),
        ]

    def _tare(self) -> np.ndarray:
        """At the pre-grasp, the hand touching nothing: the wrist sensor's reading unloaded, its tare for the
        guarded move in and for the skills that read it once the hand holds something (a pull)."""
        tare = wrist_reading(self.robot)
        self.ctx.sensors[WRIST_TARE] = tare
        return tare


@node("grasp", category="grasping", params=(
    Param("force", "float", "Force each finger squeezes with once both touch the handle.", 40.0, unit="N",
          minimum=1.0, maximum=100.0),
    Param("touch_force", "float", "Force each finger closes with until they stop on the handle, the hand yielding "
                                  "along the fingers' axis to what the wrist feels: the first finger to touch a "
                                  "handle not centred between them pushes the hand over it, not the handle.", 10.0,
          unit="N", minimum=1.0, maximum=100.0),
    Param("squeeze_limit", "float", "The most force the wrist may feel while the fingers squeeze. Fingers around a "
                                    "handle balance; fingers on its edge press it into its furniture, and above "
                                    "this the fingers open and the grasp fails `missed`.", 50.0, unit="N",
          minimum=1.0, maximum=200.0),
))
class Grasp(MotionBehaviour):
    """Close the fingers gently, the hand centring itself on the handle by the wrist's force (``touch_force``), then
    squeeze (``force``), guarded by the wrist (``squeeze_limit``); whether they hold is for ``verify`` to say."""

    def phases(self) -> list[Phase]:
        touch, squeeze = self.param("touch_force"), self.param("force")

        def close() -> CentringClose:
            return CentringClose(self.robot, min(touch, squeeze), wrist_tare(self.robot, self.ctx.sensors))

        def tighten() -> GuardedSqueeze | None:
            if squeeze <= touch:
                return None
            return GuardedSqueeze(self.robot, touch, squeeze, self.param("squeeze_limit"),
                                  wrist_tare(self.robot, self.ctx.sensors))

        return [("close", close), ("squeeze", tighten)]


@node("release", category="grasping", params=())
class Release(MotionBehaviour):
    """Open the fingers fully."""

    def phases(self) -> list[Phase]:
        return [("open", lambda: GripperMove(self.robot, close=False))]


@node("retreat", category="grasping", params=(
    Param("distance", "float", "How far to back the hand away, against its approach direction.", 0.10,
          unit="m", minimum=0.0, maximum=0.5),
    Param("speed", "float", "Speed of the retreat.", 0.2, unit="m/s", minimum=0.01, maximum=0.5),
    Param("lift", "float", "How far to raise the hand first, the fingers open: a lever let go of springs up "
                           "against the upper finger, and backing out from under it would drag its door along. "
                           "The rise stops where the wrist feels the hand held down (a finger under a lever "
                           "already at rest).", 0.0, unit="m", minimum=0.0, maximum=0.1),
))
class Retreat(MotionBehaviour):
    """Back the hand straight out along its approach axis (the base backs off when the arm cannot reach the whole
    way), raising it by ``lift`` first.

    The rise is a guarded move (``GuardedMove``): a lever that slipped out of the fingers as it was pressed has
    sprung back to its rest, a finger can lie under it, and a rise that would lift the lever past its stop
    pressed the finger into it with 56-76 N until it timed out after 8 s (validation doors); it stops there
    instead, and the hand backs out from where it is."""

    def phases(self) -> list[Phase]:
        def lift():
            up = self.param("lift")
            if up <= 0:
                return None
            position, orientation = self.robot.ee_pose()
            return GuardedMove(self.robot, position + np.array([0.0, 0.0, up]), orientation,
                               wrist_tare(self.robot, self.ctx.sensors), speed=0.05)

        def back_off():
            robot = self.robot
            position, orientation = robot.ee_pose()
            approach_axis = Rotation.from_quat(orientation).as_matrix()[:, 2]
            distance = self.param("distance")
            out = position - distance * approach_axis
            move = CartesianMove(self.robot, out, orientation, speed=self.param("speed"))
            if move.state != MotionState.FAILED and straight_line_reachable(robot, out, orientation):
                return move
            x, y, yaw = robot.base_pose
            return BaseMove(self.robot, (x - distance * np.cos(yaw), y - distance * np.sin(yaw), yaw),
                            speed=self.param("speed"))

        return [("lift", lift), ("back off", back_off)]


CHECKS = ("grasp", "opened")


@node("verify", category="grasping", params=(
    Param("check", "str", "grasp: the fingers hold the handle, by their positions and efforts against the "
                          "handle's perceived thickness; opened: the hand, holding the handle, moved it open at "
                          "least min_distance / min_angle (the pull's own measurement).", choices=CHECKS),
    Param("handle", "mapping", "The handle whose grasp is checked (check: grasp).", "{handle}", value_type="handle",
          used_when=("check", "grasp")),
    Param("opening", "mapping", "What the last pull measured (pull writes it; check: opened).", "{opening}",
          value_type="opening", used_when=("check", "opened")),
    Param("min_distance", "float", "How far a drawer must be open for 'opened'.",
          OPEN_ENOUGH[ArticulationKind.DRAWER], unit="m", minimum=0.0, maximum=1.0),
    Param("min_angle", "float", "How far a door must be open for 'opened'.",
          round(float(np.degrees(OPEN_ENOUGH[ArticulationKind.DOOR])), 6), unit="deg", minimum=0.0, maximum=180.0),
))
class Verify(Skill):
    """Check a condition from the robot's senses now: the grasp holds (``missed`` if not) or the pull opened
    the handle far enough (``not_opened``). The verdict is recorded as the attempt's ``judged`` outcome."""

    def step(self) -> Status:
        if self.param("check") == "grasp":
            box, _ = handle_of(self)
            sensed = grip(self.robot, bar_thickness(box), is_knob(self))
            if not sensed.holding:
                return self.fail(FailureReason.MISSED, sensed.why)
            judge(self.ctx, Outcome.GRASP)
            self.feedback_message = sensed.why
            return Status.SUCCESS
        try:
            measured = PullMeasurement.from_json(self.param("opening"))
        except ParameterError as exc:
            return self.fail(FailureReason.NOT_OPENED, f"nothing was pulled open ({exc})")
        except (KeyError, TypeError, ValueError):
            raise ParameterError("opening must be what pull wrote, e.g. \"{opening}\"") from None
        needed = (self.param("min_distance") if measured.kind == ArticulationKind.DRAWER
                  else np.radians(self.param("min_angle")))
        shown = f"{format_opening(measured.opened, measured.kind)} by the hand's travel"
        if measured.opened >= needed - 1e-9:
            judge(self.ctx, Outcome.GRASP_PULL)
            self.feedback_message = f"{measured.kind} open {shown}"
            return Status.SUCCESS
        return self.fail(FailureReason.NOT_OPENED, f"{measured.kind} open {shown}, needed "
                                                   f"{format_opening(needed, measured.kind)}")


def judge(ctx: EpisodeContext, outcome: Outcome) -> None:
    """Record the robot's own verdict on the attempt in progress (it only ever rises)."""
    if ctx.record.attempts:
        attempt = ctx.record.attempts[-1]
        attempt.judged = Outcome.best((attempt.judged, outcome))
