"""A reviewer checks that the skills decide from what a robot senses, and that only the referee knows the truth."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from handlebt.executive.cli import main
from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.simulation import simulated_world
from handlebt.sim.scene_config import scene_from_dict
from handlebt.sim.sensors import IDEAL
from handlebt.sim.world import SimWorld, build_world

GRASP_ONCE = str(Path(__file__).resolve().parent.parent / "trees" / "grasp_and_pull.yaml")


def reachable_objects(root: object, depth: int = 4) -> list[object]:
    """Everything reachable from ``root`` through attributes, properties, containers (not code's internals)."""
    seen, found, frontier = set(), [], [root]
    for _ in range(depth):
        following = []
        for value in frontier:
            if id(value) in seen or (callable(value) and not hasattr(value, "__dict__")):
                continue
            seen.add(id(value))
            found.append(value)
            if isinstance(value, dict):
                following += list(value.values())
            elif isinstance(value, list | tuple | set):
                following += list(value)
            for name in dir(value):
                if name.startswith("__"):
                    continue
                try:
                    attribute = getattr(value, name)
                except Exception:
                    continue
                if not callable(attribute) or hasattr(attribute, "__dict__"):
                    following.append(attribute)
        frontier = following
    return found


def test_the_robot_the_skills_get_leads_nowhere_near_the_simulator():
    world = build_world({"preset": "drawer", "randomize": False}, 0)
    try:
        robot = world.robot_interface()
        reached = reachable_objects(robot)
        assert not any(isinstance(value, SimWorld) or type(value).__module__ in (
            "handlebt.sim.world", "handlebt.sim.scenes", "handlebt.sim.referee", "handlebt.sim.robot")
                       for value in reached)
        frame = robot.camera_frame()
        assert getattr(frame, "segmentation", None) is None  # the robot's camera sees colour and depth only
        assert robot.finger_positions().shape == (2,) and robot.wrist_wrench().shape == (6,)
    finally:
        world.close()


def test_the_fridge_opens_whichever_side_its_hinge_is_on_though_the_robot_is_never_told(write_tree):
    for side in ("left", "right"):
        path = write_tree(f"""
            scene: {{preset: fridge, randomize: false, hinge_side: {side}}}
            root:
              sequence: [{{detect_handle: {{}}}}, {{select_handle: {{}}}}, {{sample_grasp: {{margin: 0.0}}}},
                         {{approach: {{}}}}, {{grasp: {{}}}}, {{verify: {{check: grasp}}}}, {{pull: {{angle: 70}}}},
                         {{verify: {{check: opened, min_angle: 60}}}}]
        """, f"{side}.yaml")
        result = run_episode(load_tree(path), 0, simulated_world)
        assert result.status == "SUCCESS", (side, result.failure)
        assert np.degrees(result.report.opened) > 60  # the referee's truth agrees with the robot's measurement
        assert result.report.grasps[0].judged == result.report.grasps[0].outcome == "grasp+pull"


def test_a_seed_draws_the_hinge_side_when_the_tree_does_not_give_it():
    sides = {scene_from_dict({"preset": "fridge"}, seed).hinge_side for seed in range(20)}
    assert sides == {"left", "right"}
    assert scene_from_dict({"preset": "fridge", "hinge_side": "right"}, 3).hinge_side == "right"


def test_each_attempt_has_the_robots_verdict_beside_the_referees(capsys):
    assert main(["run", GRASP_ONCE, "--episodes", "4", "--seed", "7", "--json", "--no-record"]) in (0, 1)
    report = json.loads(capsys.readouterr().out)
    attempts = [g for e in report["episodes"] for g in e["grasps"]]
    assert attempts and all(g["judged"] in ("fail", "grasp", "grasp+pull") for g in attempts)
    assert report["agreement"] == pytest.approx(sum(g["judged"] == g["outcome"] for g in attempts) / len(attempts))


def test_the_robots_verdict_is_its_own_and_can_differ_from_the_referees(capsys):
    # on this fridge the robot's grasp check, by its finger encoders and efforts, passes, and it pulls; the referee,
    # from ground truth, finds no hold (a fail), and the pull slips in its first degrees: the robot, on its own
    # senses, tries again, and its second grasp opens the door
    code = main(["run", "open_fridge", "--seed", "100043", "--json", "--no-record"])
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    first = episode["grasps"][0]
    assert (first["judged"], first["outcome"]) == ("grasp", "fail")
    assert episode["events"][0].startswith("pull: slipped")
    last = episode["grasps"][-1]  # it acted on its own verdict: it tried again, and opened the door
    assert len(episode["grasps"]) == 2 and code == 0 and last["judged"] == last["outcome"] == "grasp+pull"


class Truth(Observer):
    """What the simulator knows (the true base) beside what the robot believes (its odometry)."""

    def __init__(self):
        self.drift = 0.0

    def tick(self, info: TickInfo) -> None:
        believed = info.ctx.robot.base_pose
        self.drift = max(self.drift, float(np.hypot(*(believed[:2] - info.world.robot.base_pose[:2]))))


def test_odometry_drifts_with_the_distance_driven_and_the_robot_still_drives_where_it_believes(write_tree):
    def drive(sensors: str) -> Path:
        return write_tree(f"""
            scene: {{preset: drawer, randomize: false}}
            sensors: {{profile: {sensors}}}
            root: {{sequence: [{{move_base: {{forward: -0.5}}}}, {{move_base: {{left: 0.5}}}}]}}
        """)

    exact, noisy, real = Truth(), Truth(), Truth()
    assert run_episode(load_tree(drive("ideal")), 0, simulated_world, observers=(exact,)).status == "SUCCESS"
    assert run_episode(load_tree(drive("ideal")), 0, simulated_world, observers=(noisy,),
                       faults={"odometry_noise": 0.05}).status == "SUCCESS"
    assert run_episode(load_tree(drive("realistic")), 0, simulated_world, observers=(real,)).status == "SUCCESS"
    assert exact.drift == 0.0
    assert 0.001 < noisy.drift < 0.2
    assert 0.001 < real.drift < 0.1  # a real base's few per cent over a metre driven


def test_sensor_faults_reach_the_senses_and_nothing_else():
    world = build_world({"preset": "drawer", "randomize": False}, 0, sensors=IDEAL)  # the fault's noise alone
    try:
        robot = world.robot_interface()
        clean_camera = robot.camera_frame().camera_to_world
        world.inject_faults({"ft_noise": 2.0, "camera_pose_error": 0.01}, np.random.default_rng(1))
        robot = world.robot_interface()
        assert np.array_equal(robot.wrist_wrench(), robot.wrist_wrench())  # one reading a control step, to all
        errors = []
        for _ in range(50):
            errors.append(robot.wrist_wrench() - world.wrist_load)  # the reading less the truth
            world.step()
        errors = np.array(errors)
        assert errors[:, :3].std(axis=0).mean() == pytest.approx(2.0, rel=0.4)
        assert np.abs(errors.mean(axis=0)[:3]).max() < 1.5
        shifted = robot.camera_frame().camera_to_world
        assert 0.001 < np.linalg.norm(shifted[:3, 3] - clean_camera[:3, 3]) < 0.08
    finally:
        world.close()


def test_a_hands_path_tells_a_slide_from_a_swing():
    from handlebt.models.articulation import fit_path

    s = np.linspace(0.0, 0.3, 40)
    line = np.column_stack([0.6 - s, 0.1 + 0.02 * s, np.full_like(s, 0.9)])
    fitted = fit_path(line)
    assert fitted.model.kind == "drawer" and fitted.line_residual < 1e-6
    assert fitted.model.axis[:2] @ np.array([-1.0, 0.02]) / np.hypot(1, 0.02) > 0.999
    angle = np.linspace(0.0, np.radians(70), 40)  # a hand 0.5 m from a hinge at (1, 0.3), swinging open
    arc = np.column_stack([1.0 - 0.5 * np.cos(angle), 0.3 - 0.5 * np.sin(angle), np.full_like(angle, 0.9)])
    fitted = fit_path(arc)
    assert fitted.model.kind == "door"
    assert np.linalg.norm(fitted.model.hinge_point[:2] - [1.0, 0.3]) < 1e-6
    assert fitted.model.radius == pytest.approx(0.5)
    assert fit_path(line[:3]) is None  # too little motion to say
