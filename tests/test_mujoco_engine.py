"""A second physics engine: the same trees, scenes, robot interface and referee on MuJoCo (``--engine mujoco``).

A user who has the skills working on PyBullet runs them unchanged on MuJoCo, to see that they depend on the robot
interface and not on one engine's contacts, solver and renderer.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import handlebt

pytest.importorskip("handlebt.sim.mujoco_world")  # it, not mujoco, first: it picks MuJoCo's headless OpenGL

from handlebt.behaviours.motions import ARM_STILL, CartesianMove, Settle
from handlebt.behaviours.robot import Robot
from handlebt.executive.bench.scripted import scripted_open
from handlebt.sim.mujoco_world import build_mujoco_world
from handlebt.sim.world import build_world

CHEST = Path(__file__).parent / "furniture" / "chest.urdf"


def test_a_shipped_tree_opens_a_drawer_on_mujoco_from_the_cli():
    done = subprocess.run([sys.executable, "-m", "handlebt", "run", "open_drawer", "--engine", "mujoco", "--seed",
                           "100000", "--no-record", "--json"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    (episode,) = json.loads(done.stdout)["episodes"]  # stdout is JSON alone: MuJoCo's own warnings are kept off it
    assert episode["status"] == "SUCCESS" and episode["opened"] >= 0.2 and episode["engine"] == "mujoco"
    assert episode["grasps"][-1]["outcome"] == "grasp+pull"


def test_the_same_tree_scene_and_seed_give_the_same_episode_on_mujoco():
    first, second = (handlebt.run("open_drawer", seed=100001, engine="mujoco").to_json()["episodes"][0]
                     for _ in range(2))
    for episode in (first, second):
        episode.pop("wall_time")
    assert first == second


def test_both_engines_build_the_same_scene_and_robot_from_one_declaration():
    scene = {"preset": "fridge"}
    bullet, mujoco = build_world(scene, 100002), build_mujoco_world(scene, 100002)
    try:
        assert isinstance(mujoco.robot_interface(), Robot)
        assert [a.name for a in mujoco.articulations] == [a.name for a in bullet.articulations]
        for art_b, art_m in zip(bullet.articulations, mujoco.articulations, strict=True):
            assert np.allclose(bullet.handle_box(art_b).centre, mujoco.handle_box(art_m).centre, atol=1e-6)
        assert np.allclose(bullet.robot.ee_pose()[0], mujoco.robot.ee_pose()[0], atol=1e-6)
        for world in (bullet, mujoco):  # the arm raised to hold the hand level ahead, and held there
            world.robot.command_arm(world.robot.posture("ready"))
            for _ in range(150):
                world.step()
        assert np.allclose(bullet.robot.ee_pose()[0], mujoco.robot.ee_pose()[0], atol=0.003)
        # the wrist reads the hand's weight alike (forces, in the hand's frame), and the joints' efforts alike
        assert np.allclose(bullet.wrist_load[:3], mujoco.wrist_load[:3], atol=0.3)
        efforts = [np.array([s[3] for s in w.robot.joint_feedback(w.robot.arm)]) for w in (bullet, mujoco)]
        assert np.allclose(*efforts, atol=0.5)
    finally:
        bullet.close()
        mujoco.close()


def test_mujoco_renders_what_the_robot_sees_depth_in_metres_and_the_handles_labelled():
    world = build_mujoco_world({"preset": "drawer"}, 100003)
    try:
        frame = world.robot_interface().camera_frame()
        truth = world.capture()
        (label,) = world.handle_labels()
        handle = truth.segmentation == label.segment
        assert handle.sum() > 30  # the drawer's bar is in view and labelled for the referee's oracle
        points = truth.back_project(handle)
        box = world.handle_box(world.target)
        local = (points - box.centre) @ box.rotation
        assert np.all(np.abs(local) <= np.array(box.half_extents) + 0.004)  # depth puts its pixels on the bar
        assert frame.rgb.shape == (240, 320, 3) and frame.depth.dtype == np.float32
        assert not np.array_equal(frame.depth, truth.depth)  # the robot's frame went through the sensor model
    finally:
        world.close()


def test_furniture_from_your_own_urdf_opens_on_mujoco(tmp_path):
    path = tmp_path / "chest.yaml"
    path.write_text(f"preset: urdf\nfile: {CHEST}\njoint: slide\nhandle_link: pull\n")
    (episode,) = handlebt.run("open_drawer", scene=str(path), seed=100000, engine="mujoco").to_json()["episodes"]
    assert episode["status"] == "SUCCESS", episode["failure"]
    assert episode["openings"]["slide"] >= 0.25


def test_a_bad_engine_is_refused_with_what_was_expected():
    with pytest.raises(handlebt.InputError, match=r"unknown engine 'mujocco' \(did you mean 'mujoco'\?\)"):
        handlebt.run("open_drawer", engine="mujocco")
    with pytest.raises(handlebt.InputError, match="the mujoco engine runs headless"):
        handlebt.run("open_drawer", engine="mujoco", gui=True)


def test_the_wrist_is_tared_on_a_settled_arm_not_one_still_stopping():
    """MuJoCo's arm stops harder than PyBullet's: a tare read the moment a move ends was 11 N off there (the hand's
    inertia), and every grasp's centring then pushed the hand off the bar. ``Settle`` waits for a still arm."""
    world = build_mujoco_world({"preset": "drawer"}, 100009)
    try:
        robot = world.robot_interface()
        robot.command_arm(robot.posture("ready"))
        for _ in range(150):
            world.step()
        position, orientation = robot.ee_pose()
        move = CartesianMove(robot, position + np.array([0.0, 0.15, -0.10]), orientation, speed=0.4)
        while not move.finished:
            move.step()
            world.step()
        stopping = world.wrist_load[:3].copy()
        settle = Settle(robot)
        while not settle.finished:
            settle.step()
            world.step()
        settled = world.wrist_load[:3].copy()
        for _ in range(60):
            world.step()
        at_rest = world.wrist_load[:3]
        assert np.linalg.norm(stopping - at_rest) > 2.0  # the move ends with the hand still decelerating
        assert np.linalg.norm(settled - at_rest) < 0.3 and np.max(np.abs(robot.arm_velocities())) < ARM_STILL
    finally:
        world.close()


CHEST_MJCF = Path(__file__).parent / "furniture" / "chest.xml"


def _mjcf_scene(tmp_path: Path, **changes: str) -> Path:
    fields = {"preset": "mjcf", "file": str(CHEST_MJCF), "joint": "slide", "handle_body": "pull", **changes}
    path = tmp_path / "chest.yaml"
    path.write_text("".join(f"{key}: {value}\n" for key, value in fields.items()))
    return path


def test_furniture_from_your_own_mjcf_opens_on_mujoco_the_robot_told_nothing(tmp_path):
    report = handlebt.run("open_drawer", scene=str(_mjcf_scene(tmp_path)), episodes=2, seed=100000, engine="mujoco",
                          record=tmp_path / "chest.rrd")  # the recorder draws the file's own shapes
    for episode in report.to_json()["episodes"]:
        assert episode["status"] == "SUCCESS", episode["failure"]
        assert episode["openings"] == {"slide": pytest.approx(episode["opened"])}  # the referee reads its joint
        assert episode["opened"] >= 0.25 and episode["grasps"][-1]["articulation"] == "slide"


def test_an_mjcf_file_is_mujocos_alone(tmp_path):
    with pytest.raises(handlebt.InputError, match="scene preset 'mjcf' is MuJoCo's own file"):
        handlebt.run("open_drawer", scene=str(_mjcf_scene(tmp_path)))


@pytest.mark.parametrize("changes, where, message", [
    ({"joint": "slid"}, "3:8", "has no joint 'slid' (did you mean 'slide'?); its joints: slide"),
    ({"handle_body": "pul"}, "4:14", "has no body 'pul' (did you mean 'pull'?)"),
    ({"handle_body": "carcass"}, "4:14", "body 'carcass' does not move with joint 'slide'"),
    ({"file": "nowhere.xml"}, "2:7", "no MJCF file at nowhere.xml"),
    ({"file": str(CHEST)}, "2:7", "is not an MJCF file (its root element is <robot>, not <mujoco>); a URDF is "
                                  "preset urdf's"),
])
def test_an_mjcf_file_that_does_not_say_what_opens_is_refused_where_it_is_named(tmp_path, changes, where, message):
    path = _mjcf_scene(tmp_path, **changes)
    with pytest.raises(handlebt.InputError) as caught:
        handlebt.run("open_drawer", scene=str(path), engine="mujoco")
    assert f"{path}:{where}: " in str(caught.value) and message in str(caught.value)


def test_fingers_stopped_on_a_handle_squeeze_it_with_the_force_commanded():
    """A gripper's motor drives its fingers toward their target with up to the commanded force: stopped on a bar,
    they squeeze with all of it. (The first MuJoCo fingers were position servos, which squeezed a 12 mm bar with
    their stiffness times the shortfall, about half; the grips slipped twice as often as PyBullet's.)"""
    world = build_mujoco_world({"preset": "drawer", "randomize": False, "bar_radius": 0.005}, 100004)
    try:
        result = scripted_open(world, pull=0.0, grip_force=30.0)
        assert result.grasped, result.failed_at
        squeeze = world.robot_interface().finger_efforts()
        assert squeeze == pytest.approx([30.0, 30.0], abs=1.5)
        assert world.robot_interface().finger_gap() > 0.008  # on the 10 mm bar, not closed past it
    finally:
        world.close()
