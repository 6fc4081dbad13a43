"""The base of every skill: an ``Action`` that acts through a typed robot.

Subclass ``Skill`` (or ``MotionBehaviour`` for a skill that
moves) rather than ``Action`` when a node senses or commands the robot: ``self.robot`` is then the
``Robot`` interface, checked by the type checker, and a tree that runs
it without a robot (``handlebt show``, a tree test) gets a clear failure instead of an attribute error.
The robot driver's own errors end a skill with a typed reason (``driver_error``, ``ft_saturated``), the robot
held where it is, never as ``internal_error``.
"""

from __future__ import annotations

from handlebt.behaviours.robot import DriverError, Robot
from handlebt.behaviours.sensing import WristSaturated
from handlebt.executive.core.behaviour import Action, FailureReason, ParameterError


class Skill(Action):
    """A leaf that senses and acts through the robot interface."""

    expected_errors = ((DriverError, FailureReason.DRIVER_ERROR), (WristSaturated, FailureReason.FT_SATURATED))

    def halt(self) -> None:
        """Hold the arm at its setpoint and the base where it is (when the driver takes commands at all)."""
        robot = self.ctx.robot
        if robot is None:
            return
        try:
            robot.command_arm(robot.arm_setpoint)
            robot.command_base(robot.base_pose)
        except DriverError:
            pass  # it refuses this too: what it last took holds, as a driver's own safety stop would

    @property
    def robot(self) -> Robot:
        """The robot the skill senses and acts through (for the simulator, an interface with no path to its
        truth); a ParameterError when the tree runs without one."""
        robot = self.ctx.robot
        if robot is None:
            raise ParameterError(f"{self.name} needs a robot, and this tree runs without one")
        checked: Robot = robot
        return checked
