"""Articulation skills: opening what a held handle belongs to.

``press_lever`` turns a held lever down about its shaft, drawing the latch of the door it is on, and
keeps it down. ``pull`` starts from what the robot estimated the handle belongs to when it saw it
(``detect_handle``'s ``opens``: a drawer slides along its front's normal, a door swings about the hinge at its
panel's far edge) and carries the hand by driving the base, the arm held still: compliantly by default,
yielding to the force the wrist feels across the motion and re-estimating the line or arc from the hand's
own path (``handlebt.behaviours.compliance``); or stiffly along the first estimate (``control: stiff``, the
baseline). It watches the fingers for a slip and the wrist's force while the handle gets going (a latch,
or a door that opens the other way, resists), and measures how far it opened by its own hand's travel.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from py_trees.common import Status
from scipy.spatial.transform import Rotation

from handlebt.behaviours.compliance import ArticulationTracker, CompliantFollow
from handlebt.behaviours.contact import ContactWatch
from handlebt.behaviours.handles import bar_thickness, handle_of, is_knob, lever_frame, lever_shaft
from handlebt.behaviours.motion_behaviour import MotionBehaviour, Phase, PhaseFailure
from handlebt.behaviours.motions import ArcMove, FollowWithBase, door_path, drawer_path
from handlebt.behaviours.sensing import WRIST_TARE, SlipWatch, grip
from handlebt.executive.core.behaviour import FailureReason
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
            self.tare = self.ctx.sensors.get(WRIST_TARE, None)
            if self.tare is None:
                self.tare = self.robot.wrist_wrench()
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
                self.follow = CompliantFollow(self.robot, self.tracker, goal, speed, self.tare, held_at,
                                              timeout=5.0 + 2 * length / speed)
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
        load = abs(float(self.robot.wrist_wrench()[2] - self.tare[2]))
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
        measured = PullMeasurement(self.model.kind, opened,
                                   self.handle_centre.round(4).tolist(), hand.round(4).tolist())
        self.ctx.blackboard.set(self.params["output"], measured.to_json())
        if final and measured.opened_enough:
            self.ctx.blackboard.set(OPENED_KEY, [*self.ctx.blackboard.get(OPENED_KEY, []), measured.to_json()])
        return measured.opened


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
    between ``verify: {check: grasp}`` and ``pull`` on a lever door (the pull then swings the door with the
    lever still down).

    The shaft is at the lever's end away from the door's estimated hinge, its axis out of the door.
    Fails with ``missed`` when the hand holds nothing, ``missing_input`` when the lever is not on a door
    the robot estimated, ``unreachable`` or ``timeout`` when the arm cannot turn it (a lever that will not
    turn holds the hand back), ``slipped`` when the fingers lose it.
    """

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self.slip: SlipWatch | None = None
        self.arc: ArcMove | None = None

    def phases(self) -> list[Phase]:
        box, model = handle_of(self)
        self.slip, self.arc = SlipWatch(self.robot, self.param("slip_time")), None

        def turn():
            if model is None or model.kind != ArticulationKind.DOOR:
                raise PhaseFailure(FailureReason.MISSING_INPUT, "the lever is not on a door the robot estimated: "
                                                                "no hinge to tell its shaft's end from its tip")
            pivot, axis = lever_shaft(lever_frame(box, model))  # whatever the detector called it
            sensed = grip(self.robot, bar_thickness(box))
            if not sensed.holding:
                raise PhaseFailure(FailureReason.MISSED, f"the hand holds no lever: {sensed.why}")
            self.slip.hold()
            angle = np.radians(self.param("angle"))
            self.arc = ArcMove(self.robot, pivot, axis, angle, np.radians(self.param("speed")),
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
