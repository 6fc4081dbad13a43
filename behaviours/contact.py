"""Feeling unexpected contact on the arm: what its joints bear against what its own model says they should.

Use ``ContactWatch`` in a skill that moves the arm, or carries it on the base, while the hand holds
something: it compares the efforts the arm's motors apply (``Robot.arm_efforts``) with what the robot's
model of itself says they would be holding the arm where its encoders say it is, under gravity and the
load its wrist sensor reads (``Robot.holding_efforts``). What remains, the torque residual, is a force on
the arm somewhere other than the hand: a forearm against a door frame, an elbow on an open drawer. It is
the static form of the momentum observer (De Luca & Mattone, "Sensorless robot collision detection and
hybrid force/motion control", ICRA 2005), enough for an arm the base carries with its joints held still;
contact on the hand itself shows at the wrist, where ``CompliantFollow`` yields to it.

A residual must stay above ``RESIDUAL_LIMIT`` for ``CONTACT_FOR`` to count: the arm settling after a move,
or a stick-slip jolt at the handle, passes.

Use ``GuardedMove`` for a hand moving in until it meets what it is reaching for: it stops where the wrist
feels the hand pressed back (``approach``'s last straight move in, whose fingertips may reach the panel
behind a bar before the grasp point does), rather than driving the fingers into the furniture.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from handlebt.behaviours.compliance import contact_force, unit
from handlebt.behaviours.motions import CartesianMove, MotionState
from handlebt.behaviours.robot import Robot
from handlebt.behaviours.sensing import wrist_reading

RESIDUAL_LIMIT = 25.0  # N·m on any joint. Measured: a held arm's residual stays within ~5 N·m under a load at the
# hand; pulling a drawer, up to ~15 N·m on the shoulder that the model does not explain (no contact found); a
# forearm shoved into a door frame, 40-100 N·m. A 60 N sideways push on the forearm reads only ~13 N·m: the
# watch notices contact of ~120 N and more there, less nearer the shoulder
CONTACT_FOR = 0.1  # s a residual must last to be a contact


@dataclass(frozen=True)
class Contact:
    """Unexpected contact: which arm joint (1-7, base to wrist) feels it most, and by how much (N·m)."""

    joint: int
    residual: float

    @property
    def why(self) -> str:
        return (f"joint {self.joint} of the arm bears {self.residual:+.0f} N·m more than its model expects "
                "holding the arm and what the wrist carries: something touches the arm")


class ContactWatch:
    """Watch the arm for unexpected contact; ``tare`` is the wrist's unloaded reading (six values)."""

    def __init__(self, robot: Robot, tare: np.ndarray):
        self.robot = robot
        self.tare = np.asarray(tare, dtype=float)
        self.lasting = 0.0

    def residual(self) -> np.ndarray:
        """The arm's measured joint efforts less what its model expects now (N·m, one per joint)."""
        load = wrist_reading(self.robot) - self.tare
        return self.robot.arm_efforts() - self.robot.holding_efforts(self.robot.arm_positions, load)

    def touched(self) -> Contact | None:
        """Call once per control step: the contact once a residual has lasted ``CONTACT_FOR``, else None."""
        residual = self.residual()
        joint = int(np.argmax(np.abs(residual)))
        if abs(residual[joint]) < RESIDUAL_LIMIT:
            self.lasting = 0.0
            return None
        self.lasting += self.robot.control_dt
        return Contact(joint + 1, float(residual[joint])) if self.lasting >= CONTACT_FOR else None


GUARD_FORCE = 15.0  # N pressing the hand back against its motion: it has met something (a bar only between the
# fingers pushes them sideways, not back)
GUARD_FOR = 2  # control steps the press must last (one step's jolt passes; the hand waits for it, not advancing) ...
HARD_PRESS = 3 * GUARD_FORCE  # N ... unless it is this hard: a step that meets a rigid knob with the palm
CAREFUL = ((0.03, 0.04), (0.012, 0.015))  # (m, m/s): within the first of each pair's distance of its goal, where it
# meets what it moves to, a guarded move goes no faster than its speed. A step's travel into a rigid knob (~1.3e5
# N/m) is its force: at 0.035 m/s, 38-82 N. A palm meets a knob 2-10 mm short of the goal (validation scenes)
RELIEVED = 5.0  # N: once it has touched, the hand eases back until it presses no harder than this on what it met ...
RELIEVE_STEP = 0.0005  # m ... by this much a control step ...
MAX_RELIEVE = 0.006  # m ... and no farther (what it met gives way, or the reading will not settle)
AT_REST = 0.0002  # m: a hand coming no nearer its goal than this ...
REST_FOR = 0.1  # s ... for this long has come to rest, and within this of it has arrived:
REST_WITHIN = 0.008  # m, about the bar's half thickness


def planned_time(distance: float, speed: float) -> float:
    """How long a guarded move of ``distance`` (m) at ``speed`` (m/s) takes, its careful last centimetres included."""
    edges = sorted({0.0, distance, *(within for within, _ in CAREFUL if within < distance)})
    return sum((high - low) / min([speed, *(slower for within, slower in CAREFUL if within >= high)])
               for low, high in itertools.pairwise(edges))


class GuardedMove(CartesianMove):
    """Move the grasp point in a straight line to a pose, stopping early where the wrist feels the hand pressed
    back by more than ``GUARD_FORCE`` (``touched``: done, not failed; the hand is as far in as it goes).
    ``tare`` is the wrist's reading with the hand free, taken as the move begins; by default the move times out
    after twice the time it plans to take (``planned_time``).

    Its last few centimetres go slower (``CAREFUL``), and a step that feels the press holds the hand's setpoint:
    at 0.1 m/s the palm met a knob with 56 N, and the next step, still advancing, with 222 N (measured). Once
    touched, the hand eases back until it rests on what it met (``RELIEVED``) before the move is done: what
    closes the fingers next holds the hand where it then is, and held where it touched, a palm on a rigid knob
    pressed it with ~80 N through the whole close (measured)."""

    def __init__(self, robot: Robot, position: np.ndarray, orientation: np.ndarray, tare: np.ndarray,
                 speed: float = 0.1, timeout: float | None = None):
        distance = float(np.linalg.norm(np.asarray(position) - robot.ee_pose()[0]))
        if timeout is None:  # twice the time it plans to take, and a half second: a hand held up on its way
            timeout = 0.5 + 2 * planned_time(distance, speed)
        super().__init__(robot, position, orientation, speed=speed, timeout=timeout)
        self.tare = np.asarray(tare, dtype=float)
        self.direction = unit(self.goal - self.start)
        self.touched, self.pressed = False, 0
        self.eased = 0.0  # m the hand has eased back since it touched
        self.closest, self.resting = np.inf, 0  # once the path's end is commanded: the nearest the hand came, and
        # how many steps since it came nearer
        self.touched_at = self.start

    def _step(self) -> MotionState:
        pressed_back = -float(contact_force(self.robot, self.tare) @ self.direction)
        if self.touched:
            return self._relieve(pressed_back)
        self.pressed = self.pressed + 1 if pressed_back > GUARD_FORCE else 0
        if self.pressed >= GUARD_FOR or pressed_back > HARD_PRESS:
            self.touched, self.touched_at = True, self.robot.ee_pose()[0]
            return self._relieve(pressed_back)
        if self.pressed:  # wait a step, advancing no further: a jolt passes, a touch stays
            self.robot.command_arm(self.robot.arm_setpoint)
            return self.state
        state = super()._step()
        if state == MotionState.RUNNING and self.progress >= 1.0:
            self._arrived()
        return self.state

    def _arrived(self) -> None:
        """Done once the path's end is commanded and the hand has come to rest within ``REST_WITHIN`` of the goal,
        though short of it by more than the tolerance: a slow hand has no overshoot to carry it past the arm's own
        sag (4.4 mm, measured). Farther short, it is held up (a timeout)."""
        left = float(np.linalg.norm(self.robot.ee_pose()[0] - self.goal))
        if left < self.closest - AT_REST or left > REST_WITHIN:
            self.closest, self.resting = left, 0
            return
        self.resting += 1
        if self.resting * self.robot.control_dt >= REST_FOR:
            self.state = MotionState.DONE

    def _relieve(self, pressed_back: float) -> MotionState:
        """Ease the hand back along its motion a step at a time until it presses no harder than ``RELIEVED``."""
        if pressed_back <= RELIEVED or self.eased >= MAX_RELIEVE:
            self.state = MotionState.DONE
            return self.state
        self.eased = min(self.eased + RELIEVE_STEP, MAX_RELIEVE)
        eased = self.robot.solve_ik(self.touched_at - self.eased * self.direction, self.goal_orn)
        if not eased.ok:
            self.stop()
            self.state = MotionState.DONE
            return self.state
        self.robot.command_arm(eased.joints)
        self.robot.command_base(self.robot.base_pose)
        return self.state

    def advance(self) -> float:
        share, left = super().advance(), (1.0 - self.progress) * self.distance
        for within, speed in CAREFUL:
            if left <= within:
                share = min(share, self.robot.control_dt * speed / max(self.distance, 1e-9))
        return share
