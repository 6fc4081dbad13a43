"""Articulation skills: opening what a held handle belongs to.

``press_lever`` turns a held lever down about its shaft, drawing the latch of the door it is on, and keeps it
down, yielding across the turn. ``pull`` starts from what the robot estimated the handle belongs to when it saw
it (``detect_handle``'s ``opens``: a drawer slides along its front's normal, a door swings about the hinge at
its panel's far edge) and carries the hand by driving the base, the arm held still: compliantly by default,
yielding to the force the wrist feels across the motion and re-estimating the line or arc from the hand's
own path (``handlebt.behaviours.compliance``); or stiffly along the first estimate (``control: stiff``, the
baseline). It watches the fingers for a slip and the wrist's force while the handle gets going (a latch,
or a door that opens the other way, resists), and measures how far it opened by its own hand's travel.
``push_door`` pushes open, by its panel, a door that opens away once a pull has cracked it
(``handlebt.behaviours.pushing``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from typing import Any

import numpy as np
from py_trees.common import Status
from scipy.spatial.transform import Rotation

from handlebt.behaviours.compliance import ArticulationTracker, CompliantFollow, VerticalYield, YieldingArc
from handlebt.behaviours.contact import ContactWatch, GuardedMove
from handlebt.behaviours.handles import bar_thickness, handle_of, is_knob, lever_frame, lever_shaft, perceived_class
from handlebt.behaviours.motion_behaviour import MotionBehaviour, Phase, PhaseFailure
from handlebt.behaviours.motions import (
    BaseMove,
    CartesianMove,
    FollowWithBase,
    GripperMove,
    JointMove,
    MotionState,
    door_path,
    drawer_path,
    straight_line_reachable,
)
from handlebt.behaviours.pushing import (
    PUSH_HINGE_PRIOR,
    STANDOFF,
    ArcPush,
    DoorSeen,
    PushPlan,
    StanceMove,
    door_seen,
    push_stance,
    tucked_pose,
)
from handlebt.behaviours.sensing import SlipWatch, fresh_frame, grip, wrist_reading, wrist_tare
from handlebt.executive.core.behaviour import FailureReason, ParameterError
from handlebt.executive.core.context import EpisodeContext
from handlebt.executive.core.params import Param
from handlebt.executive.core.registry import node
from handlebt.models import quaternions
from handlebt.models.articulation import ArticulationModel, fit_path
from handlebt.models.task import OPENED_KEY, ArticulationKind, PullMeasurement, format_opening

STRAINED_FOR = 0.1  # s the wrist's load must stay above the pull's max_force to stop it: a passing spike, or a
# gasket's break-away (its force falls as soon as the door moves), is not a latch
STARTING = 0.03  # m: until the hand has moved this far, a pull is getting its handle going (the force guard's span)
CONTROLS = ("compliant", "stiff")
MAX_HELD_AT = 0.04  # m: the handle lies at most this far along the approach from the grasp point (the pads' length)


@node("pull", category="articulation", writes=(OPENED_KEY,), params=(
    Param("handle", "mapping", "The handle being held (a detection).", "{handle}", value_type="handle"),
    Param("distance", "float", "How far to pull a drawer out.", 0.30, unit="m", minimum=0.0, maximum=1.0),
    Param("angle", "float", "How far to swing a door open.", 75.0, unit="deg", minimum=0.0, maximum=120.0),
    Param("swing", "str", "Which way a door opens: toward the robot (pulled) or away from it (pushed, about the "
                          "same hinge). Drawers always come out toward the robot.", "toward",
          choices=("toward", "away")),
    Param("speed", "float", "Speed of the hand along the path.", 0.10, unit="m/s", minimum=0.01, maximum=0.5),
    Param("control", "str", "How the hand is carried: compliant (it yields to the force the wrist feels across "
                            "its motion and follows the line or arc its own path shows) or stiff (along the "
                            "estimate from perception, whatever the handle does: the baseline).", "compliant",
          choices=CONTROLS),
    Param("slip_time", "float", "How long the fingers may lose the handle before the pull fails as slipped.",
          0.2, unit="s", minimum=0.0, maximum=5.0),
    Param("max_force", "float", "The most force the wrist's force-torque sensor (tared as the pull begins) may feel "
                                "along the hand's approach axis (the way a pull or a push loads it) for 0.1 s while "
                                "the pull gets going (its first 3 cm): a handle that resists this much that long is "
                                "latched or opens the other way. A fridge's gasket, which lets go at 15-40 N, is "
                                "not a latch: its force falls as soon as the door moves.", 40.0,
          unit="N", minimum=5.0, maximum=500.0),
    Param("output", "str", "Blackboard key the pull's measurement is written to (what moved, how far, by the "
                           "hand's travel).", "opening", blackboard=False, direction="out",
          value_type="opening"),
))
class Pull(MotionBehaviour):
    """Open the held handle's drawer straight out by ``distance``, or its door along the hinge arc by ``angle``
    (``swing: away`` pushes a door instead), the hand yielding to what the mechanism allows (``control``).

    Fails with ``missed`` when the hand holds nothing at the start (the grasp check), ``slipped`` when the
    fingers close on the way (the handle slipped out from between them) and ``timeout`` when the wrist feels
    the handle resist more than ``max_force`` before it gets going (a door still latched, or one that opens
    the other way). A compliant pull also fails with ``collision`` when the arm feels unexpected contact
    (``handlebt.behaviours.contact``): it stops there rather than push on through whatever it touches.
    """

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self.model: ArticulationModel | None = None
        self.thickness = 0.0
        self.slip: SlipWatch | None = None
        self.start_hand = np.zeros(3)
        self.handle_centre = np.zeros(3)
        self.path: list[np.ndarray] = []
        self.strained_for = 0.0
        self.tare = np.zeros(6)  # the wrist sensor's unloaded reading: its offset
        self.tracker: ArticulationTracker | None = None  # what a compliant pull re-estimates as the hand moves
        self.follow: CompliantFollow | None = None
        self.contact: ContactWatch | None = None  # what a compliant pull feels of the arm touching something

    def phases(self) -> list[Phase]:
        box, model = handle_of(self)
        self.model = model or ArticulationModel(ArticulationKind.DRAWER, axis=box.rotation[:, 0].copy(),
                                                evidence="not estimated: a drawer along the handle's normal")
        if self.model.kind == ArticulationKind.DOOR and self.param("swing") == "away":
            assert self.model.hinge_axis is not None  # a door's model has its hinge
            self.model = dataclasses.replace(self.model, hinge_axis=-self.model.hinge_axis,
                                             evidence=f"{self.model.evidence}; pushed away about it")
        self.strained_for = 0.0
        self.thickness, self.path, self.tracker, self.follow, self.contact = bar_thickness(box), [], None, None, None
        self.slip = SlipWatch(self.robot, self.param("slip_time"))
        self.handle_centre = box.centre

        def follow():
            sensed = grip(self.robot, self.thickness, is_knob(self))
            if not sensed.holding:
                raise PhaseFailure(FailureReason.MISSED, f"the hand holds no handle: {sensed.why}")
            self.slip.hold()
            # a force-torque sensor's offset drifts: subtract its reading with the hand free (approach's), or now
            self.tare = wrist_tare(self.robot, self.ctx.sensors)
            hand_position, hand_orientation = self.robot.ee_pose()
            hand_rotation = Rotation.from_quat(hand_orientation).as_matrix()
            self.start_hand = hand_position
            model, speed = self.model, self.param("speed")
            if self.param("control") == "compliant":
                approach = hand_rotation[:, 2]  # the handle's axis lies this far along it, between the pads
                held_at = float(np.clip((self.handle_centre - hand_position) @ approach, 0.0, MAX_HELD_AT))
                held = hand_position + approach * held_at
                self.tracker = ArticulationTracker(model, held)
                goal = (self.param("distance") if model.kind == ArticulationKind.DRAWER
                        else float(np.radians(self.param("angle"))))
                length = self.tracker.arc_length(goal)
                vertical = VerticalYield.for_lever() if perceived_class(self) == "lever" else None
                self.follow = CompliantFollow(self.robot, self.tracker, goal, speed, self.tare, held_at,
                                              timeout=5.0 + 2 * length / speed, vertical=vertical)
                self.contact = ContactWatch(self.robot, self.tare)
                return self.follow
            if model.kind == ArticulationKind.DRAWER:
                path = drawer_path(hand_position, hand_rotation, model.axis)
                length = self.param("distance")
            else:
                path = door_path(hand_position, hand_rotation, model.hinge_point, model.hinge_axis)
                length = np.radians(self.param("angle")) * path.radius
            return FollowWithBase(self.robot, path, length, speed, timeout=5.0 + 2 * length / speed)

        return [("pull", follow)]

    def monitor(self) -> Status | None:
        assert self.model is not None and self.slip is not None  # both set as the pull's phases begin
        hand = self.robot.ee_pose()[0]
        self.path.append(hand)
        touched = self.contact.touched() if self.contact is not None else None
        if touched is not None:
            self.motion.stop()
            opened = self._measure()
            return self.fail(FailureReason.COLLISION, f"stopped at {format_opening(opened, self.model.kind)} open: "
                                                      f"{touched.why}")
        # along the hand's approach axis (what a pull or push loads), since the sensor was tared
        load = abs(float(wrist_reading(self.robot)[2] - self.tare[2]))
        starting = quaternions.length(hand - self.start_hand) < STARTING  # a latched handle will not get going
        strained = starting and load > self.param("max_force")
        self.strained_for = self.strained_for + self.robot.control_dt if strained else 0.0
        if self.strained_for >= STRAINED_FOR:
            self.motion.stop()
            opened = self._measure()
            return self.fail(FailureReason.TIMEOUT, f"the handle resists with {load:.0f} N at "
                                                    f"{format_opening(opened, self.model.kind)} open (latched, or "
                                                    "it opens the other way): stopped before the grasp gives")
        lost = self.slip.slipped()
        if lost is not None:
            self.motion.stop()
            opened = self._measure()
            return self.fail(FailureReason.SLIPPED, f"the handle slipped out of the fingers at "
                                                    f"{format_opening(opened, self.model.kind)} open: {lost.why}")
        return None

    def finished(self) -> Status:
        assert self.model is not None
        opened = self._measure(final=True)
        if self.tracker is not None:
            account = f"; {self.tracker.model.evidence}"
            if self.follow is not None and self.follow.stalled:
                account += "; it stopped coming (at its end, or held)"
        else:
            fitted = fit_path(np.array(self.path)) if self.path else None
            account = f"; {fitted.model.evidence}" if fitted else ""
        kind = self.model.kind
        self.feedback_message = f"{kind} open {format_opening(opened, kind)} by the hand's " \
                                f"travel{account}"
        return Status.SUCCESS

    def _measure(self, final: bool = False) -> float:
        """How far the hand has opened it (its own travel, along the axis or about the hinge as last estimated),
        written as the pull's output; a pull that ends having opened it enough joins the robot's record."""
        hand = self.robot.ee_pose()[0]
        assert self.model is not None
        if self.tracker is not None and self.follow is not None:
            opened = self.tracker.opened(self.follow.held_point())
        else:
            opened = self.model.opening_of(self.start_hand, hand)
        estimate = self.tracker.model if self.tracker is not None else self.model
        measured = PullMeasurement(self.model.kind, opened, self.handle_centre.round(4).tolist(),
                                   hand.round(4).tolist(), estimate)
        self.ctx.blackboard.set(self.params["output"], measured.to_json())
        if final and measured.opened_enough:
            self.ctx.blackboard.set(OPENED_KEY, [*self.ctx.blackboard.get(OPENED_KEY, []), measured.to_json()])
        return measured.opened


PUSH_SQUEEZE = 20.0  # N: the fingers closed for pushing (a fist, not a grip)
PUSH_ROUNDS = 3  # pushes at most: the first, and two more after stepping the base closer
TOUCH_BEYOND = 0.06  # m past the panel's estimated plane the hand may move in before it must have touched


@node("push_door", category="articulation", writes=(OPENED_KEY,), params=(
    Param("handle", "mapping", "The handle the door was cracked open by (a detection: its box says which way the "
                               "closed panel faces).", "{handle}", value_type="handle"),
    Param("opening", "mapping", "What the pull that cracked the door open measured (pull writes it, with the "
                                "hinge it estimated).", "{opening}", value_type="opening"),
    Param("angle", "float", "How far to push the door open.", 75.0, unit="deg", minimum=5.0, maximum=110.0),
    Param("speed", "float", "Speed of the hand round the hinge.", 0.10, unit="m/s", minimum=0.01, maximum=0.5),
    Param("output", "str", "Blackboard key the push's measurement is written to (how far the door is open, as the "
                           "camera saw its panel, else by the hand on it).", "opening", blackboard=False,
          direction="out",
          value_type="opening"),
))
class PushDoor(MotionBehaviour):
    """Push open a door that opens away from the robot, once it is unlatched and ajar and the hand has let go:
    put it after ``pull: {swing: away}`` (which cracks it open holding the handle), ``release`` and ``retreat``.

    The base moves to a stance facing the door, its footprint short of the door's plane (it never enters the
    doorway); the hand closes, moves in until it touches the panel, and swings round the hinge the pull
    estimated, pushing the door ahead of it (``handlebt.behaviours.pushing``). Fails with ``no_hinge`` when
    ``opening`` is not a door's and ``unreachable`` when no stance lets the arm reach the push. After each push the
    camera measures the door (``door_seen``); where it saw the door short of ``angle``, or the arm's reach ended
    first, the base steps closer (the hand holding the door) and the push goes on, up to three pushes. How far
    the door opened is the camera's angle, else the hand's own round the hinge refitted from its path: put
    ``verify: {check: opened}`` after it.
    """

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self.plan: PushPlan | None = None
        self.measured: PullMeasurement | None = None
        self.push: ArcPush | None = None
        self.seen: DoorSeen | None = None  # the door as the camera last saw it, after the last push
        self.tare = np.zeros(6)

    def phases(self) -> Iterator[Phase]:
        try:
            self.measured = PullMeasurement.from_json(self.param("opening"))
        except (KeyError, TypeError, ValueError) as exc:
            raise ParameterError(f"parameter 'opening' is not what pull writes ({type(exc).__name__}: {exc}); pass "
                                 "\"{opening}\"") from None
        self.plan, self.push, self.seen = None, None, None
        return self._phases(self.measured, float(np.radians(self.param("angle"))))

    def _phases(self, measured: PullMeasurement, goal: float) -> Iterator[Phase]:
        """Stand, reach, touch and push; then, while the door is short of the goal as the camera sees it (or the
        hand's estimate, where the camera sees none), step the base closer (the hand holding the door where it is)
        and push on."""
        handle = np.asarray(measured.handle)
        box, seen_as = handle_of(self)
        out = box.rotation[:, 0]  # the closed panel's normal, toward the robot
        # a point of the closed panel's face: perception's hinge is on it (the pull's refit moves the hinge's circle
        # centre off it); else the handle's box, its back against the face
        wall = (seen_as.hinge_point if seen_as is not None and seen_as.hinge_point is not None
                else box.centre - box.half_extents[0] * out)

        def plan():
            model = measured.model
            if measured.kind != ArticulationKind.DOOR or model is None or model.hinge_point is None:
                raise PhaseFailure(FailureReason.NO_HINGE, "the opening measured is not a door's with an "
                                                           "estimated hinge: nothing to push round")
            self.plan = push_stance(self.robot, model, handle, out, wall, max(0.0, min(measured.opened, goal)), goal,
                                    self.robot.base_footprint)
            if self.plan is None:
                raise PhaseFailure(FailureReason.UNREACHABLE, "no stance short of the door's plane lets the arm reach "
                                                              "the push")
            return GripperMove(self.robot, close=True, force=PUSH_SQUEEZE)

        def withdraw():  # the hand in by the base, clear of the door, while the base moves
            assert self.plan is not None
            if not self.plan.moved:
                return None
            tucked = tucked_pose(self.robot)
            if tucked is None:
                raise PhaseFailure(FailureReason.UNREACHABLE, "the arm cannot draw the hand in to move the base")
            return CartesianMove(self.robot, *tucked, speed=0.2)

        def stand():
            assert self.plan is not None
            return BaseMove(self.robot, self.plan.base, speed=0.2) if self.plan.moved else None

        def reach():
            assert self.plan is not None
            start = self.plan.pose(self.plan.start, STANDOFF)
            move = CartesianMove(self.robot, *start, speed=0.2)
            if move.state == MotionState.FAILED or straight_line_reachable(self.robot, *start):
                return move
            # the straight line from where the retreat left the hand passes poses the arm cannot take from its
            # posture: go by the joints instead, to a posture that reaches the start
            return JointMove(self.robot, self.robot.reachable(*start).joints)

        def touch():
            assert self.plan is not None
            self.tare = wrist_reading(self.robot)  # the hand free, in the air
            return GuardedMove(self.robot, *self.plan.pose(self.plan.start, -TOUCH_BEYOND), self.tare, speed=0.05,
                               timeout=8.0)

        def push():
            assert self.plan is not None
            prior = self.push.tracker.model if self.push is not None else None
            weight = np.inf if self.seen is not None else PUSH_HINGE_PRIOR  # a hinge the camera saw is kept
            self.seen = None
            length = (self.plan.goal - self.plan.start) * self.plan.radius
            self.push = ArcPush(self.robot, self.plan, handle, self.param("speed"), self.tare, prior, weight,
                                timeout=5.0 + 2 * length / self.param("speed"))
            return self.push

        def step_closer():
            assert self.plan is not None
            return StanceMove(self.robot, self.plan.base)

        yield from [("close the hand", plan), ("withdraw", withdraw), ("stand", stand), ("reach", reach),
                    ("touch", touch), ("push", push)]
        for _ in range(PUSH_ROUNDS - 1):
            assert self.push is not None and self.plan is not None
            hand = self.robot.ee_pose()[0]
            opened = self._look(hand)
            if self.push.stalled or opened >= goal:
                return
            restance = push_stance(self.robot, self.push.tracker.model, handle, out, wall, opened, goal,
                                   self.robot.base_footprint, hand=hand)
            if restance is None:
                return
            self.plan = restance
            yield from [("step closer", step_closer), ("push on", push)]
        self._look(self.robot.ee_pose()[0])

    def _look(self, hand: np.ndarray) -> float:
        """How far open the door is now: as the camera sees its panel past the doorway (``door_seen``), which also
        corrects the hinge the push goes on about; else by the hand's angle round the hinge as estimated."""
        assert self.push is not None and self.plan is not None
        frame = fresh_frame(self.robot, self.ctx.clock.now)
        if frame is None:  # dropped, or stale: the hand's angle tells this time
            self.seen = None
            return self.push.opened(hand)
        self.seen = door_seen(frame.back_project(frame.valid_depth()), self.plan, hand)
        if self.seen is None:
            return self.push.opened(hand)
        model = self.push.tracker.model
        self.push.tracker.model = dataclasses.replace(
            model, hinge_point=self.seen.hinge, radius=float(np.linalg.norm((hand - self.seen.hinge)[:2])),
            evidence=f"{model.evidence}; its panel seen {np.degrees(self.seen.angle):.0f} deg open "
                     f"({self.seen.points} points)")
        return self.seen.angle

    def finished(self) -> Status:
        opened = self._measure(final=True)
        assert self.push is not None
        why = ("; it stopped coming (at its stop, or held)" if self.push.stalled
               else "; as far as the arm reaches" if self.push.out_of_reach else "")
        self.feedback_message = (f"door pushed open {format_opening(opened, ArticulationKind.DOOR)} by the hand on "
                                 f"its panel{why}")
        return Status.SUCCESS

    def _measure(self, final: bool = False) -> float:
        """How far open the door is, as the camera last saw it, else by the hand's angle round the hinge (written
        as the output; a push that ends with it open enough joins the robot's record)."""
        assert self.plan is not None and self.measured is not None
        hand = self.robot.ee_pose()[0]
        opened = (self.seen.angle if self.seen is not None else self.push.opened(hand) if self.push is not None
                  else self.plan.opened(hand))
        model = self.push.tracker.model if self.push is not None else self.measured.model
        measured = PullMeasurement(ArticulationKind.DOOR, opened, self.measured.handle, hand.round(4).tolist(), model)
        self.ctx.blackboard.set(self.params["output"], measured.to_json())
        if final and measured.opened_enough:
            self.ctx.blackboard.set(OPENED_KEY, [*self.ctx.blackboard.get(OPENED_KEY, []), measured.to_json()])
        return opened


@node("press_lever", category="articulation", params=(
    Param("handle", "mapping", "The lever being held (a detection on a door).", "{handle}", value_type="handle"),
    Param("angle", "float", "How far to turn the lever down about its shaft (a door's latch typically frees at "
                            "25-35 deg).", 45.0, unit="deg", minimum=5.0, maximum=80.0),
    Param("speed", "float", "How fast to turn it.", 30.0, unit="deg/s", minimum=5.0, maximum=180.0),
    Param("slip_time", "float", "How long the fingers may lose the lever before the press fails as slipped.",
          0.2, unit="s", minimum=0.0, maximum=5.0),
))
class PressLever(MotionBehaviour):
    """Turn the held lever down by ``angle`` about its shaft, the arm alone, and hold it there: put it
    between ``verify: {check: grasp}`` and ``pull`` on a lever door (the pull then swings the door, its hand
    yielding up as the lever's spring pushes it: the lever rises within a second, the bolt past its keeper).

    The shaft is at the lever's end away from the door's estimated hinge, its axis out of the door.
    Fails with ``missed`` when the hand holds nothing, ``no_hinge`` when the lever is not on a door
    the robot estimated, ``unreachable`` or ``timeout`` when the arm cannot turn it (a lever that will not
    turn holds the hand back), ``slipped`` when the fingers lose it.
    """

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self.slip: SlipWatch | None = None
        self.arc: YieldingArc | None = None

    def phases(self) -> list[Phase]:
        box, model = handle_of(self)
        self.slip, self.arc = SlipWatch(self.robot, self.param("slip_time")), None

        def turn():
            if model is None or model.kind != ArticulationKind.DOOR:
                raise PhaseFailure(FailureReason.NO_HINGE, "the lever is not on a door the robot estimated: "
                                                           "no hinge to tell its shaft's end from its tip")
            pivot, axis = lever_shaft(lever_frame(box, model))  # whatever the detector called it
            sensed = grip(self.robot, bar_thickness(box))
            if not sensed.holding:
                raise PhaseFailure(FailureReason.MISSED, f"the hand holds no lever: {sensed.why}")
            self.slip.hold()
            angle = np.radians(self.param("angle"))
            self.arc = YieldingArc(self.robot, pivot, axis, angle, np.radians(self.param("speed")),
                                   wrist_tare(self.robot, self.ctx.sensors),
                                   timeout=2.0 + 2 * angle / np.radians(self.param("speed")))
            return self.arc

        return [("press", turn)]

    def monitor(self) -> Status | None:
        assert self.slip is not None  # set as the press begins
        lost = self.slip.slipped()
        if lost is None:
            return None
        self.motion.stop()
        return self.fail(FailureReason.SLIPPED, f"the lever slipped out of the fingers: {lost.why}")

    def finished(self) -> Status:
        turned = np.degrees(self.arc.turned()) if self.arc is not None else 0.0
        self.feedback_message = f"lever turned {turned:.0f} deg down by the hand's rotation, held there"
        return Status.SUCCESS
