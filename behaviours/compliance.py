"""Compliant pulling: the hand follows what the held handle allows, by the force the wrist feels.

Use ``CompliantFollow`` to open a drawer or door whose motion the robot has estimated only roughly (from the
panel it saw, from a drifting odometry): ``pull`` does by default (``control: compliant``). A stiff pull
along a wrong line or arc fights the mechanism's joint, with tens of newtons that grow with the error and
the distance, until the grasp slips or something breaks; this one yields to them.

The law is an admittance on the wrist's force-torque reading (tared with the hand free, so the sensor's
drifting offset is gone; the hand turns only about the vertical while it pulls, so its own weight stays in
the tare and out of the horizontal force used here). The hand's commanded velocity is the pull's speed
along the estimated direction of motion plus ``ADMITTANCE`` times the force the handle exerts across that
direction: the hand moves the way the mechanism pushes it, which regulates the force in the directions it
resists toward zero. Along the direction of motion the pull slows as the handle resists more than
``EASE_FROM`` and backs off past ``HOLD_AT``, so that what the hand applies stays bounded whatever the
mechanism does. The direction itself is re-estimated online, as in equilibrium-point pulling (Jain & Kemp,
"Pulling open doors and drawers: coordinating an omni-directional base and a compliant arm with
equilibrium point control", ICRA 2010): the line or circle that fits the hand's own path so far replaces
the estimate from perception as soon as the path says more than it did. The base carries the hand (the
arm held still), so the base keeps the arm in its reach by construction.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.behaviours.motions import (
    GRIPPER_OPEN,
    ArcMove,
    GripperMove,
    Motion,
    MotionState,
    base_carrying,
    base_in_hand,
)
from handlebt.behaviours.robot import Robot
from handlebt.behaviours.sensing import wrist_reading
from handlebt.executive.core.behaviour import FailureReason
from handlebt.models.articulation import ArticulationModel, PathFit, fit_path
from handlebt.models.task import ArticulationKind

ADMITTANCE = 0.0006  # m/s per N: how fast the hand yields to a force across its motion (10 N -> 6 mm/s).
# The loop's gain per control step, ADMITTANCE x the grip's stiffness x 1/60 s, must stay well below 1: a held
# bar measured ~6e4 N/m (at 0.002 m/s/N the hand chattered a step either way at +-67 N), a gain of 0.6 here.
EASE_FROM = 30.0  # N resisting the motion above which the pull slows (a gasket lets go at 15-40 N) ...
HOLD_AT = 60.0  # N ... and at which it stops advancing; above it the hand backs off, ADMITTANCE per newton
MAX_LEAD = 0.015  # m: the hand's command never runs further than this ahead of the hand (no wind-up)
REFIT_AFTER = 0.04  # m of the hand's travel before its path may replace the estimate from perception
REFIT_EVERY = 5  # control steps between refits
HINGE_PRIOR = 0.08  # m²: the weight of perception's hinge in the refit (as much as ~20 points of the path 3 cm out)
LIFT_ADMITTANCE = 2e-5  # m/s per N: how fast the held hand first rises to the force it feels upward. The arm's
# vertical stiffness against a rigid handle measured ~6e5 N/m: at ADMITTANCE the hand chattered at +-60 N; this is a
# loop gain of 0.2 there. A pressed lever's spring is ~1000x softer, so the gain adapts (``VerticalYield``).
LIFT_GROWTH = 1.1  # the gain's growth per step while the force keeps its sign (up to ADMITTANCE) ...
LIFT_DEADBAND = 2.0  # N ... and is above this; a change of sign (an overshoot) cuts it by four
MAX_LIFT = 0.04  # m the held hand may rise or sink to what it feels vertically (rests on a bar; a lever's spring)
LIFT_PROBE = 0.02  # m: the rise over which the arm's joints per metre of lift are measured (by IK, once)
MIN_RADIUS, MAX_RADIUS = 0.1, 3.0  # m: a refit hinge outside these is no door's (kept: the last estimate)


@dataclass(frozen=True)
class CurveTest:
    """When a path taken for a drawer's is a door's: the circle's ``radius`` (m) at most, the line's RMS miss
    (``line_residual``, m) at least, the circle's at most ``residual_ratio`` of the line's, and the hand at least
    ``swept`` (rad) round it."""

    radius: float
    line_residual: float
    residual_ratio: float
    swept: float


CURVED = CurveTest(radius=1.5, line_residual=0.001, residual_ratio=0.3, swept=float(np.radians(10.0)))
STALLED_FOR = 1.0  # s without progress, the handle resisting, (at the mechanism's end, or held) ends the pull
PROGRESS = 0.002  # m of opening (or its arc at the handle) that counts as progress


def contact_force(robot: Robot, tare: np.ndarray) -> np.ndarray:
    """The force the held handle exerts on the hand (N, odometry frame), from the wrist's reading less its
    ``tare`` (the reading with the hand free). The sensor reads the hand's load in the hand's own frame."""
    _, orientation = robot.ee_pose()
    return -Rotation.from_quat(orientation).as_matrix() @ (wrist_reading(robot)[:3] - tare[:3])


def horizontal(vector: np.ndarray) -> np.ndarray:
    return np.array([vector[0], vector[1], 0.0])


def unit(vector: np.ndarray) -> np.ndarray:
    norm = float(np.linalg.norm(vector))
    return vector / norm if norm > 1e-9 else vector


def yielding_velocity(along: np.ndarray, pushed: np.ndarray, speed: float, across_gain: float = ADMITTANCE,
                      ) -> tuple[np.ndarray, float]:
    """The hand's commanded velocity under the module's law, and how hard the handle resists (N): ``speed`` along
    the direction of motion ``along``, eased from ``EASE_FROM`` to nothing at ``HOLD_AT`` and backing off past it,
    plus ``across_gain`` times the force across the motion (``pushed``: what the handle exerts on the hand)."""
    resisted = -float(pushed @ along)  # the handle holding back against the motion
    ease = float(np.clip((HOLD_AT - resisted) / (HOLD_AT - EASE_FROM), 0.0, 1.0))
    velocity = speed * ease * along + across_gain * (pushed + resisted * along)
    if resisted > HOLD_AT:
        velocity -= ADMITTANCE * (resisted - HOLD_AT) * along
    return velocity, resisted


def within_lead(target: np.ndarray, hand: np.ndarray) -> np.ndarray:
    """``target`` pulled back horizontally to at most ``MAX_LEAD`` ahead of ``hand`` (no wind-up)."""
    lead = horizontal(target - hand)
    if np.linalg.norm(lead) <= MAX_LEAD:
        return target
    return np.array([*(hand[:2] + lead[:2] * MAX_LEAD / np.linalg.norm(lead)), target[2]])


@dataclass
class ArticulationTracker:
    """What the hand is opening, re-estimated as it moves: starts from perception's estimate (``model``) and
    takes the line or circle fitted to the hand's path once the path says more. The kind stays perception's: a
    pull taken for a drawer's whose path the compliant hand finds clearly curved (``CURVED``) is noted in
    ``curved`` (a door, most likely, that a straight pull cannot open; following a circle fitted to a path that
    began straight chases its own error round ever tighter circles, tried)."""

    model: ArticulationModel
    start: np.ndarray
    refits: int = 0
    prior_weight: float = HINGE_PRIOR  # m²: how much the first estimate's hinge holds the refit (inf: it is kept)

    def __post_init__(self) -> None:
        self.path: list[np.ndarray] = [np.asarray(self.start, dtype=float)]
        self.prior = self.model
        self.curved: ArticulationModel | None = None  # the circle a drawer's path turned out to follow

    def update(self, hand: np.ndarray) -> None:
        self.path.append(np.asarray(hand, dtype=float))
        if len(self.path) % REFIT_EVERY or np.linalg.norm(horizontal(hand - self.start)) < REFIT_AFTER:
            return
        if self.model.kind == ArticulationKind.DOOR:
            self._refit_hinge(hand)
            return
        fitted = fit_path(np.array(self.path))
        if fitted is None:
            return
        if fitted.model.kind == ArticulationKind.DOOR:
            self._maybe_a_door(fitted, hand)
            return
        axis = fitted.model.axis
        assert axis is not None and self.prior.axis is not None
        if axis @ self.prior.axis < 0:
            axis = -axis
        self.model = replace(self.model, axis=axis, evidence=f"{self.prior.evidence}; re-estimated from the hand's "
                                                             "path (a line)")
        self.refits += 1

    def _maybe_a_door(self, fitted: PathFit, hand: np.ndarray) -> None:
        """Note that a drawer's pull is a door's when its path is a circle beyond doubt: far enough round, a tight
        enough circle, and a line that misses it by more than a compliant hand's wander."""
        door = fitted.model
        if (door.radius is None or door.radius > CURVED.radius or fitted.line_residual < CURVED.line_residual
                or fitted.circle_residual > CURVED.residual_ratio * fitted.line_residual
                or abs(door.opening_of(self.start, hand)) < CURVED.swept):
            return
        self.curved = door

    def _refit_hinge(self, hand: np.ndarray) -> None:
        """The hinge (a vertical axis) that best puts the hand's path on a circle through where it started,
        drawn toward perception's hinge by ``prior_weight`` (a short arc says little about its radius).

        Every point p of a circle about c through the start s has |p|² - |s|² = 2 c·(p - s): linear in c,
        solved by least squares with the prior as a ridge. An infinite weight keeps the prior: a hinge measured
        (the camera saw the door's panel) beats one fitted to a hand that may slide along the panel it pushes
        (measured: a door pushed from 45 deg to 107 deg while the refit said 65 deg)."""
        assert self.prior.hinge_point is not None and self.prior.hinge_axis is not None
        if np.isinf(self.prior_weight):
            return
        start = self.start[:2]
        moved = np.array(self.path)[:, :2] - start
        prior = self.prior.hinge_point[:2] - start
        normal = 4.0 * moved.T @ moved + self.prior_weight * np.eye(2)
        rhs = 2.0 * moved.T @ np.sum(moved ** 2, axis=1) + self.prior_weight * prior
        centre = np.linalg.solve(normal, rhs)
        radius = float(np.linalg.norm(centre))
        if not MIN_RADIUS < radius < MAX_RADIUS:
            return
        hinge = np.array([*(start + centre), self.prior.hinge_point[2]])
        a, b = -centre, moved[-1] - centre  # from the hinge to the start, and to the hand now
        swept = float(a[0] * b[1] - a[1] * b[0])  # the way the hand went round it: the opening way
        self.model = replace(self.model, hinge_point=hinge, hinge_axis=np.array([0.0, 0.0, np.sign(swept) or 1.0]),
                             radius=radius, evidence=f"{self.prior.evidence}; re-estimated from the hand's path "
                                                     f"(a circle of radius {radius:.2f} m)")
        self.refits += 1

    def direction(self, hand: np.ndarray) -> np.ndarray:
        """The unit horizontal direction the handle moves in as it opens, at the hand."""
        if self.model.kind == ArticulationKind.DRAWER:
            assert self.model.axis is not None
            return unit(horizontal(self.model.axis))
        assert self.model.hinge_point is not None and self.model.hinge_axis is not None
        return unit(horizontal(np.cross(self.model.hinge_axis, hand - self.model.hinge_point)))

    def opened(self, hand: np.ndarray) -> float:
        """How far it has opened since the start, by the current estimate: m, or rad."""
        return self.model.opening_of(self.start, hand)

    def turned(self, hand: np.ndarray) -> float:
        """How far the handle has turned about the vertical since the start (rad, counter-clockwise; 0 for a
        drawer), about the hinge as now estimated: the hand turns with it."""
        if self.model.kind == ArticulationKind.DRAWER:
            return 0.0
        assert self.model.hinge_point is not None
        a, b = (horizontal(self.start - self.model.hinge_point), horizontal(hand - self.model.hinge_point))
        return float(np.arctan2(a[0] * b[1] - a[1] * b[0], a @ b))

    def arc_length(self, amount: float) -> float:
        """An opening (m or rad) as the distance the handle travels (m)."""
        if self.model.kind == ArticulationKind.DRAWER:
            return amount
        assert self.model.hinge_point is not None
        return amount * float(np.linalg.norm(horizontal(self.start - self.model.hinge_point)))


class CompliantFollow(Motion):
    """Open the held handle by ``goal`` (m for a drawer, rad for a door) along what ``tracker`` estimates,
    yielding to the force across the motion (see the module): the base carries the hand, the arm held still.

    Done when the estimate says it has opened its goal, or when the handle has stopped coming for
    ``STALLED_FOR`` (at its end, or held: ``stalled`` says so, and the pull's own measurement says how far).
    Fails with ``not_opened`` when a drawer's handle turns out to swing (``ArticulationTracker.curved``).
    """

    def __init__(self, robot: Robot, tracker: ArticulationTracker, goal: float, speed: float, tare: np.ndarray,
                 held_at: float = 0.0, timeout: float = 20.0, vertical: VerticalYield | None = None):
        super().__init__(robot, timeout)
        self.tracker, self.goal, self.speed, self.tare = tracker, goal, speed, np.asarray(tare, dtype=float)
        self.held_at = held_at  # m along the hand's approach axis from its grasp point to the handle's axis
        _, orientation = robot.ee_pose()
        self.start_rotation = Rotation.from_quat(orientation).as_matrix()
        self.in_hand = base_in_hand(robot)
        self.hold = robot.arm_setpoint
        self.vertical, self.per_lift = vertical or VerticalYield(), lift_column(robot)
        self.target = self.held_point()  # where the held point of the handle is to be
        self.best, self.still_for, self.stalled = 0.0, 0.0, False

    def held_point(self) -> np.ndarray:
        """The point of the handle the fingers hold (on its axis, between the finger pads), odometry frame: the
        point that rides the drawer's line or the door's circle. The hand may turn about it (a bar in a parallel
        gripper does), and its grasp point then swings round it, off the circle."""
        hand, orientation = self.robot.ee_pose()
        return hand + Rotation.from_quat(orientation).as_matrix() @ self._in_grasp()

    def _in_grasp(self) -> np.ndarray:
        """The held point in the hand's frame: ``held_at`` along the approach, and across the fingers wherever the
        handle sits between them now (the midpoint of their pads, by their encoders). Both fingers squeeze with
        their full force, so a force across them slides the handle between them freely (up to a finger's stop):
        the hand's own pose does not say where the handle is along that axis."""
        first, second = self.robot.finger_positions()  # each finger's travel from the middle, + and - along y
        return np.array([0.0, (first - second) / 2, self.held_at])

    def _step(self) -> MotionState:
        dt = self.robot.control_dt
        held = self.held_point()
        self.tracker.update(held)
        opened = self.tracker.opened(held)
        if opened >= self.goal:
            self.state = MotionState.DONE
            return self.state
        if self.tracker.curved is not None:
            self.stop()
            radius = self.tracker.curved.radius or 0.0
            return self.fail(FailureReason.NOT_OPENED, f"the handle does not come out straight as a drawer's does: "
                                                       f"its path curves round {radius:.2f} m off (a door?)")
        along = self.tracker.direction(held)
        force = contact_force(self.robot, self.tare)
        velocity, resisted = yielding_velocity(along, horizontal(force), self.speed)
        lift = self.vertical.update(float(force[2]), dt)
        progress = self.tracker.arc_length(opened)
        if progress > self.best + PROGRESS or resisted < EASE_FROM:  # a stalled controller is not a stuck handle
            self.best, self.still_for = max(self.best, progress), 0.0
        else:
            self.still_for += dt
            if self.still_for >= STALLED_FOR:
                self.stalled, self.state = True, MotionState.DONE
                self.stop()
                return self.state
        self.target = within_lead(self.target + velocity * dt, held)
        rotation = Rotation.from_euler("z", self.tracker.turned(held)).as_matrix() @ self.start_rotation
        hand = self.target - rotation @ self._in_grasp()
        self.robot.command_base(base_carrying(self.robot, hand, rotation, self.in_hand), max_velocity=1.0)
        self.robot.command_arm(self.hold + self.per_lift * lift)
        return self.state


@dataclass
class VerticalYield:
    """How far a held hand has risen (m; negative: sunk) to the vertical force it feels, by an integral law whose
    gain adapts to what it holds: from ``LIFT_ADMITTANCE`` (stable against a rigid bar) it grows by ``LIFT_GROWTH``
    each step the force keeps pushing the same way, and falls by four when it overshoots, so a soft spring (a
    pressed lever's) is followed within a second and a rigid handle without chatter. Call ``update`` once a step.

    Use ``for_lever`` for a held, pressed lever: it yields at ``ADMITTANCE`` throughout, as the hand does across
    the pull. The lever turns about its shaft and slides along the fingers' axis, so vertically the hand meets
    its spring, never a rigid bar; but the lever's length runs down and out from the shaft, and a hand that
    yielded horizontally at once and vertically only as its gain grew pressed the fingers' sides along it while
    the lever rattled between them (the adaptive gain halving at each reversal): 94-120 N on validation doors."""

    lift: float = 0.0
    gain: float = LIFT_ADMITTANCE
    pushing: float = 0.0  # the sign of the last force above the deadband
    adapts: bool = True

    @classmethod
    def for_lever(cls) -> VerticalYield:
        return cls(gain=ADMITTANCE, adapts=False)

    def update(self, force: float, dt: float) -> float:
        """``force``: what the handle exerts on the hand vertically (N, up positive). Returns the lift."""
        if abs(force) <= LIFT_DEADBAND:
            return self.lift
        sign = float(np.sign(force))
        if self.adapts and sign == self.pushing:
            self.gain = min(self.gain * LIFT_GROWTH, ADMITTANCE)
        elif self.adapts and self.pushing:
            self.gain = max(self.gain / 4.0, LIFT_ADMITTANCE)
        self.pushing = sign
        self.lift = float(np.clip(self.lift + self.gain * force * dt, -MAX_LIFT, MAX_LIFT))
        return self.lift


def lift_column(robot: Robot) -> np.ndarray:
    """How the arm's joints change per metre the hand rises, the base and the hand's orientation still (rad/m),
    from two IK solutions about where the arm is held: for a hand that yields vertically while the base carries
    it. Zero (no yielding) where IK does not reach the probe."""
    hand, orientation = robot.ee_pose()
    seed = robot.arm_setpoint
    here = robot.solve_ik(hand, orientation, seed=seed)
    up = robot.solve_ik(hand + np.array([0.0, 0.0, LIFT_PROBE]), orientation, seed=seed)
    if not (here.ok and up.ok):
        return np.zeros_like(seed)
    return (np.asarray(up.joints) - np.asarray(here.joints)) / LIFT_PROBE


CENTRING_ADMITTANCE = 0.004  # m/s per N: how fast the closing hand yields along its fingers' axis (10 N -> 4 cm/s)
MAX_CENTRING = 0.025  # m the hand may shift along the fingers' axis while it centres (half the open hand, less)


FINGER_AT_END = 0.004  # m from the hand's middle: a finger this far in is at the end of its travel, or so near it
# that its squeeze is held by its position more than its force (at 0.1 mm: 10 N of the 40 N asked, measured) ...
CENTRED = 0.001  # m: ... and a handle off the middle by more than this has not been closed on by both fingers
CENTRING_SPEED = 0.02  # m/s at which the hand moves over a handle its fingers' encoders say is off the middle


class CentringClose(GripperMove):
    """Close the fingers with at most ``force`` each, the hand yielding along the fingers' axis to the force the
    wrist feels, until they stop: the finger that touches a handle first pushes the hand over it instead of
    pushing it (and the furniture it is on), so the hand centres on a handle it was not centred on.

    A finger that reaches the end of its travel (``FINGER_AT_END``) before the handle bears on it no longer
    squeezes: its position, not its force, holds it, and the wrist feels the two fingers balance. There the
    hand moves over the handle by what the fingers' encoders say (the handle lies midway between them), until
    it is ``CENTRED``: else the squeeze that follows pressed the handle with the other finger alone, and the arm
    held the difference (a drawer's bar 9 mm off the middle: 29 N pressed into the arm through the pull).

    ``tare`` is the wrist's reading with the hand free (``approach`` takes it at the pre-grasp). Like
    ``GripperMove``, running out of time is not a failure: whether the fingers hold is for the grasp check.
    """

    def __init__(self, robot: Robot, force: float, tare: np.ndarray, timeout: float = 2.0):
        super().__init__(robot, close=True, force=force, timeout=timeout)
        self.tare = np.asarray(tare, dtype=float)
        self.position, self.orientation = robot.ee_pose()
        self.fingers_axis = Rotation.from_quat(self.orientation).as_matrix()[:, 1]
        self.shift = 0.0  # m along the fingers' axis the hand has yielded so far

    def off_middle(self) -> float:
        """How far the handle lies off the hand's middle along the fingers' axis (m) when one finger is at the end
        of its travel and the other is not; else 0 (both squeeze, or neither has met anything)."""
        first, second = self.robot.finger_positions()  # each finger's travel from the middle, + and - along y
        off = float(first - second) / 2
        return off if min(first, second) < FINGER_AT_END and abs(off) > CENTRED else 0.0

    def _step(self) -> MotionState:
        dt = self.robot.control_dt
        along = float(contact_force(self.robot, self.tare) @ self.fingers_axis)
        off = self.off_middle()
        moved = CENTRING_ADMITTANCE * along * dt + float(np.clip(off, -CENTRING_SPEED * dt, CENTRING_SPEED * dt))
        self.shift = float(np.clip(self.shift + moved, -MAX_CENTRING, MAX_CENTRING))
        solution = self.robot.solve_ik(self.position + self.shift * self.fingers_axis, self.orientation)
        if solution.ok:
            self.robot.command_arm(solution.joints)
        state = super()._step()
        if state == MotionState.DONE and abs(off) > CENTRED and abs(self.shift) < MAX_CENTRING:
            self.state = MotionState.RUNNING  # still, but not yet on the handle with both fingers
        return self.state

    def stop(self) -> None:  # the hand stays where it centred: its setpoint, not the (sagging, noisy) encoders'
        self.robot.command_arm(self.robot.arm_setpoint)


SQUEEZE_RATE = 150.0  # N/s: how fast each finger's force rises from the touch to the squeeze (10 -> 40 N: 0.2 s)


class GuardedSqueeze(GripperMove):
    """Squeeze a handle the fingers have closed on, each finger's force rising from ``start`` to ``force`` at
    ``SQUEEZE_RATE``, guarded by the wrist: fingers around a handle balance, so the hand feels little of their
    squeeze, but fingers on its edge press it into its furniture, harder the harder they squeeze. Where the wrist
    feels more than ``limit`` the fingers open and the squeeze fails ``missed``. Measured unguarded: a lever held
    by its rounded edge pressed into its door with 117 N, a drawer's bar into its drawer with 101 N, and both
    failed anyway; 216 of 219 squeezes stayed under 45 N (the four shipped trees, 50 validation scenes each).
    Whether fingers that did close around it hold is for ``verify`` to say.

    ``tare`` is the wrist's reading with the hand free."""

    def __init__(self, robot: Robot, start: float, force: float, limit: float, tare: np.ndarray,
                 timeout: float = 2.0):
        super().__init__(robot, close=True, force=start, timeout=timeout)
        self.start, self.force, self.limit = start, force, limit
        self.tare = np.asarray(tare, dtype=float)
        self.grip = start

    def _step(self) -> MotionState:
        felt = float(np.linalg.norm(contact_force(self.robot, self.tare)))
        if felt > self.limit:
            self.robot.command_gripper(GRIPPER_OPEN, self.start)
            return self.fail(FailureReason.MISSED,
                             f"the wrist felt {felt:.0f} N (limit {self.limit:g}) as the fingers squeezed with "
                             f"{self.grip:.0f} N each: they press the handle into its furniture, not around it")
        self.grip = min(self.force, self.grip + SQUEEZE_RATE * self.robot.control_dt)
        self.robot.command_gripper(0.0, self.grip)
        state = super()._step()
        if state == MotionState.DONE and self.grip < self.force:
            self.state = MotionState.RUNNING  # the fingers are still, but their force is still rising
        return self.state


MAX_YIELD = 0.02  # m a yielding arc's hand may give way across its motion (a shaft estimated a couple of cm off)


class YieldingArc(ArcMove):
    """``ArcMove`` that yields across its motion to the force the wrist feels, as ``CompliantFollow`` does
    (``ADMITTANCE``): a held lever turned about a shaft estimated a centimetre off is followed round its own shaft
    instead of being forced round the estimate (which pressed it with 50-75 N across its motion, measured).
    ``tare`` is the wrist's reading with the hand free. The hand turns about a horizontal axis here, so its own
    weight shifts in the sensor's frame by up to a few newtons: within ``MAX_YIELD`` it drifts a few mm."""

    def __init__(self, robot: Robot, pivot: np.ndarray, axis: np.ndarray, angle: float, speed: float,
                 tare: np.ndarray, timeout: float = 6.0):
        self.offset = np.zeros(3)  # how far the hand has given way, added to the arc (before the arc is built)
        super().__init__(robot, pivot, axis, angle, speed, timeout=timeout)
        self.tare = np.asarray(tare, dtype=float)

    def pose_at(self, fraction: float) -> tuple[np.ndarray, np.ndarray]:
        position, orientation = super().pose_at(fraction)
        return position + self.offset, orientation

    def _step(self) -> MotionState:
        hand = self.robot.ee_pose()[0]
        along = unit(np.cross(self.axis, hand - self.pivot))
        force = contact_force(self.robot, self.tare)
        offset = self.offset + ADMITTANCE * (force - (force @ along) * along) * self.robot.control_dt
        norm = float(np.linalg.norm(offset))
        self.offset = offset * (MAX_YIELD / norm) if norm > MAX_YIELD else offset
        self.goal = self.pose_at(1.0)[0]
        return super()._step()
