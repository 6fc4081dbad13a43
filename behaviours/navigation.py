"""Finding the way across a room: a map of the floor from the robot's own depth, and driving to a handle.

Use ``update_map`` at every look while the robot searches (it folds the head camera's depth into the occupancy
grid on the blackboard, ``room_map``), ``go_to_handle`` to drive the base from wherever it stands to a standing
pose in front of a handle it has seen, round everything the map holds (the opening subtrees take over from
there), and ``go_to_open_floor`` to look again from the middle of the floor it has seen. The robot is never told
where anything is: the map and the handle are its own perception, in its odometry frame.
"""

from __future__ import annotations

import functools
from collections.abc import Iterator
from typing import Any

import numpy as np
from py_trees.common import Status

from handlebt.behaviours.handles import perceived_handle
from handlebt.behaviours.motion_behaviour import MotionBehaviour, Phase, PhaseFailure
from handlebt.behaviours.motions import BaseMove
from handlebt.behaviours.robot import Robot
from handlebt.behaviours.sensing import FRAME_WAIT, fresh_frame
from handlebt.behaviours.skill import Skill
from handlebt.executive.core.behaviour import FailureReason, ParameterError
from handlebt.executive.core.params import Param
from handlebt.executive.core.registry import node
from handlebt.models.handle import Handle
from handlebt.models.occupancy import MAP_KEY, PATH_KEY, OccupancyGrid, Path

MAP_STRIDE = 3  # map every third pixel of every third row: ~8 000 points a look at 320×240
FOOTPRINT_MARGIN = 0.08  # m kept between the base's sides and anything the map holds


@node("update_map", category="navigation", params=(
    Param("map", "str", "Blackboard key of the occupancy grid, made at the first look and added to at each.",
          MAP_KEY, blackboard=False, direction="out", value_type="room_map"),
    Param("extent", "float", "How far the grid reaches from the odometry frame's origin, each way.", 8.0, unit="m",
          minimum=2.0, maximum=50.0),
))
class UpdateMap(Skill):
    """Fold the head camera's depth into the map of the floor: where something stands, seen from here."""

    def start(self) -> None:
        self.since = self.ctx.clock.now

    def step(self) -> Status:
        frame = fresh_frame(self.robot, self.since)
        if frame is None:
            if self.ctx.clock.now - self.since >= FRAME_WAIT:
                return self.fail(FailureReason.NO_FRAME, f"no fresh frame came from the head camera in "
                                                         f"{FRAME_WAIT:g} s")
            return Status.RUNNING
        key = self.params["map"]
        grid = self.ctx.blackboard.get(key) if self.ctx.blackboard.exists(key) else None
        if not isinstance(grid, OccupancyGrid):
            grid = OccupancyGrid(self.param("extent"))
        mask = np.zeros(frame.depth.shape, dtype=bool)
        mask[::MAP_STRIDE, ::MAP_STRIDE] = True
        standing = grid.add_points(frame.back_project(mask & frame.valid_depth()))
        self.ctx.blackboard.set(key, grid)
        self.feedback_message = f"{standing} points of things standing on the floor; {grid.looks} looks"
        return Status.SUCCESS


def _footprint(robot: Robot) -> tuple[float, float]:
    half_length, half_width = robot.base_footprint
    return half_length + FOOTPRINT_MARGIN, half_width + FOOTPRINT_MARGIN


def _drive_along(robot: Robot, path: Path, yaw: float, speed: float) -> Iterator[Phase]:
    """The phases that drive a path: turn to ``yaw`` where the base stands, then each straight leg at it."""
    start = robot.base_pose
    turn = abs((yaw - start[2] + np.pi) % (2 * np.pi) - np.pi)

    def drive(x: float, y: float, timeout: float, tolerance: float) -> BaseMove:
        return BaseMove(robot, (x, y, yaw), speed=speed, tolerance=tolerance, timeout=timeout)

    yield "turn", functools.partial(drive, start[0], start[1], 5.0 + 2 * turn / speed, 0.005)
    for index, (x, y) in enumerate(path.waypoints[1:]):
        leg = float(np.hypot(x - robot.base_pose[0], y - robot.base_pose[1]))
        yield f"leg {index + 1}/{len(path.waypoints) - 1}", functools.partial(drive, x, y, 5.0 + 2 * leg / speed, 0.02)


def _grid(behaviour: Any) -> OccupancyGrid:
    grid = behaviour.param("map")
    if not isinstance(grid, OccupancyGrid):
        raise ParameterError("parameter 'map' is not an occupancy grid; pass what update_map wrote, e.g. "
                             '"{room_map}"')
    return grid


def standing_pose_before(handle: Handle, distance: float) -> np.ndarray | None:
    """The base pose ``distance`` m in front of a perceived handle, facing it (None when its box does not say
    which way its panel faces)."""
    out = np.asarray(handle.box.rotation, dtype=float)[:2, 0]
    if np.linalg.norm(out) < 1e-6:
        return None
    out = out / np.linalg.norm(out)
    centre = np.asarray(handle.box.centre, dtype=float)
    return np.array([centre[0] + distance * out[0], centre[1] + distance * out[1], np.arctan2(-out[1], -out[0])])


@node("go_to_handle", category="navigation", writes=(PATH_KEY,), params=(
    Param("handle", "mapping", "The handle to go to (a detection).", "{handle}", value_type="handle"),
    Param("map", "any", "The occupancy grid update_map built.", f"{{{MAP_KEY}}}", value_type="room_map"),
    Param("distance", "float", "How far in front of the handle the base stops (from its centre; the opening "
                               "skills start from 0.6-1.2 m).", 0.80, unit="m", minimum=0.4, maximum=2.0),
    Param("speed", "float", "Top speed of the base.", 0.4, unit="m/s", minimum=0.05, maximum=1.0),
))
class GoToHandle(MotionBehaviour):
    """Drive the base to stand in front of a handle, on the shortest way round everything its map holds.

    It turns to face the handle's panel where it stands, then drives the way's straight legs. Fails with
    ``no_path`` when the standing pose is blocked, the base could not turn on the spot there (the search turns
    there next when the handle proves to be something else), or the map leaves no way.
    """

    def phases(self) -> Iterator[Phase]:
        robot = self.robot
        grid = _grid(self)
        goal = standing_pose_before(perceived_handle(self), self.param("distance"))
        footprint = _footprint(robot)
        turnable = goal is not None and grid.turn_clear(goal[:2], footprint)
        path = grid.path(robot.base_pose, goal, footprint) if goal is not None and turnable else None

        def plan():
            if goal is None:
                raise PhaseFailure(FailureReason.NO_PATH, "the handle's box does not say which way its panel faces")
            if not turnable:
                raise PhaseFailure(FailureReason.NO_PATH, f"the base could not turn at the standing pose "
                                                          f"({goal[0]:.2f}, {goal[1]:.2f}): something mapped is "
                                                          "within its corners' reach")
            if path is None:
                why = (f"the base would not fit at the standing pose ({goal[0]:.2f}, {goal[1]:.2f})"
                       if not grid.footprint_clear(goal, footprint) else "every way there is blocked")
                raise PhaseFailure(FailureReason.NO_PATH, f"no way keeps the base {FOOTPRINT_MARGIN:.2f} m clear of "
                                                          f"everything mapped: {why}")
            self.ctx.blackboard.set(PATH_KEY, [list(w) for w in path.waypoints])
            return None

        yield "plan", plan
        assert path is not None and goal is not None
        yield from _drive_along(robot, path, float(goal[2]), self.param("speed"))


@node("go_to_open_floor", category="navigation", writes=(PATH_KEY,), params=(
    Param("map", "any", "The occupancy grid update_map built.", f"{{{MAP_KEY}}}", value_type="room_map"),
    Param("least_move", "float", "The least distance to go: somewhere else to look from.", 0.5, unit="m",
          minimum=0.0, maximum=10.0),
    Param("speed", "float", "Top speed of the base.", 0.4, unit="m/s", minimum=0.05, maximum=1.0),
))
class GoToOpenFloor(MotionBehaviour):
    """Drive to the middle of the bare floor the map has seen (the seen floor farthest from everything mapped),
    keeping the heading: where to look from when looking round where the robot stands found nothing.

    Fails with ``no_path`` when the map has seen no such floor, or no way there.
    """

    def phases(self) -> Iterator[Phase]:
        robot = self.robot
        grid = _grid(self)
        footprint = _footprint(robot)
        pose = robot.base_pose
        spot = grid.open_floor(footprint, float(pose[2]), pose[:2], self.param("least_move"))
        path = grid.path(pose, (*spot, pose[2]), footprint) if spot is not None else None

        def plan():
            if spot is None:
                raise PhaseFailure(FailureReason.NO_PATH, f"the map has seen no bare floor "
                                                          f"{self.param('least_move'):.2f} m or more away")
            if path is None:
                raise PhaseFailure(FailureReason.NO_PATH, f"no way to the open floor at ({spot[0]:.2f}, {spot[1]:.2f})")
            self.ctx.blackboard.set(PATH_KEY, [list(w) for w in path.waypoints])
            return None

        yield "plan", plan
        assert path is not None
        yield from _drive_along(robot, path, float(pose[2]), self.param("speed"))
