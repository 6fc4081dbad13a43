"""Pushing a door open that opens away: the hand pushes its panel round the hinge, the base clear of the frame.

Use these for a door that swings away from the robot (through a doorway, into the room beyond), once it is
unlatched and ajar: ``push_door`` does, after ``pull: {swing: away}`` has cracked it open holding the handle and
``release`` and ``retreat`` have let go. Holding the handle all the way round does not work there: past 15-20
degrees the hand that follows the handle through the doorway brings the wrist against the frame, and the base
would have to follow it through. A person lets go and pushes the door with a flat hand instead; so does the
robot (as the PR2 did: Meeussen et al., "Autonomous door opening and plugging in with a personal robot", ICRA
2010).

``push_stance`` chooses where the base stands (facing the door's plane, its footprint ``STANCE_CLEARANCE`` short
of it, so the base never enters the doorway) and where on the panel the hand pushes (a share of the handle's
distance from the hinge: nearer the hinge pushes harder but travels less): where the base stands already when
that serves, else the first stance from which the arm reaches the whole arc, by the robot's own IK.
``tucked_pose`` draws the hand in over the base while the base moves there. ``ArcPush`` swings the hand round
the hinge, the arm alone, its fingertips on the panel, yielding along the panel's face to the friction it feels
there (``SLIDE_ADMITTANCE``) so that the fingertips stay where they touched and the hand's path is the door's own
circle; the hinge is refitted from it as the push goes (``ArticulationTracker``), which matters: a wide door's
hinge is often outside the camera's view when the robot looks, and its first estimate 15-20 cm short. The push
slows above ``EASE_FROM`` and stops advancing at ``HOLD_AT`` (the compliant pull's bounds), and ends when the
door has stopped coming for ``STALLED_FOR``. Where the arm's reach ends first, ``StanceMove`` steps the base
closer with the hand holding the door where it is, and the push goes on.

The arm's torque residual (``handlebt.behaviours.contact``) is not watched while the arm pushes: that observer is
static, for an arm held still, and a moving arm's residual swings to 60-70 N·m with nothing touching it
(measured on validation scenes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.behaviours.compliance import (
    PROGRESS,
    STALLED_FOR,
    ArticulationTracker,
    contact_force,
    horizontal,
    unit,
    within_lead,
    yielding_velocity,
)
from handlebt.behaviours.motions import Motion, MotionState, grasp_orientation
from handlebt.behaviours.robot import Robot
from handlebt.models.articulation import ArticulationModel
from handlebt.models.task import ArticulationKind

UP = np.array([0.0, 0.0, 1.0])
STANCE_CLEARANCE = 0.08  # m between the base's footprint and the door's plane (the wall it hangs in)
STANCE_DEPTHS = (0.0, 0.08, 0.16, 0.24)  # m the base may stand further back than that, nearest first
STANCE_SHIFTS = (0.0, -0.1, 0.1, -0.2, 0.2)  # m along the door's plane from the middle of the push's arc
CONTACT_SHARES = (0.5, 0.4, 0.6, 0.3)  # of the handle's distance from the hinge: where the hand pushes, in order
CHECK_EVERY = np.radians(5.0)  # rad between the arc's poses the stance's IK check solves
STANDOFF = 0.10  # m off the panel's plane (the hinge's) where the hand waits before it moves in to touch
SLIDE_ADMITTANCE = 0.003  # m/s per N: how fast the hand yields along the panel's face to the friction it feels
# there (sticking where it touched instead of sliding). Five times the pull's ADMITTANCE: only friction couples a
# fingertip to the panel along its face, a far softer contact than a held bar's
PUSH_HINGE_PRIOR = 0.005  # m²: the first hinge's weight in the push's refit, a sixteenth of a pull's: a fingertip
# that slides along the panel while the refit still holds to a wrong hinge traces that hinge's circle, and so
# confirms it (measured: with the pull's weight, a hinge 16 cm short stayed 12 cm short after 40 deg)
TURN_WITH = 0.5  # of the door's turn the hand turns with it about the vertical (all of it: more IK fails;
# none: the fingertips meet a panel turned 75 deg on their edge)


@dataclass(frozen=True)
class PushPlan:
    """Where the base stands and how the hand pushes: round ``hinge`` (odometry frame) about ``axis`` (vertical,
    positive opening), the panel closed along ``closed`` (unit, horizontal, from the hinge toward the handle), the
    hand ``radius`` from the hinge at ``height``, from ``start`` to ``goal`` (rad open)."""

    base: np.ndarray  # x, y, yaw
    hinge: np.ndarray
    axis: np.ndarray
    closed: np.ndarray
    radius: float
    height: float
    start: float
    goal: float
    handle: np.ndarray  # where the handle was with the door closed
    wall: np.ndarray  # a point of the closed door's face (perception's): the plane the base stands short of
    moved: bool = False  # the base must move to ``base`` first (else it stands where it is)

    def depth(self, base: np.ndarray) -> float:
        """How far a base pose's origin is from the door's plane, on the robot's side (m)."""
        return float(horizontal(np.array([base[0], base[1], 0.0]) - self.wall) @ self.front)

    @property
    def handle_radius(self) -> float:
        """How far along the closed panel the handle was from the hinge (m)."""
        return float(horizontal(self.handle - self.hinge) @ self.closed)

    @property
    def front(self) -> np.ndarray:
        """The closed panel's normal on the side the hand pushes from (against the way it opens)."""
        return -unit(np.cross(self.axis, self.closed))

    def turn(self, angle: float) -> Rotation:
        return Rotation.from_rotvec(self.axis * angle)

    def pose(self, angle: float, standoff: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The hand's position and quaternion on the panel at ``angle`` open, ``standoff`` off its plane."""
        turn = self.turn(angle)
        point = self.hinge + turn.apply(self.radius * self.closed + standoff * self.front)
        point[2] = self.height
        frame = np.column_stack([self.front, np.cross(UP, self.front), UP])  # x out of the panel, z up
        closed = Rotation.from_quat(grasp_orientation(frame))
        return point, (self.turn(TURN_WITH * angle) * closed).as_quat()

    def opened(self, hand: np.ndarray) -> float:
        """How far open a panel the hand touches at ``hand`` is (rad), about the estimated hinge."""
        a, b = horizontal(self.closed), horizontal(np.asarray(hand) - self.hinge)
        return float(np.arctan2(np.cross(a, b) @ self.axis, a @ b))


def push_stance(robot: Robot, model: ArticulationModel, handle: np.ndarray, out: np.ndarray, wall: np.ndarray,
                start: float, goal: float, footprint: tuple[float, float],
                hand: np.ndarray | None = None) -> PushPlan | None:
    """Where to stand and push from: the base where it is when that serves, else the first of the stances
    ``CONTACT_SHARES`` x ``STANCE_DEPTHS`` x ``STANCE_SHIFTS`` (in that order) from which the arm reaches the push's
    whole arc, ``start`` to ``goal`` open (rad), with the base's ``footprint`` (half its length, half its width, m)
    short of the door's plane; ``None`` when none does. With ``hand`` (the hand on the panel now) the push goes on
    from there, the contact the hand's: from where the base stands if the arm reaches the rest of the arc, else
    from the first stance to which the base can step with the arm holding the hand where it is.

    ``model`` is the door's hinge as estimated (its axis positive the way it opens), ``handle`` where the handle
    was with the door closed, ``out`` the closed panel's normal toward the robot (the handle's detected box: the
    line from the hinge to the handle leans off the panel by the handle's standoff) and ``wall`` a point of the
    closed panel's face, odometry frame."""
    assert model.hinge_point is not None and model.hinge_axis is not None
    hinge = np.asarray(model.hinge_point, dtype=float)
    axis = np.array([0.0, 0.0, float(np.sign(model.hinge_axis[2])) or 1.0])
    front = unit(horizontal(np.asarray(out, dtype=float)))
    along_panel = unit(np.cross(UP, front))
    to_handle = horizontal(np.asarray(handle) - hinge)
    closed = along_panel if to_handle @ along_panel > 0 else -along_panel  # from the hinge toward the handle
    handle_radius = float(to_handle @ closed)
    yaw = float(np.arctan2(-front[1], -front[0]))  # facing the panel
    nearest = footprint[0] + STANCE_CLEARANCE  # the base's origin at least this far from the door's plane
    angles = [*np.arange(start, goal, CHECK_EVERY), goal]
    height = float(handle[2]) if hand is None else float(hand[2])
    radii = ([share * handle_radius for share in CONTACT_SHARES] if hand is None
             else [float(np.linalg.norm(horizontal(np.asarray(hand) - hinge)))])
    here = robot.base_pose
    for radius in radii:
        plan = PushPlan(here, hinge, axis, closed, radius, height, start, goal, np.asarray(handle, dtype=float),
                        np.asarray(wall, dtype=float))
        if plan.depth(here) >= nearest and _reaches(robot, plan, angles, hand):
            return plan
    for radius in radii:
        along = radius * (np.cos(start) + np.cos(goal)) / 2  # the middle of the arc, along the closed panel
        for depth in STANCE_DEPTHS:
            for shift in STANCE_SHIFTS:
                spot = hinge + (along + shift) * closed + (nearest + depth + (wall - hinge) @ front) * front
                plan = PushPlan(np.array([spot[0], spot[1], yaw]), hinge, axis, closed, radius, height, start, goal,
                                np.asarray(handle, dtype=float), np.asarray(wall, dtype=float), moved=True)
                if _reaches(robot, plan, angles, hand):
                    return plan
    return None


def _reaches(robot: Robot, plan: PushPlan, angles: list[float], hand: np.ndarray | None) -> bool:
    """Whether, from ``plan.base``, the arm reaches where the push begins (the waiting pose; or ``hand``, held where
    it is) and then every pose of the arc, each solved from the last (as the push will move)."""
    joints = robot.arm_positions
    if hand is None:
        first = [(plan.base, plan.pose(plan.start, STANDOFF))]
    else:  # the hand held where it is while the base steps there (``StanceMove``), then the rest of the arc
        held = (hand, robot.ee_pose()[1])
        first = [(robot.base_pose + (plan.base - robot.base_pose) * share, held) for share in (0.25, 0.5, 0.75, 1.0)]
    for base, pose in [*first, *((plan.base, plan.pose(angle)) for angle in angles)]:
        solution = robot.solve_ik(*pose, base_pose=base, seed=joints)
        if not solution.ok:
            return False
        joints = solution.joints
    return True


BEYOND = 0.05  # m past the closed door's face a point must lie to be of the door pushed open (not the wall)
JAMB_CLEAR = 0.03  # m along the closed door from the hinge a point must lie (not the doorway's side beside it) ...
DOORWAY_DEPTH = 0.20  # m ... unless it lies this far past the door's plane: deeper than an interior wall
HAND_ON_PANEL = 0.06  # m: the hand pushing the panel lies at most this far off the line its points fit
LOOK_BAND = (0.30, 0.15)  # m: panel points from this height up to this far below the hand (the arm is not there)
MIN_PANEL_POINTS = 150
PANEL_INLIER = 0.02  # m from the fitted line: a point of the panel


@dataclass(frozen=True)
class DoorSeen:
    """A pushed door as the camera sees it: its angle open (rad) and its hinge (odometry frame), where its panel's
    line meets the door's closed plane; ``points``: how many points of the panel the fit rests on."""

    angle: float
    hinge: np.ndarray
    points: int


def door_seen(points: np.ndarray, plan: PushPlan, hand: np.ndarray) -> DoorSeen | None:
    """The door a push swung away, from depth ``points`` (N×3, odometry frame): the points past the door's closed
    plane, within the door's width of its hinge and clear of the doorway's side, in a band of heights below the
    hand (``LOOK_BAND``), lie on its panel; the line they fit is the panel's, kept only if the hand pushing the
    panel lies on it. ``None`` when too few are seen (the door is still nearly shut, or hidden).

    Use it to check how far a push opened a door: the hand's own angle rests on the hinge as estimated, and a
    wide door's hinge is often outside the camera's view when the robot first looks (15-20 cm short)."""
    beyond = -(points - plan.wall) @ plan.front
    along = (points - plan.hinge) @ plan.closed
    low, below_hand = LOOK_BAND
    reach = plan.handle_radius + 0.1  # no point of the panel lies further from the hinge
    # beside the hinge (along <= JAMB_CLEAR) lies the doorway's side, but only as deep as the wall: a door pushed
    # past 90 deg lies there too, and further beyond
    clear_of_jamb = (along > JAMB_CLEAR) | (beyond > DOORWAY_DEPTH)
    panel = points[(beyond > BEYOND) & (beyond < reach) & (along > -reach) & (along < plan.handle_radius)
                   & clear_of_jamb & (points[:, 2] > low) & (points[:, 2] < hand[2] - below_hand)]
    if len(panel) < MIN_PANEL_POINTS:
        return None
    flat = panel[:, :2]
    for _ in range(2):  # a line by PCA, then again on the points near it
        centre = flat.mean(axis=0)
        direction = np.linalg.svd(flat - centre, full_matrices=False)[2][0]
        normal = np.array([-direction[1], direction[0]])
        near = np.abs((flat - centre) @ normal) < PANEL_INLIER
        if near.sum() < MIN_PANEL_POINTS:
            return None
        flat = flat[near]
    out = np.array([*direction, 0.0])
    if out @ plan.front > 0:  # from the hinge into the room beyond
        out = -out
    angle = float(np.arctan2(-(out @ plan.front), out @ plan.closed))
    # the hinge: where the panel's line crosses the closed plane's (through the estimated hinge, along ``closed``)
    centre3 = np.array([*centre, plan.hinge[2]])
    crossing = -((centre3 - plan.hinge) @ plan.front) / (out @ plan.front)
    hinge = centre3 + crossing * out
    if abs(float((horizontal(hand) - horizontal(centre3)) @ np.array([*normal, 0.0]))) > HAND_ON_PANEL:
        return None  # the hand pushing the panel is not on this line: it is not the panel's
    return DoorSeen(angle, np.array([hinge[0], hinge[1], plan.hinge[2]]), len(flat))


TUCKED = (0.05, 0.13, 0.21)  # m ahead of the base's front edge the hand is drawn in to, nearest first


def tucked_pose(robot: Robot) -> tuple[np.ndarray, np.ndarray] | None:
    """The hand drawn in over the base's front edge at its height and orientation (odometry frame), so that it
    moves with the base without reaching past it: the first of ``TUCKED`` the arm reaches; ``None`` if none."""
    hand, orientation = robot.ee_pose()
    x, y, yaw = robot.base_pose
    ahead = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    for extra in TUCKED:
        spot = np.array([x, y, hand[2]]) + (robot.base_footprint[0] + extra) * ahead
        if robot.reachable(spot, orientation).ok:
            return spot, orientation
    return None


class StanceMove(Motion):
    """Drive the base to ``pose`` (x, y, yaw) while the arm keeps the hand where it is (odometry frame), by IK at
    every step: a hand on a door holds it there while the base steps closer. Where the arm can no longer keep
    the hand there, the base stops there: done, not failed (the hand still holds the door, and the push goes on
    from where the base is)."""

    def __init__(self, robot: Robot, pose: np.ndarray, speed: float = 0.15, tolerance: float = 0.01,
                 timeout: float = 15.0):
        super().__init__(robot, timeout)
        self.goal = np.asarray(pose, dtype=float).copy()
        yaw = robot.base_pose[2]
        self.goal[2] = yaw + (self.goal[2] - yaw + np.pi) % (2 * np.pi) - np.pi  # turn the short way
        self.hand, self.orientation = robot.ee_pose()
        self.speed, self.tolerance = speed, tolerance

    def _step(self) -> MotionState:
        solution = self.robot.solve_ik(self.hand, self.orientation)
        if not solution.ok:
            self.state = MotionState.DONE
            self.stop()
            return self.state
        self.robot.command_arm(solution.joints)
        error = self.robot.base_pose - self.goal
        if np.hypot(error[0], error[1]) < self.tolerance and abs(error[2]) < 0.02:
            self.state = MotionState.DONE
        else:
            self.robot.command_base(self.goal, max_velocity=self.speed)
        return self.state


class ArcPush(Motion):
    """Swing the hand round the door's hinge from where it touched the panel to ``plan.goal`` open, the arm alone,
    yielding to the force across its motion as ``CompliantFollow`` does (see the module); ``handle`` is where the
    handle was with the door closed, ``tare`` the wrist's reading with the hand free, ``prior`` the hinge to start
    from (``plan``'s when not given) and ``prior_weight`` how much it holds the refit (more for a hinge the camera
    saw than for the pull's).

    Yielding across the motion lets the fingertips stay where they touched the panel instead of sliding along it,
    so the hand's path is the door's own circle: ``tracker`` refits the hinge from it as the push goes, and
    ``opened`` measures the door's angle about that. Done at the goal, when the door stops coming for
    ``STALLED_FOR`` (``stalled``), or where the arm's reach ends (``out_of_reach``)."""

    def __init__(self, robot: Robot, plan: PushPlan, handle: np.ndarray, speed: float, tare: np.ndarray,
                 prior: ArticulationModel | None = None, prior_weight: float = PUSH_HINGE_PRIOR,
                 timeout: float = 20.0):
        super().__init__(robot, timeout)
        self.plan, self.handle, self.speed, self.tare = plan, np.asarray(handle, dtype=float), speed, tare
        touch, orientation = robot.ee_pose()
        self.start_rotation = Rotation.from_quat(orientation).as_matrix()
        estimate = prior or ArticulationModel(ArticulationKind.DOOR, hinge_point=plan.hinge, hinge_axis=plan.axis,
                                              radius=plan.radius, evidence="the hinge the pull estimated")
        self.tracker = ArticulationTracker(estimate, touch, prior_weight=prior_weight)
        self.target = touch.copy()
        self.last_moved, self.still_for = touch, 0.0  # where the hand was when it last made progress
        self.stalled = self.out_of_reach = False

    def opened(self, hand: np.ndarray) -> float:
        """How far open the door is with the fingertips on its panel at ``hand`` (rad): the angle between the closed
        handle and the hand round the hinge as now estimated."""
        model = self.tracker.model
        assert model.hinge_point is not None and model.hinge_axis is not None
        a, b = horizontal(self.handle - model.hinge_point), horizontal(np.asarray(hand) - model.hinge_point)
        return float(np.arctan2(np.cross(a, b)[2], a @ b) * np.sign(model.hinge_axis[2]))

    def _step(self) -> MotionState:
        dt = self.robot.control_dt
        hand = self.robot.ee_pose()[0]
        self.tracker.update(hand)
        reached = self.opened(hand)
        if reached >= self.plan.goal:
            self.state = MotionState.DONE
            return self.state
        if np.linalg.norm(horizontal(hand - self.last_moved)) > PROGRESS:  # by the hand's travel: a refit moves
            self.last_moved, self.still_for = hand, 0.0  # the angle measured, not the door
        else:
            self.still_for += dt
            if self.still_for >= STALLED_FOR:
                self.stalled, self.state = True, MotionState.DONE
                self.stop()
                return self.state
        pushed = horizontal(contact_force(self.robot, self.tare))  # the panel pressing the hand back, and across
        velocity, _ = yielding_velocity(self.tracker.direction(hand), pushed, self.speed, SLIDE_ADMITTANCE)
        self.target = within_lead(self.target + velocity * dt, hand)
        rotation = Rotation.from_euler("z", TURN_WITH * self.tracker.turned(hand)).as_matrix() @ self.start_rotation
        solution = self.robot.solve_ik(self.target, Rotation.from_matrix(rotation).as_quat())
        if not solution.ok:
            self.out_of_reach, self.state = True, MotionState.DONE
            self.stop()
            return self.state
        self.robot.command_arm(solution.joints)
        return self.state
