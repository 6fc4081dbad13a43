"""A fleet operator injects the faults a robot's driver has: stale and dropped camera frames, commands the driver
refuses, a wrist sensor that clips. Each ends as a typed failure the tree recovers from, never as a bug."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import handlebt
from handlebt.behaviours.motions import MotionState, Settle
from handlebt.behaviours.sensing import FRESH_WITHIN, fresh_frame, wrist_reading
from handlebt.executive.cli import main
from handlebt.executive.simulation import simulated_world

OPEN_DRAWER = str(Path(__file__).resolve().parent.parent / "trees" / "open_drawer.yaml")


def run_json(capsys, *args: str) -> dict:
    main(["run", OPEN_DRAWER, "--no-record", "--json", *args])
    return json.loads(capsys.readouterr().out)


def watched_run(seed: int, **faults: float) -> tuple[handlebt.RunReport, list]:
    """A drawer episode through the Python API, keeping its world to read how often each fault struck."""
    worlds: list = []

    def world(scene, episode_seed):
        worlds.append(simulated_world(scene, episode_seed))
        return worlds[-1]

    return handlebt.run("open_drawer", seed=seed, world=world, **faults), worlds


def test_a_driver_that_refuses_every_command_fails_the_skill_as_driver_error_and_the_tree_tries_again(capsys):
    report = run_json(capsys, "--inject", "driver_error=1", "--seed", "2")
    (episode,) = report["episodes"]
    assert episode["status"] == "FAILURE" and episode["failure"]["reason"] == "driver_error"
    assert "refused" in episode["failure"]["message"]
    refused = [event for event in episode["events"] if ": driver_error: " in event]
    assert len(refused) > 1, episode["events"]  # the retries ran, each refused in turn
    assert not any("internal_error" in event for event in episode["events"])


def test_setpoints_the_driver_refuses_now_and_then_are_ridden_through():
    report, worlds = watched_run(100003, driver_error=0.05)
    (episode,) = report.episodes
    assert episode.succeeded, episode.events
    refused = worlds[0].driver_faults.injected["driver_error"]
    assert refused >= 20  # one command in twenty
    failed = [event for event in episode.events if ": driver_error: " in event]
    assert len(failed) < refused / 10, failed  # a streamed setpoint is superseded by the next; a phase's first
    # command refused fails the skill, and the tree tries again


def test_a_look_waits_for_a_frame_when_frames_are_dropped():
    calm, _ = watched_run(100001)
    report, worlds = watched_run(100001, dropped_frame=0.5)
    (episode,) = report.episodes
    assert episode.succeeded, episode.events
    assert worlds[0].driver_faults.injected.get("dropped_frame", 0) >= 1
    waited, looked = episode.time_in.get("perception", 0.0), calm.episodes[0].time_in.get("perception", 0.0)
    assert waited > looked  # the look waited for a frame that came (s of sim time spent looking)


def test_a_stale_frame_comes_with_its_old_stamp_and_a_look_does_not_use_it():
    from handlebt.executive.core.faults import fault_rng, no_faults

    world = simulated_world({"preset": "drawer"}, 100004)
    try:
        world.inject_faults({**no_faults(), "stale_frame": 0.9}, fault_rng(100004))
        robot = world.robot_interface()
        handed = []
        for _ in range(6):  # a look every 12 control steps (0.2 s)
            for _ in range(12):
                world.step()
            handed.append((world.sim_time, robot.camera_frame()))
        stale = [(now, frame) for now, frame in handed if frame.stamp < now]
        assert len(stale) == world.driver_faults.injected["stale_frame"] > 0
        assert all(any(frame is earlier for _, earlier in handed[:i]) for i, (_, frame) in enumerate(handed)
                   if frame.stamp < handed[i][0])  # the very frame an earlier look was handed
        assert all(fresh_frame(_Camera(frame), since=now) is None for now, frame in stale)
        assert all(fresh_frame(_Camera(frame), since=now) is frame for now, frame in handed if frame.stamp == now)
    finally:
        world.close()


class _Camera:
    """A stand-in robot whose camera hands over what it is given."""

    def __init__(self, *frames):
        self.frames = list(frames)

    def camera_frame(self):
        frame = self.frames.pop(0)
        if isinstance(frame, Exception):
            raise frame
        return frame


class _Frame:
    def __init__(self, stamp):
        self.stamp = stamp


def test_only_a_frame_taken_since_the_look_began_is_used():
    stale, fresh, unstamped = _Frame(1.0), _Frame(2.0 - FRESH_WITHIN / 2), _Frame(None)
    camera = _Camera(handlebt.NoFrame("dropped"), stale, fresh, unstamped)
    assert fresh_frame(camera, since=2.0) is None  # dropped: look again next step
    assert fresh_frame(camera, since=2.0) is None  # a second old: stale
    assert fresh_frame(camera, since=2.0) is fresh
    assert fresh_frame(camera, since=2.0) is unstamped  # a driver that does not stamp: taken as fresh


def test_a_wrist_sensor_that_clips_stops_the_skill_with_ft_saturated(capsys):
    report = run_json(capsys, "--inject", "ft_saturation=5", "--seed", "2")
    (episode,) = report["episodes"]
    assert episode["status"] == "FAILURE" and episode["failure"]["reason"] == "ft_saturated"
    assert "end of its range" in episode["failure"]["message"]
    assert not any("internal_error" in event for event in episode["events"])


def test_a_sensor_with_room_to_spare_changes_nothing():
    calm, _ = watched_run(100002)
    roomy, worlds = watched_run(100002, ft_saturation=1000)
    assert worlds[0].driver_faults.injected == {}
    assert [g.position for g in roomy.episodes[0].report.grasps] == [g.position for g in calm.episodes[0].report.grasps]
    assert roomy.episodes[0].sim_time == calm.episodes[0].sim_time


class _RefusingOnce:
    """A still arm whose driver refuses the first command it is sent."""

    control_dt = 1 / 60
    arm_setpoint = np.zeros(7)

    def __init__(self):
        self.commands = 0

    def command_arm(self, joints, max_velocity=1.5):
        self.commands += 1
        if self.commands == 1:
            raise handlebt.DriverError("the robot's driver refused the arm command")

    def arm_velocities(self):
        return np.zeros(7)


def test_a_settle_whose_first_command_is_refused_rides_through_it():
    robot = _RefusingOnce()
    settle = Settle(robot)
    while not settle.finished:
        settle.step()
    assert settle.state == MotionState.DONE and robot.commands == 2  # refused, then taken at the next step


class _RobotOfVersion02:
    """A robot written against 0.2's ``Robot``: its wrist sensor states no range."""

    def wrist_wrench(self):
        return np.array([900.0, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_a_robot_that_states_no_wrist_range_is_read_as_one_that_never_clips():
    assert wrist_reading(_RobotOfVersion02())[0] == 900.0
