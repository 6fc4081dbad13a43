"""Lever doors and knob cabinets: a latch that physics holds until the lever is pressed, a knob grasp
the robot checks as a sphere's, and trees that open them from what the robot sees."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from handlebt.behaviours.handles import lever_frame, lever_shaft
from handlebt.behaviours.sensing import grip
from handlebt.executive.cli.main import main
from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.simulation import simulated_world
from handlebt.models.articulation import ArticulationModel
from handlebt.models.geometry import OrientedBox
from handlebt.models.handle import json_form
from handlebt.sim.bullet import p
from handlebt.sim.world import build_world


def _pull_door_with_lever_at(seed: int, lever_degrees: float) -> float:
    """Hold the lever at an angle (a strong servo, standing in for a hand), pull the door's handle toward the
    robot with 30 N for a second, and return how far the door opened (degrees, ground truth)."""
    world = build_world({"preset": "lever_door"}, seed)
    try:
        art = world.target
        p.setJointMotorControl2(art.body, art.latch.lever_joint, p.POSITION_CONTROL,
                                targetPosition=np.radians(lever_degrees), force=50, physicsClientId=world.client)
        for _ in range(60):
            world.step()
        for _ in range(60):
            p.applyExternalForce(art.body, art.handle_link, [-30, 0, 0], world.handle_box(art).centre.tolist(),
                                 p.WORLD_FRAME, physicsClientId=world.client)
            world.step()
        return float(np.degrees(world.opening()))
    finally:
        world.close()


@pytest.mark.parametrize("seed", [1, 2])
def test_the_latch_holds_the_door_until_the_lever_is_pressed_past_its_angle(seed):
    latch = build_world({"preset": "lever_door"}, seed)
    release = np.degrees(latch.target.latch.release_angle)
    latch.close()
    assert _pull_door_with_lever_at(seed, 0.0) < 1.0  # pulled hard with the lever up: the bolt holds
    assert _pull_door_with_lever_at(seed, release - 6.0) < 1.0  # not pressed far enough
    assert _pull_door_with_lever_at(seed, release + 3.0) > 10.0  # past the latch: the door swings


def test_the_lever_springs_back_when_let_go():
    world = build_world({"preset": "lever_door"}, 3)
    try:
        art = world.target
        p.resetJointState(art.body, art.latch.lever_joint, np.radians(40), physicsClientId=world.client)
        for _ in range(60):
            world.step()
        angle = p.getJointState(art.body, art.latch.lever_joint, physicsClientId=world.client)[0]
        assert np.degrees(angle) < 2.0
    finally:
        world.close()


class FingersAt:
    """A robot's fingers as its joint encoders report them (m from the hand's centre)."""

    finger_open = 0.04

    def __init__(self, left: float, right: float):
        self.left, self.right = left, right

    def finger_positions(self):
        return np.array([self.left, self.right])

    def finger_gap(self):
        return self.left + self.right

    def finger_efforts(self):
        return np.array([40.0, 40.0])


def test_one_finger_past_a_knobs_curve_is_a_hook_not_a_grasp():
    hooked = FingersAt(0.0, 0.029)  # one finger closed to its limit under the sphere, the other on its side
    assert grip(hooked, 0.035).holding  # a bar held off-centre against the closed finger looks like this
    knob = grip(hooked, 0.035, round_knob=True)
    assert not knob.holding and "hooks" in knob.why
    assert grip(FingersAt(0.015, 0.016), 0.035, round_knob=True).holding  # both fingers stopped on the sphere


def test_a_levers_shaft_is_at_the_end_away_from_the_tip_and_turning_it_takes_the_tip_down():
    rotation = np.column_stack([[-1.0, 0, 0], [0, 1.0, 0], [0, 0, -1.0]])  # out of the door, y to the tip
    box = OrientedBox(np.array([0.7, 0.0, 0.95]), rotation, np.array([0.009, 0.06, 0.008]))
    pivot, axis = lever_shaft(box)
    inner_end, tip = box.centre - 0.06 * rotation[:, 1], box.centre + 0.06 * rotation[:, 1]
    assert np.allclose(pivot[[0, 2]], [0.7, 0.95])  # on the lever's line, ...
    assert 0.005 < (pivot - inner_end) @ rotation[:, 1] < 0.02  # a centimetre or so in from its grip's inner end
    assert np.cross(axis, tip - pivot)[2] < 0


class SeenLever(Observer):
    """The lever as detect_handle saw it, beside the truth (the test reads both)."""

    def __init__(self):
        self.seen, self.pivot = None, None

    def tick(self, info: TickInfo) -> None:
        handle = info.ctx.blackboard.get("handle", None)
        if handle is not None and self.seen is None:
            self.seen = json_form(handle)
            art = info.world.target
            state = p.getLinkState(art.body, art.handle_link, physicsClientId=info.world.client)
            self.pivot = np.array(state[4])  # the lever link's frame is on its shaft


def test_the_robot_finds_a_levers_shaft_from_what_it_sees(write_tree):
    """Which end of the lever its shaft is at, from the door's hinge the robot estimates from one look: right in
    most scenes (seen from 30 degrees aside, a door's far edge may mislead it; a tree then looks again)."""
    path = write_tree("""
        scene: {preset: lever_door}
        root:
          sequence: [{detect_handle: {}}, {select_handle: {policy: nearest}}]
    """)
    found = []
    for seed in range(100000, 100006):
        watch = SeenLever()
        result = run_episode(load_tree(path), seed, simulated_world, observers=(watch,))
        assert result.status == "SUCCESS", result.failure
        box = lever_frame(OrientedBox.from_dict(watch.seen["box"]), ArticulationModel.from_json(watch.seen["opens"]))
        pivot, _ = lever_shaft(box)
        found.append(float(np.linalg.norm(pivot - watch.pivot)) < 0.015)
    assert sum(found) >= 5, found


@pytest.mark.slow
@pytest.mark.parametrize(("tree", "scene"), [("open_lever_door", "lever_door"), ("open_knob_cabinet", "knob_cabinet"),
                                             ("open_any", "lever_door"), ("open_any", "knob_cabinet")])
def test_a_tree_opens_a_lever_door_and_a_knob_cabinet_from_the_command_line(capsys, tree, scene):
    code = main(["run", tree, "--scene", scene, "--episodes", "3", "--seed", "200000", "--json", "--no-record"])
    report = json.loads(capsys.readouterr().out)
    opened = [e for e in report["episodes"] if e["status"] == "SUCCESS"]
    assert code in (0, 1) and len(opened) >= 2
    wanted = "lever" if scene == "lever_door" else "knob"
    for episode in opened:
        assert np.degrees(episode["opened"]) >= 60  # the referee's truth
        assert episode["grasps"][-1]["handle_class"] == wanted  # opened by the skill its class needs


def test_a_tree_moved_to_another_scene_keeps_only_what_that_scene_declares():
    from handlebt.executive.simulation import moved_scene

    cabinet = {"preset": "cabinet", "drawers": 3, "decoys": 2, "handle_friction": 0.5, "start_dx": 0.05}
    assert moved_scene(cabinet, "lever_door") == {"preset": "lever_door", "handle_friction": 0.5, "start_dx": 0.05}


def test_a_scene_parameter_set_on_the_command_line_is_checked_and_reaches_the_scene(capsys):
    assert main(["run", "smoke", "--scene-set", "distance=0.6", "--json", "--no-record"]) == 0
    assert json.loads(capsys.readouterr().out)["episodes"][0]["scene"]["distance"] == 0.6
    assert main(["run", "open_lever_door", "--scene-set", "swing=sideways", "--no-record"]) == 2
    assert "--scene-set swing: swing is 'sideways'; expected one of 'pull', 'push'" in capsys.readouterr().err
    assert main(["run", "open_drawer", "--scene-set", "swing=push", "--no-record"]) == 2
    assert "--scene-set swing: unknown drawer scene parameter 'swing'" in capsys.readouterr().err
    assert main(["run", "open_drawer", "--scene-set", "preset=fridge", "--no-record"]) == 2
    assert "the preset is chosen with --scene PRESET" in capsys.readouterr().err


def test_a_door_that_opens_the_other_way_stops_the_pull_and_is_pushed(write_tree):
    """On a light door seen from in front (the heavy, wide, oblique ones are the trees table's to measure)."""
    path = write_tree("""
        scene: {preset: lever_door, swing: push, door_width: 0.55, door_mass: 4.0, distance: 0.72, start_yaw: 5.0}
        root:
          sequence:
            - detect_handle: {detector: oracle}
            - select_handle: {}
            - sample_grasp: {margin: 0.0}
            - approach: {}
            - grasp: {}
            - verify: {check: grasp}
            - include: SUBTREE
    """.replace("SUBTREE", str(Path(__file__).parents[1] / "trees" / "subtrees" / "press_and_pull.yaml")))
    result = run_episode(load_tree(path), 1002, simulated_world)
    assert any("pull: timeout: the handle resists" in event for event in result.events)  # felt, not slipped
    assert np.degrees(result.report.opened) > 5  # then pushed away: the referee's truth


@pytest.mark.slow
def test_bench_perception_scores_each_scene_from_one_look(capsys):
    assert main(["bench", "perception", "--episodes", "2", "--split", "validation", "--json"]) == 0
    rows = {row["preset"]: row for row in json.loads(capsys.readouterr().out)["rows"]}
    assert set(rows) == {"drawer", "fridge", "cabinet", "knob_cabinet", "lever_door"}
    assert rows["cabinet"]["handles"] == 2 * 3 and rows["knob_cabinet"]["handles"] == 2
    for row in rows.values():
        assert 0 <= row["right_class"] <= row["found"] <= row["handles"]
        assert sum(row["called"].values()) == row["found"]
    # within the camera calibration's few millimetres (the ideal senses place a knob to a tenth of one)
    assert rows["knob_cabinet"]["found"] == 2 and rows["knob_cabinet"]["center_error_mm_median"] < 10.0


def test_a_lever_the_robot_judged_to_be_on_a_drawer_is_not_pressed_and_fails_no_hinge(write_tree, capsys):
    # perception put this lever on a drawer: there is no hinge to tell the lever's shaft from its tip
    lever = {"class": "lever", "score": 0.9, "detector": "cnn", "box2d": [10, 20, 30, 40], "pixels": 400,
             "box": {"centre": [0.8, 0.0, 1.0], "rotation": np.eye(3).tolist(), "half_extents": [0.01, 0.06, 0.01]},
             "distance": 0.8, "opens": {"kind": "drawer", "evidence": "panel", "axis": [-1.0, 0.0, 0.0]}, "index": 0}
    tree = write_tree(f"""
        scene: {{preset: lever_door}}
        root:
          press_lever: {{handle: {json.dumps(lever)}}}
    """)
    assert main(["run", str(tree), "--seed", "100000", "--json", "--no-record"]) == 1
    failure = json.loads(capsys.readouterr().out)["episodes"][0]["failure"]
    assert failure["reason"] == "no_hinge" and "not on a door the robot estimated" in failure["message"]
