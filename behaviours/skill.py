"""The base of every skill: an ``Action`` that acts through a typed robot.

Subclass ``Skill`` (or ``MotionBehaviour`` for a skill that
moves) rather than ``Action`` when a node senses or commands the robot: ``self.robot`` is then the
``Robot`` interface, checked by the type checker, and a tree that runs
it without a robot (``handlebt show``, a tree test) gets a clear failure instead of an attribute error.
"""

from __future__ import annotations

from handlebt.behaviours.robot import Robot
from handlebt.executive.core.behaviour import Action, ParameterError


class Skill(Action):
    """A leaf that senses and acts through the robot interface."""

    @property
    def robot(self) -> Robot:
        """The robot the skill senses and acts through (for the simulator, an interface with no path to its
        truth); a ParameterError when the tree runs without one."""
        robot = self.ctx.robot
        if robot is None:
            raise ParameterError(f"{self.name} needs a robot, and this tree runs without one")
        checked: Robot = robot
        return checked
