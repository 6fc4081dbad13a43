"""A developer trains the detector on the robot's own views too: frames of its scenes, from where it looks,
labelled from the mask, reproducible, and drawn from training seeds only."""

from __future__ import annotations

import numpy as np
import pytest

from handlebt.executive.learning.detector_recipe import MAX_REFINER_ROBOT_VIEWS, MAX_ROBOT_VIEWS, robot_view_seeds
from handlebt.executive.learning.splits import Split, split_of
from handlebt.models.detector import CLASSES
from handlebt.sim.robot_views import render_robot_views
from handlebt.sim.scene_config import FIXTURE_PRESETS

EXPECTED = {"drawer": {"horizontal_bar"}, "fridge": {"vertical_bar"}, "cabinet": {"horizontal_bar"},
            "knob_cabinet": {"knob"}, "lever_door": {"lever"}}  # the handle each preset opens (decoys aside)


def test_each_preset_is_seen_from_where_the_robot_looks_and_labelled_from_the_mask():
    frames = list(render_robot_views(range(40, 50)))
    presets = list(FIXTURE_PRESETS) * 2
    assert len(frames) == 10
    for preset, frame in zip(presets, frames, strict=True):
        named = {CLASSES[k] for k in frame.classes}
        assert EXPECTED[preset] <= named, (preset, named)  # the handle it opens is in view
        for x0, y0, x1, y1 in frame.boxes:
            assert 0 <= x0 < x1 <= 320 and 0 <= y0 < y1 <= 240
            assert np.ptp(frame.rgb[int(y0):int(y1), int(x0):int(x1)]) > 0
    again = next(render_robot_views([40]))
    assert np.array_equal(again.rgb, frames[0].rgb) and np.array_equal(again.boxes, frames[0].boxes)


def test_the_recipe_takes_robot_views_from_training_scenes_only_and_the_refiner_from_ones_the_network_never_saw():
    dense, second = robot_view_seeds(MAX_ROBOT_VIEWS), robot_view_seeds(MAX_REFINER_ROBOT_VIEWS, refiner=True)
    assert {split_of(s) for s in dense + second} == {Split.TRAINING}
    assert not set(dense) & set(second)
    with pytest.raises(ValueError, match="at most"):
        robot_view_seeds(MAX_ROBOT_VIEWS + 1)


def test_the_views_show_the_robots_own_arm_folded_low_so_the_detector_learns_to_look_past_it():
    from handlebt.sim.robot import FOLDED_POSE
    from handlebt.sim.world import build_world

    world = build_world({"preset": "drawer", "randomize": False}, 0)
    try:
        robot = world.robot
        for arm, shown in ((FOLDED_POSE, True), (tuple(robot.posture("stow")), False)):
            robot.reset(tuple(robot.base_pose), arm)
            robot_pixels = int(world.camera_frame().body_mask(robot.body).sum())
            assert (robot_pixels > 1000) is shown, (arm, robot_pixels)  # the trees look with it stowed, unseen
    finally:
        world.close()
