"""Labelled RGB-D frames from the robot's own head camera in its own scenes, for training the detector.

Use ``render_robot_views`` with seeds from the training split: each frame is one of the robot's
scenes (every preset in turn, randomised as episodes randomise them, often with decoy knobs and
levers), seen from a base pose drawn around where the trees look from (the start pose, and the steps
back between looks), the arm mostly folded low (its wrist at the bottom of the view, as a look with
``stow_arm: false`` may see it), sometimes held ready in view, the door or drawer sometimes
ajar (as a second look after a failed pull sees it). The gallery (``handlebt.sim.handle_gallery``) teaches
what handles look like in general; these frames show the detector the views it will be asked about.
Labels come from the segmentation (ground truth), as the gallery's do.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from handlebt.models.detector import CLASSES
from handlebt.sim.bullet import p
from handlebt.sim.handle_gallery import LabelledFrame, mask_box
from handlebt.sim.robot import FOLDED_POSE
from handlebt.sim.scene_config import FIXTURE_PRESETS, scene_fields
from handlebt.sim.sensors import REALISTIC, SensorModel, sensed
from handlebt.sim.world import SimWorld, build_world

BACK = (-0.45, 0.1)  # m: the base's offset along the approach axis from the nominal pose (negative: back)
SIDEWAYS, YAW = 0.2, 15.0  # m and degrees either way
READY_SHARE, AJAR_SHARE = 0.2, 0.25  # frames with the arm held ready in view; with the target part open


def render_robot_views(seeds: Sequence[int], presets: Sequence[str] = FIXTURE_PRESETS,
                       sensors: SensorModel = REALISTIC) -> Iterator[LabelledFrame]:
    """One labelled frame per seed (about 50 ms each), the presets taken in turn, the images as a camera with
    the ``sensors`` model delivers them."""
    for index, seed in enumerate(seeds):
        rng = np.random.default_rng([seed, 104729])
        preset = presets[index % len(presets)]
        block: dict = {"preset": preset}
        if "decoys" in scene_fields(preset) and rng.random() < 0.5:
            block["decoys"] = int(rng.integers(1, 4))
        world = build_world(block, seed, sensors=sensors)
        try:
            yield _view(world, rng, seed)
        finally:
            world.close()


def _view(world: SimWorld, rng: np.random.Generator, seed: int) -> LabelledFrame:
    """Pose the robot and the scene at random, look once, label the handles in view."""
    robot, client = world.robot, world.client
    base = world.nominal_base + np.array([rng.uniform(*BACK), rng.uniform(-SIDEWAYS, SIDEWAYS),
                                          np.radians(rng.uniform(-YAW, YAW))])
    arm = robot.posture("ready") if rng.random() < READY_SHARE else np.array(FOLDED_POSE)
    robot.reset(tuple(base), tuple(arm))
    if rng.random() < AJAR_SHARE:
        target = world.target
        p.resetJointState(target.body, target.joint, float(rng.uniform(0.05, 0.5)) * target.limit,
                          physicsClientId=client)
    frame = sensed(world.camera_frame(), world.sensors)
    centres = {art.body + ((art.handle_link + 1) << 24): world.handle_box(art).centre for art in world.articulations}
    boxes, classes, where = [], [], []
    for label in world.handle_labels():
        box = mask_box(frame.segmentation == label.segment)
        if box is None:
            continue
        boxes.append(box)
        classes.append(CLASSES.index(label.handle_class))
        body, link = label.segment & 0xFFFFFF, (label.segment >> 24) - 1  # a decoy: its link's origin
        where.append(centres[label.segment] if label.segment in centres else world.link_poses([(body, link)])[0][0])
    return LabelledFrame(frame.rgb, frame.depth, np.array(boxes, dtype=np.float32).reshape(-1, 4),
                         np.array(classes, dtype=np.int64), np.array(where, dtype=float).reshape(-1, 3), frame, seed)
