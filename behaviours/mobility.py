"""Moving the robot's body: driving the base and putting the arm in a named posture.

Use ``move_base`` for explicit repositioning (backing off, stepping aside) and ``move_arm`` to stow
the arm back, out of the camera's view, or hold it ready; ``approach`` repositions the base by itself.
"""

from __future__ import annotations

import numpy as np

from handlebt.behaviours.motion_behaviour import MotionBehaviour, Phase
from handlebt.behaviours.motions import BaseMove, JointMove
from handlebt.executive.core.params import Param
from handlebt.executive.core.registry import node

POSTURES = ("stow", "ready")
"""The named arm postures every robot offers (``robot.posture(name)``)."""


@node("move_base", category="base", params=(
    Param("forward", "float", "Distance ahead of the robot (negative: backwards).", 0.0, unit="m",
          minimum=-3.0, maximum=3.0),
    Param("left", "float", "Distance to the robot's left (negative: right).", 0.0, unit="m",
          minimum=-3.0, maximum=3.0),
    Param("turn", "float", "Turn counter-clockwise (negative: clockwise).", 0.0, unit="deg",
          minimum=-180.0, maximum=180.0),
    Param("speed", "float", "Top speed of the base.", 0.3, unit="m/s", minimum=0.01, maximum=1.0),
))
class MoveBase(MotionBehaviour):
    """Drive the base by an offset in its own frame, the arm held still."""

    def phases(self) -> list[Phase]:
        def drive():
            x, y, yaw = self.robot.base_pose
            forward, left = self.param("forward"), self.param("left")
            goal = (x + forward * np.cos(yaw) - left * np.sin(yaw), y + forward * np.sin(yaw) + left * np.cos(yaw),
                    yaw + np.radians(self.param("turn")))
            distance = float(np.hypot(forward, left))
            turn = abs(np.radians(self.param("turn")))  # the base turns at the same top speed, in rad/s
            return BaseMove(self.robot, goal, speed=self.param("speed"),
                            timeout=5.0 + 2 * max(distance, turn) / self.param("speed"))

        return [("drive", drive)]


@node("move_arm", category="base", params=(
    Param("posture", "str", "stow: raised back, out of the camera's view; ready: forward, hand level.",
          choices=POSTURES),
))
class MoveArm(MotionBehaviour):
    """Move the arm to a named posture in joint space."""

    def phases(self) -> list[Phase]:
        return [("posture", lambda: JointMove(self.robot, self.robot.posture(self.param("posture"))))]
