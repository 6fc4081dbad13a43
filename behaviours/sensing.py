"""What the robot can tell from its own senses: whether its hand holds a handle, and the load on its wrist.

Use ``grip`` for the grasp check and for noticing a slip: it reads only the finger positions (and
reports the efforts; a real gripper gives both), compared with the handle's perceived thickness, never
which link the fingers touch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handlebt.behaviours.robot import CameraFrame, NoFrame, Robot

MIN_GAP = 0.004  # m: fingers this close together hold nothing graspable
PINCHED = 0.4  # fingers closer than this fraction of the handle's thickness pinch its edge: they hold nothing
AT_LIMIT = 0.001  # m: a finger this close to the hand's centre is at its joint limit, blocked by nothing
WIDER_THAN_HANDLE = 0.006  # m: fingers stopped farther apart than the handle's thickness plus this hold
# something else: one finger presses the handle against nothing (it hooks the handle, it does not hold it). A bar
# held off-centre against a finger at its limit leaves the fingers 2-3 mm wider than the bar, and the perceived
# thickness (``bar_thickness``) is 0.0 mm off in the median, -2.4 to +2.0 mm p5-p95, at most 5.5 mm, on 195
# validation bars (100000-100039, the shipped CNN, realistic senses). Chosen on validation drawers and fridges
# 100000-100049 (robot-referee agreement): 2 mm 0.82 and 0.67 on the drawers' halves, 4 mm 0.98 and 0.97,
# 6 mm 1.00 and 0.98 (as before the thickness was mended, when it read +4.5 mm wide, up to 32 mm, by the extremes
# of the bar's points, and 2 mm was the margin)

WRIST_TARE = "wrist_tare"
"""Key of ``EpisodeContext.sensors`` under which ``approach`` keeps the wrist sensor's unloaded reading (taken at
the pre-grasp, the hand free): a force-torque sensor's offset drifts, so a skill subtracts it."""


AT_RANGE = 0.995
"""A reading this share of the wrist sensor's range, or more, is clipped (the sensor's range is its rated one)."""


UNRATED = (float("inf"), float("inf"))
"""The range of a robot that does not declare ``wrist_range`` (one written against 0.2's ``Robot``): its readings
are taken as they come, never as clipped."""


class WristSaturated(Exception):
    """The wrist sensor read the end of its range: the load on the hand is that much or more, nobody knows how
    much. A skill that regulates or guards a force cannot go on blind; it stops with ``ft_saturated``."""


def wrist_reading(robot: Robot) -> np.ndarray:
    """The wrist's force-torque reading (as ``Robot.wrist_wrench``); WristSaturated when an axis reads the end
    of the sensor's range. Read the wrist through this, never ``wrist_wrench`` alone: a clipped reading looks like
    a load the guards allow."""
    reading = robot.wrist_wrench()
    force_range, torque_range = getattr(robot, "wrist_range", UNRATED)
    force, torque = float(np.max(np.abs(reading[:3]))), float(np.max(np.abs(reading[3:])))
    if force >= AT_RANGE * force_range or torque >= AT_RANGE * torque_range:
        raise WristSaturated(f"the wrist sensor reads the end of its range ({force:.0f} N of {force_range:.0f} N, "
                             f"{torque:.1f} N·m of {torque_range:.1f} N·m): the load on the hand is unknown")
    return reading


def wrist_tare(robot: Robot, sensors: dict) -> np.ndarray:
    """The wrist's unloaded reading to subtract from what it reads now: the approach's (``WRIST_TARE`` in the
    episode's ``sensors``, taken with the hand free), else the reading now (a tree without an approach)."""
    tare = sensors.get(WRIST_TARE)
    return wrist_reading(robot) if tare is None else tare


FRESH_WITHIN = 0.1
"""s: a frame stamped no longer than this before the look that asked for it is fresh (a 30 Hz camera's frames lie
33 ms apart, and a driver's latency adds tens of ms)."""
FRAME_WAIT = 1.0
"""s: how long a look waits for a fresh frame (dropped ones, stale ones) before it gives up with ``no_frame``."""


def fresh_frame(robot: Robot, since: float) -> CameraFrame | None:
    """The head camera's frame, when it arrives and was taken since ``since`` (s, the skills' clock, less
    ``FRESH_WITHIN``); None when the driver dropped it (``NoFrame``) or handed over a stale one: look again on
    the next step. A frame that is not stamped is taken as fresh."""
    try:
        frame = robot.camera_frame()
    except NoFrame:
        return None
    return frame if frame.stamp is None or frame.stamp >= since - FRESH_WITHIN else None


SLIP_CLOSING = 0.003  # m: fingers that close this much further than when the pull began have lost their hold


@dataclass(frozen=True)
class Grip:
    """The hand's state as its senses say: ``holding`` and, in words, why (or why not)."""

    holding: bool
    why: str


def grip(robot: Robot, thickness: float, round_knob: bool = False) -> Grip:
    """Whether the fingers hold something of about ``thickness`` (m) between them.

    Fingers that closed on nothing are narrower than ``MIN_GAP``, and fingers narrower than
    ``PINCHED`` of the handle's thickness only pinch its edge. Fingers that both stopped short
    of their limits were both stopped by what they hold. When one finger went to its limit, the handle
    may be held off-centre against it, or the other finger alone may hook it: the gap then tells, held
    when it fits the handle (not wider than it by more than ``WIDER_THAN_HANDLE``). A ``round_knob``
    (a sphere: the perceived class says so) is never held against a finger at its limit: that finger
    passed the sphere's curve, and the other alone hooks it.
    """
    left, right = robot.finger_positions()
    gap = robot.finger_gap()
    squeeze = float(np.sum(np.abs(robot.finger_efforts())))
    shown = f"fingers {left * 1000:.1f} and {right * 1000:.1f} mm from the centre, squeezing {squeeze:.0f} N"
    if gap < MIN_GAP:
        return Grip(False, f"the fingers closed on nothing ({shown})")
    if gap < PINCHED * thickness:
        return Grip(False, f"the fingers pinch the edge of the {thickness * 1000:.0f} mm handle ({shown})")
    if gap > 2 * robot.finger_open - MIN_GAP:
        return Grip(False, f"the hand is open ({shown})")
    if round_knob and min(left, right) < AT_LIMIT:
        return Grip(False, f"one finger closed to its limit past the {thickness * 1000:.0f} mm knob: the other "
                           f"alone hooks it ({shown})")
    if min(left, right) < AT_LIMIT and gap > thickness + WIDER_THAN_HANDLE:
        return Grip(False, f"the fingers stopped {gap * 1000:.0f} mm apart, wider than the "
                           f"{thickness * 1000:.0f} mm handle: one finger alone touches it ({shown})")
    return Grip(True, f"holding the handle: gap {gap * 1000:.0f} mm for a {thickness * 1000:.0f} mm handle "
                      f"({shown})")


def still_holding(robot: Robot, gap_at_start: float) -> Grip:
    """Whether the fingers still hold what they held when a pull began (``gap_at_start``, m): a handle
    that slips out lets the fingers close (the first sign a gripper gives of a slip)."""
    gap = robot.finger_gap()
    if gap < MIN_GAP or gap < gap_at_start - SLIP_CLOSING:
        return Grip(False, f"the fingers closed from {gap_at_start * 1000:.0f} to {gap * 1000:.0f} mm")
    return Grip(True, f"the fingers hold at {gap * 1000:.0f} mm")


class SlipWatch:
    """Notices a held handle slipping out while a motion carries it: the fingers closing from the gap they
    held it at (``still_holding``) for longer than ``slip_time`` (s). Call ``hold`` when the motion
    begins and ``slipped`` every tick; a brief closing (a jolt) is forgiven."""

    def __init__(self, robot: Robot, slip_time: float):
        self.robot, self.slip_time = robot, slip_time
        self.gap_at_start, self.lost_for = 0.0, 0.0

    def hold(self) -> None:
        self.gap_at_start, self.lost_for = self.robot.finger_gap(), 0.0

    def slipped(self) -> Grip | None:
        """The failing grip once the handle has been lost for longer than ``slip_time``, else None."""
        sensed = still_holding(self.robot, self.gap_at_start)
        if sensed.holding:
            self.lost_for = 0.0
            return None
        self.lost_for += self.robot.control_dt
        return sensed if self.lost_for > self.slip_time else None
