"""A kitchen: a room of fixtures the robot must search, map and cross before it opens anything.

These tests read as what a user does: builds the kitchen preset, composes their own room in YAML, makes mistakes
in it, and runs the kitchen trees; and what the robot does: maps the floor from depth and finds a way round it.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import handlebt
from handlebt.models.occupancy import OccupancyGrid
from handlebt.sim.kitchen import layout
from handlebt.sim.scene_config import scene_from_dict
from handlebt.sim.world import build_world

ROOM = """\
name: my-kitchen
scene:
  preset: kitchen
  room_width: 4.0
  room_depth: 3.6
  fixtures:
    - {kind: fridge, name: fridge, at: [1.38, -0.2], facing: 180, hinge_side: right, door_width: 0.6}
    - {kind: drawer, name: chest, at: [-0.3, 1.28]}
    - {kind: lever_door, name: pantry, at: [-1.38, -0.2], facing: 0}
root:
  wait: {duration: 0.1}
"""


def _inside(world, point, margin=0.0):
    half_w, half_d = world.config.room_width / 2, world.config.room_depth / 2
    return abs(point[0]) <= half_w - margin and abs(point[1]) <= half_d - margin


def test_the_kitchen_preset_puts_its_fixtures_against_the_walls_and_the_robot_on_free_floor():
    starts = set()
    for seed in (100000, 100001, 100002):
        world = build_world({"preset": "kitchen"}, seed)
        try:
            names = sorted(art.name for art in world.articulations)
            assert names == ["counter/drawer0", "counter/drawer1", "cupboard/door", "fridge/door", "pantry/door"]
            for art in world.articulations:  # every handle in the room, within the reach envelope's heights
                centre = world.handle_box(art).centre
                assert _inside(world, centre) and 0.7 < centre[2] < 1.25, (art.name, centre)
            fixtures, start = layout(world.config, seed)
            for fixture in fixtures:  # the robot starts clear of every fixture (its base's centre 0.5 m or more)
                lo, hi = fixture.footprint()
                assert np.linalg.norm(np.clip(start[:2], lo, hi) - start[:2]) > 0.5, fixture.name
            assert np.allclose(world.robot.base_pose, start)
            assert world.referee.collisions == {"base": 0, "arm": 0}
            starts.add(tuple(np.round(start, 3)))
        finally:
            world.close()
    assert len(starts) == 3  # each seed draws its own room and start
    again = build_world({"preset": "kitchen"}, 100001)
    try:
        assert tuple(np.round(again.robot.base_pose, 3)) in starts  # the same seed, the same kitchen
    finally:
        again.close()


def test_a_user_composes_their_own_room_from_fixtures_in_yaml(tmp_path):
    path = tmp_path / "room.yaml"
    path.write_text(ROOM)
    tree = handlebt.load_tree(path)
    config = scene_from_dict(tree.scene, 7)
    world = build_world(tree.scene, 7)
    try:
        boxes = {art.name: world.handle_box(art).centre for art in world.articulations}
        assert sorted(boxes) == ["chest/drawer", "fridge/door", "pantry/door"]
        fridge = config.fixtures[0]
        assert fridge["door_width"] == 0.6  # a field written is kept
        # the fridge faces -x from the right wall, its handle near the free edge: on the robot's left of the
        # door's middle as it faces a right-hinged door (facing +x, its left is +y)
        assert boxes["fridge/door"][0] == pytest.approx(1.38 - 0.05, abs=0.04)
        assert boxes["fridge/door"][1] > -0.2
        assert boxes["chest/drawer"][1] == pytest.approx(1.28 - 0.05, abs=0.04)  # out from the back wall (default)
        assert boxes["pantry/door"][0] == pytest.approx(-1.38 + 0.05, abs=0.04)  # facing +x, from the left wall
        assert _inside(world, world.robot.base_pose, margin=0.5)
    finally:
        world.close()


def test_mistakes_in_a_room_are_reported_where_they_are_written(tmp_path):
    path = tmp_path / "room.yaml"
    text = (ROOM.replace("door_width: 0.6", "door_widht: 0.6").replace("kind: drawer", "kind: sink")
            .replace("at: [-1.38, -0.2]", "at: [-1.4]"))
    path.write_text(text)
    lines = text.splitlines()

    def at(line: int, written: str) -> str:
        return f"{path}:{line}:{lines[line - 1].index(written) + 1}"

    result = subprocess.run([sys.executable, "-m", "handlebt", "validate", str(path)], capture_output=True,
                            text=True)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"{at(7, 'door_widht')}: unknown field 'door_widht' for a fridge fixture (did you mean 'door_width'?)" \
        in result.stderr
    assert f"{at(8, 'sink')}: fixture 2 has kind 'sink'; expected one of drawer, fridge, cabinet" in result.stderr
    assert f"{at(9, '[-1.4]')}: `at` must be [x, y]: two numbers, in metres" in result.stderr


def _wall(grid: OccupancyGrid, x: float, y_from: float, y_to: float) -> None:
    ys = np.arange(y_from, y_to, 0.01)
    grid.add_points(np.column_stack([np.full_like(ys, x), ys, np.full_like(ys, 0.5)]))


def test_the_map_finds_a_way_round_what_the_robot_saw_and_none_through_it():
    grid = OccupancyGrid(half_extent=4.0)
    _wall(grid, 1.0, -4.0, 1.0)  # a wall across the way, open above y = 1
    footprint = (0.35, 0.33)
    path = grid.path((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), footprint)
    assert path is not None
    assert max(y for _, y in path.waypoints) > 1.0 + footprint[1]  # round the wall's end, not through it
    assert path.length > 2.0 * np.hypot(1.0, 1.3)
    assert grid.path((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), footprint) == path  # the same map, the same way
    _wall(grid, 1.0, 1.0, 4.0)  # now closed
    assert grid.path((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), footprint) is None
    assert not grid.footprint_clear((1.2, 0.0, 0.0), footprint)  # the base would not fit against the wall
    assert grid.footprint_clear((2.0, 0.0, 0.0), footprint)


@pytest.mark.parametrize("target, opened", [("fridge", "fridge/door"), ("drawer", "counter/drawer")])
def test_the_robot_finds_what_it_is_asked_to_open_from_where_it_starts_and_opens_it(target, opened):
    # validation seeds (never test seeds); the robot is told only the kind of thing, never where it is
    report = handlebt.run("open_in_kitchen", seed=100002, set={"target": target})
    (episode,) = report.to_json()["episodes"]
    assert episode["status"] == "SUCCESS", episode["failure"]
    openings = {name: value for name, value in episode["openings"].items() if name.startswith(opened)}
    enough = np.radians(60.0) if target == "fridge" else 0.20
    assert max(openings.values()) >= enough  # the referee's verdict, from the true joint
    assert episode["time"]["navigation"] > 1.0 and episode["time"]["articulation"] > 1.0  # it drove, then opened
    assert set(episode["collisions"]) == {"base", "arm"}


def test_a_kitchen_run_records_the_room_the_robots_map_and_its_way(tmp_path):
    from tests.test_recording import rows_by_entity

    path = tmp_path / "kitchen.rrd"
    report = handlebt.run("open_in_kitchen", seed=100002, set={"target": "drawer"}, record=path)
    assert report.episodes[0].status == "SUCCESS"
    rows, _ = rows_by_entity(path)
    for fixture in ("room", "counter", "cupboard", "fridge", "pantry"):  # the whole room is drawn
        assert any(name.startswith(f"/world/{fixture}/") for name in rows), fixture
    assert rows["/world/robot_map"] >= 2  # the map as it grew, look by look
    assert rows["/world/robot_path"] >= 1  # the way the base drove


@pytest.mark.parametrize("fixtures, message", [
    ("[]", "`fixtures` must be a list of one or more fixtures"),
    ("[{kind: fridge, at: [9.0, 1.0]}]", "fixture 1 (fridge) stands outside the room at [9, 1]: the room is 4 m wide"),
    ("[{kind: lever_door, at: [0, 1], swing: push}]", "a kitchen's lever door is a cupboard's (swing: pull)"),
    ("[{kind: drawer, at: [0, 1], name: a}, {kind: drawer, at: [1, 1], name: a}]", "two fixtures are named 'a'"),
    ("[{kind: fridge, at: [0, 1], facing: north}]", "`facing` must be a number of degrees"),
    ("[{kind: fridge, at: [1.0, 1.5]}]", "fixture 1 (fridge) at [1, 1.5] facing -90° reaches into a wall: its back "
                                         "stands 0.62 m behind its front"),
])
def test_a_room_that_cannot_be_built_is_refused_before_anything_runs(tmp_path, fixtures, message):
    path = tmp_path / "room.yaml"
    path.write_text(f"scene:\n  preset: kitchen\n  room_width: 4.0\n  room_depth: 3.6\n  fixtures: {fixtures}\n"
                    "root: {wait: {duration: 0.1}}\n")
    with pytest.raises(handlebt.InputError) as refused:
        handlebt.load_tree(path)
    assert message in str(refused.value) and f"{path}:5:" in str(refused.value)


def test_the_shipped_trees_run_in_a_kitchen_described_in_a_file_of_its_own(tmp_path):
    room = tmp_path / "room.yaml"
    room.write_text(ROOM.split("scene:\n", 1)[1].split("root:")[0].replace("\n  ", "\n").strip() + "\n")
    report = handlebt.run("open_in_kitchen", scene=str(room), seed=100003, set={"target": "door"})
    (episode,) = report.to_json()["episodes"]
    assert sorted(episode["openings"]) == ["chest/drawer", "fridge/door", "pantry/door"]  # the file's room
    assert episode["scene"]["room_width"] == 4.0
    bad = tmp_path / "bad.yaml"
    bad.write_text("preset: kitchen\nfixtures: [{kind: fridge, at: [9, 0]}]\n")
    with pytest.raises(handlebt.InputError, match=r"bad.yaml:2:\d+: fixture 1 \(fridge\) stands outside the room"):
        handlebt.run("open_in_kitchen", scene=str(bad))


def test_a_robot_turning_round_on_the_spot_finishes_every_turn_past_half_a_circle(write_tree):
    # odometry reads yaw within ±180°; a turn whose goal lies past it once never counted as done
    path = write_tree("""
        scene: {preset: kitchen, start_x: 0.0, start_y: 0.0, start_yaw: 150.0, floor_clutter: 0}
        root:
          repeat:
            times: 4
            child: {move_base: {turn: 45.0}}
        """)
    report = handlebt.run(path, seed=100000)
    assert report.episodes[0].status == "SUCCESS", report.episodes[0].failure
    assert report.episodes[0].sim_time < 4 * 5.0  # each turn done, none run out to its timeout


def test_the_referee_counts_the_base_driving_into_a_wall(write_tree):
    path = write_tree("""
        scene: {preset: kitchen, start_x: 0.0, start_y: -1.0, start_yaw: -90.0, floor_clutter: 0}
        root: {move_base: {forward: 2.5}}
        """)
    (episode,) = handlebt.run(path, seed=100000).to_json()["episodes"]
    assert episode["status"] == "FAILURE" and episode["failure"]["reason"] == "timeout"  # held up by the wall
    assert episode["collisions"]["base"] >= 1 and episode["collisions"]["arm"] == 0
