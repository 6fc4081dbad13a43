"""Articulation skills: opening what a held handle belongs to.

``pull`` takes the drawer or door that owns the selected handle from the robot's map of the scene's
kinematics (a drawer slides along its front's normal, a door turns about its hinge) and carries the
hand along that path by driving the base, the arm held still.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from py_trees.common import Status
from scipy.spatial.transform import Rotation

from behaviours.handles import articulation_of
from behaviours.motion_behaviour import MotionBehaviour, Phase, PhaseFailure
from behaviours.motions import FollowWithBase, door_path, drawer_path
from executive.core.behaviour import FailureReason
from executive.core.context import EpisodeContext
from executive.core.params import Param
from executive.core.registry import node
from models.task import ArticulationKind, format_opening


@node("pull", category="articulation", params=(
    Param("handle", "mapping", "The handle being held (a detection).", "{handle}"),
    Param("distance", "float", "How far to pull a drawer out.", 0.30, unit="m", minimum=0.0, maximum=1.0),
    Param("angle", "float", "How far to swing a door open.", 75.0, unit="deg", minimum=0.0, maximum=120.0),
    Param("speed", "float", "Speed of the hand along the path.", 0.10, unit="m/s", minimum=0.01, maximum=0.5),
    Param("slip_time", "float", "How long the fingers may lose the handle before the pull fails as slipped.",
          0.2, unit="s", minimum=0.0, maximum=5.0),
))
class Pull(MotionBehaviour):
    """Open the held handle's drawer straight out by ``distance``, or its door along the hinge arc by ``angle``.

    Fails with ``missed`` when the hand holds nothing at the start and ``slipped`` when the handle
    escapes the fingers on the way.
    """

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self.art: Any = None
        self.lost_for = 0.0

    def phases(self) -> list[Phase]:
        box, self.art = articulation_of(self)
        self.lost_for = 0.0

        def follow():
            art = self.art
            if art is None:
                raise PhaseFailure(FailureReason.MISSED, "the handle belongs to nothing that opens")
            if not self.world.is_grasped(art):
                raise PhaseFailure(FailureReason.MISSED, f"the hand is not holding the {art.name}'s handle")
            hand_position, hand_orientation = self.world.robot.ee_pose()
            hand_rotation = Rotation.from_quat(hand_orientation).as_matrix()
            if art.kind == ArticulationKind.DRAWER:
                path = drawer_path(hand_position, hand_rotation, box.rotation[:, 0])
                length = self.param("distance")
            else:
                path = door_path(hand_position, hand_rotation, art.hinge_point_world, art.hinge_axis_world)
                length = np.radians(self.param("angle")) * path.radius
            return FollowWithBase(self.world, path, length, self.param("speed"),
                                  timeout=5.0 + 2 * length / self.param("speed"))

        return [("pull", follow)]

    def monitor(self) -> Status | None:
        if self.world.held is self.art:  # the world checks what the fingers hold every step
            self.lost_for = 0.0
            return None
        self.lost_for += self.world.control_dt
        if self.lost_for > self.param("slip_time"):
            self._motion.stop()
            opening = self.world.opening(self.art)
            return self.fail(FailureReason.SLIPPED, f"the handle slipped out of the fingers at "
                                                    f"{format_opening(opening, self.art.kind)} open")
        return None
