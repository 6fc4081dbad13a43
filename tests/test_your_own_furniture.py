"""Furniture of your own: a fixture read from a URDF file, its opening joint and handle named for the referee
alone, opened by the shipped trees as it stands alone and in a kitchen.

``tests/furniture/chest.urdf`` was written for these tests: a carcass, one drawer on a prismatic joint
(``slide``), a round bar (``pull``) on the drawer, its root frame at the middle of its front, facing -x.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import handlebt

CHEST = Path(__file__).parent / "furniture" / "chest.urdf"


def _scene(tmp_path: Path, **changes: str) -> Path:
    fields = {"preset": "urdf", "file": str(CHEST), "joint": "slide", "handle_link": "pull", **changes}
    path = tmp_path / "chest.yaml"
    path.write_text("".join(f"{key}: {value}\n" for key, value in fields.items()))
    return path


def test_a_drawer_of_your_own_opens_with_the_shipped_tree_the_robot_told_nothing(tmp_path):
    report = handlebt.run("open_drawer", scene=str(_scene(tmp_path)), episodes=3, seed=100000)
    for episode in report.to_json()["episodes"]:
        assert episode["status"] == "SUCCESS", episode["failure"]
        assert episode["openings"] == {"slide": pytest.approx(episode["opened"])}  # the referee reads its joint
        assert episode["opened"] >= 0.25
        (attempt,) = episode["grasps"]
        assert attempt["outcome"] == "grasp+pull" and attempt["articulation"] == "slide"


def test_your_furniture_stands_in_a_kitchen_of_your_own(tmp_path):
    room = tmp_path / "room.yaml"
    room.write_text(f"""\
preset: kitchen
room_width: 4.4
room_depth: 4.0
fixtures:
  - {{kind: urdf, name: chest, file: {CHEST}, joint: slide, handle_link: pull, at: [0.0, 1.45], depth: 0.55}}
  - {{kind: fridge, name: fridge, at: [1.58, -0.2], facing: 180}}
""")
    report = handlebt.run("open_in_kitchen", scene=str(room), set={"target": "drawer"}, seed=11)
    (episode,) = report.to_json()["episodes"]
    assert episode["status"] == "SUCCESS", episode["failure"]
    assert episode["openings"]["chest/slide"] >= 0.25 and episode["openings"]["fridge/door"] < 0.1


@pytest.mark.parametrize("changes, where, message", [
    ({"joint": "slid"}, "3:8", "has no joint 'slid' (did you mean 'slide'?); its joints: slide, pull_mount"),
    ({"joint": "pull_mount"}, "3:8", "joint 'pull_mount' is fixed: the joint that opens it must be prismatic"),
    ({"handle_link": "drawr"}, "4:14", "has no link 'drawr' (did you mean 'drawer'?)"),
    ({"handle_link": "carcass"}, "4:14", "link 'carcass' does not move with joint 'slide'"),
    ({"file": "nowhere.urdf"}, "2:7", "no URDF file at nowhere.urdf"),
])
def test_a_file_that_does_not_say_what_opens_is_refused_where_it_is_named(tmp_path, changes, where, message):
    path = _scene(tmp_path, **changes)
    with pytest.raises(handlebt.InputError) as refused:
        handlebt.run("open_drawer", scene=str(path))
    assert f"{path}:{where}: " in str(refused.value) and message in str(refused.value)


def test_a_door_of_your_own_says_where_its_hinge_is(tmp_path):
    door = tmp_path / "door.urdf"
    door.write_text(CHEST.read_text().replace('type="prismatic"', 'type="revolute"')
                    .replace('<axis xyz="-1 0 0"/>', '<axis xyz="0 0 1"/>').replace('upper="0.35"', 'upper="1.8"'))
    from handlebt.sim.world import build_world

    world = build_world({"preset": "urdf", "file": str(door), "joint": "slide", "handle_link": "pull",
                         "randomize": False, "distance": 0.7}, 1)
    try:
        (art,) = world.articulations
        assert str(art.kind) == "door" and art.limit == pytest.approx(1.8)
        assert art.hinge_point_world == pytest.approx([0.7, 0.0, 0.95], abs=1e-6)  # the joint's origin, placed
        # the bar's extent in its own frame (PyBullet's bounding box: a few millimetres of contact margin on)
        assert art.handle_half == pytest.approx((0.006, 0.08, 0.006), abs=0.004)
    finally:
        world.close()
