"""A user runs the robot in the default, realistic world: its senses err as a real robot's do, its doors and
drawers resist as a kitchen's do, and the ideal world is one option away, as an ablation."""

from __future__ import annotations

import json

import numpy as np
import pytest

import handlebt
from handlebt.behaviours.sensing import WristSaturated, wrist_reading
from handlebt.executive.cli import main
from handlebt.sim.bullet import p
from handlebt.sim.sensors import IDEAL, REALISTIC, SensorState, sensor_model
from handlebt.sim.world import build_world


def test_the_sensor_model_is_declared_once_and_listed_validated_and_in_the_schema(capsys, write_tree):
    assert main(["fields", "sensors", "--json"]) == 0
    fields = json.loads(capsys.readouterr().out)["sensors:"]
    assert {"profile", "depth_noise", "depth_near", "ft_bias", "base_scale_error", "camera_tilt"} <= {
        f["name"] for f in fields}
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert set(schema["properties"]["sensors"]["properties"]) == {f["name"] for f in fields}
    path = write_tree("""
        sensors: {profile: perfect, depth_nose: 2}
        root: {detect_handle: {}}
    """)
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:1:20: sensor parameter " in err and "'realistic', 'ideal'" in err
    assert f"{path}:1:29: unknown sensor parameter 'depth_nose'" in err and "did you mean 'depth_noise'" in err


def test_the_realistic_world_is_the_default_and_the_ideal_one_an_option():
    tree = handlebt.load_tree("open_drawer")
    assert tree.sensors == {}  # the world's default: realistic
    realistic = handlebt.run(tree, seed=3)
    ideal = handlebt.run(tree, seed=3, sensors="ideal")
    # the senses differ, so does what the robot did: where it grasped, how far it measured the drawer out
    real, exact = realistic.episodes[0].report, ideal.episodes[0].report
    assert (real.grasps[0].position, real.grasps[0].opened) != (exact.grasps[0].position, exact.grasps[0].opened)
    assert handlebt.run(tree, seed=3).to_json()["episodes"][0]["ticks"] == realistic.episodes[0].ticks  # the same
    with pytest.raises(handlebt.InputError, match="sensors profile"):
        handlebt.run(tree, sensors="perfect")


def test_a_real_depth_camera_has_noise_steps_and_holes_and_the_ideal_one_none():
    world = build_world({"preset": "drawer", "randomize": False}, 0)
    try:
        frame = world.camera_frame()
        exact = SensorState(IDEAL, 0).depth(frame.depth, float(frame.intrinsics[1, 1]), frame.far)
        assert np.array_equal(exact, frame.depth)
        real = SensorState(REALISTIC, 0).depth(frame.depth, float(frame.intrinsics[1, 1]), frame.far)
        again = SensorState(REALISTIC, 0).depth(frame.depth, float(frame.intrinsics[1, 1]), frame.far)
        assert np.array_equal(real, again)  # the same seed, the same frame
        seen, read = frame.depth < frame.far * 0.99, real < frame.far * 0.99
        assert read.sum() < 0.97 * seen.sum()  # shadows beside edges, grazing floors: no reading there
        both = seen & read & (np.abs(real - frame.depth) < 0.05)
        error = np.abs(real - frame.depth)[both]
        assert 0.0005 < float(np.median(error)) < 0.005  # a millimetre or two at a metre, as Nguyen et al. measured
        near = sensor_model({"depth_near": 2.0})  # a camera that reads nothing nearer than 2 m
        read_near = (SensorState(near, 0).depth(frame.depth, float(frame.intrinsics[1, 1]), frame.far)
                     < frame.far * 0.99)[frame.depth < 1.9]
        assert read_near.mean() < 0.01  # only where an edge's jitter lends a pixel a farther neighbour's depth
    finally:
        world.close()


def test_the_wrist_sensor_has_an_offset_that_wanders_so_skills_tare_it():
    unloaded = np.zeros(6)
    wrist = SensorState(REALISTIC, 0)
    first = wrist.wrench(unloaded, 0.0)
    assert np.linalg.norm(first[:3]) > 0.2  # an offset of newtons with nothing on the hand
    for _ in range(600):  # read at every control step for ten seconds
        later = wrist.wrench(unloaded, 1 / 60)
    assert 0.02 < np.linalg.norm(later[:3] - first[:3]) < 1.5  # ~0.05 N/√s: a tare holds for a pull, not all day
    assert not SensorState(IDEAL, 0).wrench(unloaded, 1.0).any()


def test_the_wrist_sensor_reads_no_more_than_its_rated_range_and_the_skills_know_it():
    world = build_world({"preset": "drawer", "randomize": False}, 0)
    try:
        robot = world.robot_interface()
        assert robot.wrist_range == (580.0, 20.0)  # a Mini45 calibrated SI-580-20
        world.wrist_load = np.array([900.0, -30.0, 0.0, 0.0, 35.0, 1.0])  # more than it can read, on two axes
        world.steps += 1  # a new control step: a new reading
        reading = robot.wrist_wrench()
        assert reading[0] == 580.0 and reading[4] == 20.0 and abs(reading[1] + 30.0) < 5.0
        with pytest.raises(WristSaturated, match="end of its range"):
            wrist_reading(robot)
        assert world.driver_faults.injected == {}  # the sensor's own range, not an injected fault
    finally:
        world.close()
    ideal = build_world({"preset": "drawer", "randomize": False}, 0, sensors=IDEAL)
    try:
        assert ideal.robot_interface().wrist_range == (np.inf, np.inf)
    finally:
        ideal.close()


def test_the_referee_scores_where_the_robot_truly_reached_whatever_its_odometry_believes():
    report = handlebt.run("open_drawer", episodes=2, seed=11, odometry_noise=0.05)
    for episode in report.episodes:
        if episode.succeeded:
            assert episode.report.grasps[-1].outcome == "grasp+pull"
    assert report.agreement is None or report.agreement >= 0.5


def _camera_error_left(sensors: dict) -> tuple[float, float]:
    """How far (mm, deg) the camera pose a robot believes, at the start of an episode, lies from the truth
    (ground truth: the world's own render pose)."""
    world = build_world({"preset": "drawer"}, 5, sensors=sensor_model(sensors))
    try:
        believed = world.robot_interface().camera_frame().camera_to_world
        error = np.linalg.inv(world.camera_frame().camera_to_world) @ believed
        turn = np.degrees(np.arccos(np.clip((np.trace(error[:3, :3]) - 1) / 2, -1.0, 1.0)))
        return float(np.linalg.norm(error[:3, 3]) * 1000), float(turn)
    finally:
        world.close()


@pytest.mark.parametrize("robot", [0, 7])
def test_a_robot_calibrates_its_camera_against_its_own_arm_before_it_works(robot):
    # each robot of a fleet is built with its own camera calibration error (mm, tenths of a degree); before its
    # first episode it looks at its arm in six postures and fits its camera's pose to where its model puts the arm
    uncalibrated = _camera_error_left({"robot": robot, "self_calibration": False})
    calibrated = _camera_error_left({"robot": robot})
    assert uncalibrated[0] > 1.0 or uncalibrated[1] > 0.1  # robot 0: 3.7 mm, 0.16 deg; robot 7 its own
    assert calibrated[0] < 0.5 and calibrated[1] < 0.05  # what the depth's and the joints' noise leave


def test_a_robot_calibrates_once_for_every_sensor_model_that_differs_only_in_senses_the_calibration_does_not_use():
    from dataclasses import fields

    from handlebt.sim.self_calibration import _calibration_key
    from handlebt.sim.sensors import SENSES, SensorModel

    # every parameter says which sense it is of; the calibration uses the depth, the joints and the camera's own
    assert {f.metadata["sense"] for f in fields(SensorModel) if f.name not in ("profile", "robot")} == set(SENSES)
    base = sensor_model(None)
    for others in ({"ft_noise": 3.0}, {"odometry_drift": 0.1}, {"colour_noise": 9.0}, {"ft_range": 200.0}):
        assert _calibration_key(sensor_model(others)) == _calibration_key(base), others
    for used in ({"depth_noise": 2.0}, {"joint_noise": 1e-3}, {"camera_tilt": 1.0}, {"robot": 3}):
        assert _calibration_key(sensor_model(used)) != _calibration_key(base), used


def test_a_camera_calibration_needs_the_arm_in_view():
    from handlebt.models.camera_calibration import SelfView, fit_camera_correction

    empty = np.full((240, 320), np.inf)
    intrinsics = np.array([[216.0, 0, 160], [0, 216.0, 119], [0, 0, 1]])
    nothing = SelfView(empty, empty, np.zeros((240, 320), bool), intrinsics)
    with pytest.raises(ValueError, match="arm in view"):
        fit_camera_correction([nothing])


def _held_shut(preset: str, block: dict, pull: float, seconds: float = 1.0) -> float:
    """How far a force of ``pull`` newtons at the handle (toward the robot) opens the shut door or drawer."""
    world = build_world({"preset": preset, "randomize": False, **block}, 0)
    try:
        art = world.target
        for _ in range(int(seconds / world.control_dt)):
            centre = world.handle_box(art).centre
            for _sub in range(4):
                for mechanism in world.scene.mechanisms:
                    mechanism.apply(world.client)
                p.applyExternalForce(art.body, art.handle_link, [-pull, 0, 0], centre.tolist(), p.WORLD_FRAME,
                                     physicsClientId=world.client)
                p.stepSimulation(physicsClientId=world.client)
        return world.opening(art)
    finally:
        world.close()


def test_a_fridge_gasket_holds_the_door_until_pulled_past_its_break_away_force():
    gasket = {"gasket_force": 30.0}
    assert np.degrees(_held_shut("fridge", gasket, 20.0)) < 1.0  # under the gasket's 30 N: it stays shut
    assert np.degrees(_held_shut("fridge", gasket, 45.0)) > 10.0  # past it: it gives way, and swings


def test_a_soft_close_drawer_draws_itself_in_from_ajar():
    world = build_world({"preset": "drawer", "randomize": False, "soft_close": 10.0, "soft_close_range": 0.04,
                         "joint_friction": 3.0}, 0)
    try:
        p.resetJointState(world.target.body, world.target.joint, 0.015, physicsClientId=world.client)
        for _ in range(120):
            world.step()
        assert world.opening() < 0.005
        p.resetJointState(world.target.body, world.target.joint, 0.10, physicsClientId=world.client)
        for _ in range(120):
            world.step()
        assert world.opening() == pytest.approx(0.10, abs=0.002)  # beyond its range it stays where it is
    finally:
        world.close()


def test_a_self_closing_door_swings_shut_and_a_free_one_stays_open():
    for closer, shut in ((2.0, True), (0.0, False)):
        world = build_world({"preset": "lever_door", "randomize": False, "closer_torque": closer}, 0)
        try:
            p.resetJointState(world.target.body, world.target.joint, 0.6, physicsClientId=world.client)
            for _ in range(300):
                world.step()
            assert (world.opening() < 0.05) is shut
        finally:
            world.close()


@pytest.mark.parametrize("height", [0.45, 0.7])
def test_a_handle_outside_the_reach_envelope_fails_as_unreachable(height):
    """Seeds draw handle heights within ``REACH_HEIGHTS``; a low drawer written outside it is run, and fails with
    its reason (the tables count it apart), never dropped. (A handle much higher than the envelope is above the
    head camera's view from where the robot starts: it fails as ``no_detection``.)"""
    from handlebt.sim.scene_config import REACH_HEIGHTS

    assert not REACH_HEIGHTS[0] <= height <= REACH_HEIGHTS[1]
    report = handlebt.run("open_drawer", seed=200000, handle_height=height, sensors="ideal")
    (episode,) = report.episodes
    assert episode.failure is not None and episode.failure["reason"] == "unreachable"
