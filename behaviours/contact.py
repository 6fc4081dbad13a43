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
GUARD_FOR = 2  # control steps the press must last (one step's jolt passes; the hand waits for it, not advancing)
RELIEVE = 0.002  # m the hand eases back once it has touched, so that it rests on what it met instead of pressing
CAREFUL_WITHIN = 0.03  # m: over its last few centimetres, where it meets what it moves to, a guarded move ...
CAREFUL_SPEED = 0.04  # m/s ... goes no faster than this: a step's travel into a rigid knob (~1e5 N/m) is its force


class GuardedMove(CartesianMove):
    """Move the grasp point in a straight line to a pose, stopping early where the wrist feels the hand pressed
    back by more than ``GUARD_FORCE`` (``touched``: done, not failed; the hand is as far in as it goes).
    ``tare`` is the wrist's reading with the hand free, taken as the move begins. The last ``CAREFUL_WITHIN`` goes
    at ``CAREFUL_SPEED`` at most, and a step that feels the press holds the hand's setpoint: at 0.1 m/s the palm
    met a knob with 56 N, and the next step, still advancing, with 222 N (measured)."""

    def __init__(self, robot: Robot, position: np.ndarray, orientation: np.ndarray, tare: np.ndarray,
                 speed: float = 0.1, timeout: float = 8.0):
        super().__init__(robot, position, orientation, speed=speed, timeout=timeout)
        self.tare = np.asarray(tare, dtype=float)
        self.direction = unit(self.goal - self.start)
        self.touched, self.pressed = False, 0

    def _step(self) -> MotionState:
        pressed_back = -float(contact_force(self.robot, self.tare) @ self.direction)
        self.pressed = self.pressed + 1 if pressed_back > GUARD_FORCE else 0
        if self.pressed >= GUARD_FOR:
            self.touched, self.state = True, MotionState.DONE
            hand, orientation = self.robot.ee_pose()
            eased = self.robot.solve_ik(hand - RELIEVE * self.direction, orientation)
            if eased.ok:
                self.robot.command_arm(eased.joints)
                self.robot.command_base(self.robot.base_pose)
            else:
                self.stop()
            return self.state
        if self.pressed:  # wait a step, advancing no further: a jolt passes, a touch stays
            self.robot.command_arm(self.robot.arm_setpoint)
            return self.state
        return super()._step()

    def advance(self) -> float:
        share = super().advance()
        if (1.0 - self.progress) * self.distance > CAREFUL_WITHIN:
            return share
        return min(share, self.robot.control_dt * CAREFUL_SPEED / max(self.distance, 1e-9))
