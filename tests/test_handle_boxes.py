"""A detector that gives only 2D boxes (no pixel mask) still gets 3D handle boxes from depth alone."""

from __future__ import annotations

import numpy as np
import pytest

from behaviours.perception import locate, oracle_detector
from sim.robot import STOW_POSE
from sim.world import build_world


@pytest.mark.parametrize("preset", ["drawer", "fridge", "cabinet"])
def test_a_box_alone_gives_a_3d_box_on_the_true_handle(preset):
    world = build_world({"preset": preset}, 7)
    try:
        world.robot.reset(tuple(world.robot.base_pose), STOW_POSE)
        frame = world.camera_frame()
        rng = np.random.default_rng(0)
        located = 0
        for detection in oracle_detector(frame, world.handle_labels()):
            u0, v0, u1, v1 = detection["box2d"]
            jitter = rng.integers(-2, 3, 4)  # a learned detector's edges are a pixel or two off
            box_only = {"class": detection["class"], "box2d": [u0 + jitter[0], v0 + jitter[1], u1 + jitter[2],
                                                                v1 + jitter[3]]}
            box = locate(frame, box_only, np.zeros(frame.depth.shape, dtype=bool), rng)
            assert box is not None
            owner = world.articulation_at(box.centre)
            if owner is None:
                continue  # a knob or lever decoy: on nothing that opens
            truth = world.handle_box(owner)
            assert np.linalg.norm(box.centre - truth.centre) < 0.006
            assert np.degrees(np.arccos(np.clip(np.diag(box.rotation.T @ truth.rotation), -1, 1))).max() < 3
            assert box.half_extents[1] == pytest.approx(truth.half_extents[1], abs=0.015)
            located += 1
        assert located == len(world.articulations)
    finally:
        world.close()
