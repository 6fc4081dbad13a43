"""A detector that gives only 2D boxes (no pixel mask) still gets 3D handle boxes from depth alone."""

from __future__ import annotations

import numpy as np
import pytest

from handlebt.behaviours.handles import bar_thickness
from handlebt.behaviours.perception import cnn_detector, locate, oracle_detector, panel_points
from handlebt.models.articulation import BEYOND_VIEW, NARROWEST_DOOR, from_panel
from handlebt.models.geometry import handle_box_from_points
from handlebt.models.task import ArticulationKind
from handlebt.sim.robot import STOW_POSE
from handlebt.sim.world import build_world


@pytest.mark.parametrize("preset", ["drawer", "fridge", "cabinet"])
def test_a_box_alone_gives_a_3d_box_on_the_true_handle(preset):
    world = build_world({"preset": preset}, 7)
    try:
        world.robot.reset(tuple(world.robot.base_pose), STOW_POSE)
        frame = world.capture()
        rng = np.random.default_rng(0)
        located = 0
        for detection in oracle_detector(frame, world.ground_truth()):
            u0, v0, u1, v1 = detection["box2d"]
            jitter = rng.integers(-2, 3, 4)  # a learned detector's edges are a pixel or two off
            box_only = {"class": detection["class"], "box2d": [u0 + jitter[0], v0 + jitter[1], u1 + jitter[2],
                                                                v1 + jitter[3]]}
            box = locate(frame, box_only, np.zeros(frame.depth.shape, dtype=bool), rng)
            assert box is not None
            owner = world.referee.aimed_at(box.centre)
            if owner is None:
                continue  # a knob or lever decoy: on nothing that opens
            truth = world.handle_box(owner)
            error = truth.rotation.T @ (box.centre - truth.centre)  # in the handle's frame: y along the bar
            assert np.hypot(error[0], error[2]) < 0.006  # where the fingers close: millimetres
            assert abs(error[1]) < 0.03  # along a bar up to 45 cm long, whose far end is seen in few pixels
            assert np.degrees(np.arccos(np.clip(np.diag(box.rotation.T @ truth.rotation), -1, 1))).max() < 3
            assert box.half_extents[1] == pytest.approx(truth.half_extents[1], abs=0.03)
            assert box.half_extents[0] == pytest.approx(truth.half_extents[0], abs=0.002)  # the bar, not its posts
            located += 1
        assert located == len(world.articulations)
    finally:
        world.close()


def test_exact_2d_boxes_of_rendered_handles_give_their_true_centres():
    """The geometry alone: exact depth, exact boxes (a real camera's noise is the next test's)."""
    from handlebt.sim.handle_gallery import CLASSES, render_frames
    from handlebt.sim.sensors import IDEAL

    rng = np.random.default_rng(0)
    errors = {name: [] for name in CLASSES}
    for frame in render_frames(seed=31, count=60, sensors=IDEAL):  # enough handles that one occluded is not a tenth
        for box, kind, centre in zip(frame.boxes.astype(int).tolist(), frame.classes, frame.centres, strict=True):
            if box[0] > 0 and box[1] > 0 and box[2] < 320 and box[3] < 240:
                located = locate(frame.frame, {"box2d": box}, np.zeros(frame.depth.shape, dtype=bool), rng)
                errors[CLASSES[kind]].append(np.linalg.norm(located.centre - centre))
    assert np.median(np.concatenate(list(errors.values()))) < 0.003
    assert np.median(errors["knob"]) < 0.001  # a sphere fitted to a knob's seen cap: its centre, from one view
    assert max(np.percentile(e, 90) for e in errors.values()) < 0.012


def test_a_bar_seen_obliquely_is_centred_by_its_surface_not_its_pixel_count():
    from handlebt.models.geometry import handle_box_from_points

    # a 30 cm bar along y, 1 cm radius, 4 cm in front of a wall at x = 0, seen from far off to one side:
    # its near end fills more pixels per centimetre than its far end
    camera = np.array([1.0, 0.8, 0.0])
    rng = np.random.default_rng(3)
    along = np.linspace(-0.15, 0.15, 4000)
    angle = rng.uniform(-np.pi / 2, np.pi / 2, along.size)
    surface = np.column_stack([0.05 + 0.01 * np.cos(angle), along, 0.01 * np.sin(angle)])
    ranges = np.linalg.norm(surface - camera, axis=1)
    seen = surface[rng.random(along.size) < (ranges.min() / ranges) ** 2]  # a pixel's share falls with range²
    wall = np.column_stack([np.zeros(400), rng.uniform(-0.3, 0.3, 400), rng.uniform(-0.1, 0.1, 400)])
    box = handle_box_from_points(seen, wall, camera, rng, pixel_angle=1 / 290)
    assert abs(box.centre[1]) < 0.0002  # along the bar; by count of points it moved 0.4 mm toward the near end
    assert box.half_extents[1] == pytest.approx(0.15, abs=0.002)


def test_a_real_cameras_depth_still_places_handles_within_a_centimetre():
    """The same boxes on depth as an Xtion-like camera gives it (noise, quantisation, shadows, holes): handles
    0.6-2.5 m away placed within a centimetre (at 2.5 m the disparity's steps alone are 18 mm), a handle whose
    depth the camera lost reported as none, not guessed."""
    from handlebt.sim.handle_gallery import render_frames
    from handlebt.sim.sensors import REALISTIC

    rng = np.random.default_rng(0)
    errors, lost, seen = [], 0, 0
    for frame in render_frames(seed=31, count=60, sensors=REALISTIC):
        for box, centre in zip(frame.boxes.astype(int).tolist(), frame.centres, strict=True):
            if box[0] > 0 and box[1] > 0 and box[2] < 320 and box[3] < 240:
                seen += 1
                located = locate(frame.frame, {"box2d": box}, np.zeros(frame.depth.shape, dtype=bool), rng)
                if located is None:
                    lost += 1
                else:
                    errors.append(np.linalg.norm(located.centre - centre))
    assert lost <= 0.1 * seen
    assert np.median(errors) < 0.010


def _panel_band(left: float, right: float, step: float = 0.005) -> np.ndarray:
    """Points on a panel facing +x (its plane 4 cm behind a handle at the origin), from ``left`` to ``right`` along
    y, at the handle's height and a few centimetres above and below it."""
    y = np.arange(left, right + step / 2, step)
    return np.array([(-0.04, v, z) for v in y for z in (-0.04, 0.0, 0.04)])


def test_a_drawer_front_cut_by_the_image_border_is_not_taken_for_a_door():
    """A robot standing turned sees a drawer front running out of its image 8 cm to one side of the handle: that
    end is the view's, not the panel's, and the handle is still a drawer's; a door whose free edge lies there shows
    what is behind it, past the edge, and stays a door."""
    centre, out = np.zeros(3), np.array([1.0, 0.0, 0.0])
    front = _panel_band(-0.08, 0.30)
    border = front[np.isclose(front[:, 1], -0.08)]  # the image's outermost column sees the panel there
    cut = from_panel(centre, out, front, border)
    assert cut.kind == ArticulationKind.DRAWER and "out of view" in cut.evidence
    # without the border the same run reads as a door hinged 30 cm away: what the robot believed before
    assert from_panel(centre, out, front).kind == ArticulationKind.DOOR
    # a free edge at the border, the room seen past it, 40 cm behind the door's plane
    beyond = np.array([(-0.44, v, z) for v in (-0.10, -0.11, -0.12) for z in (-0.04, 0.0, 0.04)])
    door = from_panel(centre, out, np.vstack([front, beyond]), np.vstack([border, beyond[:3]]))
    assert door.kind == ArticulationKind.DOOR and door.radius == pytest.approx(0.30, abs=0.01)
    # a lever (or a knob, an upright bar) is on a door: the class decides what the cut view cannot
    assert from_panel(centre, out, front, border, prior=ArticulationKind.DOOR).kind == ArticulationKind.DOOR


def test_a_door_whose_panel_runs_out_of_the_image_is_hinged_beyond_it():
    """A door's panel seen running out of the image 20 cm to one side of its handle, 3 cm to the other: its hinge
    lies past the view's end, not at it, and is taken ``BEYOND_VIEW`` times as far; seen ending in view (the room
    behind it past its edge), it is hinged where it ends."""
    centre, out = np.zeros(3), np.array([1.0, 0.0, 0.0])
    panel = _panel_band(-0.03, 0.20)
    border = panel[np.isclose(panel[:, 1], 0.20)]  # the image's outermost column sees the panel at its far end
    cut = from_panel(centre, out, panel, border, prior=ArticulationKind.DOOR)
    assert cut.kind == ArticulationKind.DOOR and "out of view" in cut.evidence
    assert cut.radius == pytest.approx(BEYOND_VIEW * 0.20, abs=0.01) and cut.hinge_point[1] > 0.20
    beyond = np.array([(-0.44, v, z) for v in (0.21, 0.22, 0.23) for z in (-0.04, 0.0, 0.04)])  # past its edge
    seen = from_panel(centre, out, np.vstack([panel, beyond]), np.vstack([border, beyond[:3]]),
                      prior=ArticulationKind.DOOR)
    assert seen.kind == ArticulationKind.DOOR and seen.radius == pytest.approx(0.20, abs=0.01)


def test_a_lever_seen_near_the_images_edge_is_on_a_door_hinged_beyond_the_view_and_no_narrower_than_a_door():
    """A lever (its class says: on a door) near the image's edge, its panel seen 10 cm to the free edge and 16 cm the
    other way before the view ends: far too little for a hinge seen, and read before as a drawer's, which the
    press refuses (its shaft's end is the one away from the hinge). The panel goes on past the view: the hinge lies
    beyond, and the door is at least as wide as the narrowest door (``NARROWEST_DOOR``), however little of it shows."""
    centre, out = np.zeros(3), np.array([1.0, 0.0, 0.0])
    panel = _panel_band(-0.10, 0.16)
    border = panel[np.isclose(panel[:, 1], 0.16)]
    cut = from_panel(centre, out, panel, border, prior=ArticulationKind.DOOR)
    assert cut.kind == ArticulationKind.DOOR and "out of view" in cut.evidence
    assert cut.radius == pytest.approx(NARROWEST_DOOR - 0.10, abs=0.01) and cut.hinge_point[1] > 0.16
    # the same run seen whole (the room past its end) is no door's; nor, cut, is it when the handle is a drawer's
    assert from_panel(centre, out, panel, prior=ArticulationKind.DOOR).kind == ArticulationKind.DRAWER
    assert from_panel(centre, out, panel, border).kind == ArticulationKind.DRAWER


def test_a_fridge_seen_turned_with_its_handle_at_the_images_edge_is_hinged_beyond_the_edge():
    """A robot turned 25 deg sees a fridge's upright bar 4 cm from the image's edge and its free edge 8 cm the other
    way: the shorter end is the view's, so the hinge lies past it, not past the free edge (validation fridges 100006
    and 100029 were read as drawers, pulled straight and not opened)."""
    centre, out = np.zeros(3), np.array([1.0, 0.0, 0.0])
    panel = _panel_band(-0.08, 0.04)
    border = panel[np.isclose(panel[:, 1], 0.04)]
    cut = from_panel(centre, out, panel, border, prior=ArticulationKind.DOOR)
    assert cut.kind == ArticulationKind.DOOR and "out of view" in cut.evidence
    assert cut.radius == pytest.approx(NARROWEST_DOOR - 0.08, abs=0.01) and cut.hinge_point[1] > 0.04


def test_a_robot_seeing_a_drawer_front_run_out_of_its_image_still_pulls_it_straight():
    world = build_world({"preset": "drawer"}, 100044)  # a scene whose front the head camera sees cut, turned
    try:
        world.robot.reset(tuple(world.robot.base_pose), STOW_POSE)
        frame = world.robot_interface().camera_frame()
        truth = world.handle_box(world.target).centre
        boxes = [(found, locate(frame, found, np.zeros(frame.depth.shape, dtype=bool), np.random.default_rng(0)))
                 for found in cnn_detector(frame)]
        handle, box = min(((f, b) for f, b in boxes if b is not None),
                          key=lambda pair: float(np.linalg.norm(pair[1].centre - truth)))
        points, border = panel_points(frame, handle["box2d"])
        opens = from_panel(box.centre, box.rotation[:, 0], points, border)
    finally:
        world.close()
    assert np.linalg.norm(box.centre - truth) < 0.1  # the drawer's handle
    assert len(border) > 0 and opens.kind == ArticulationKind.DRAWER, opens.evidence


def test_a_few_stray_points_beside_a_bar_do_not_make_it_look_thicker():
    """A depth camera's noise leaves a few points beside a bar standing as proud as it; the box's width across the
    bar (what the grip check compares the fingers' gap with) is its points' middle spread, not their extremes."""
    rng = np.random.default_rng(3)
    radius, camera = 0.006, np.array([1.0, 0.0, 0.3])  # a 12 mm bar along y at the origin, the camera before it
    along, across = rng.uniform(-0.1, 0.1, 600), rng.uniform(-radius, radius, 600)  # one point a pixel: even across
    bar = np.column_stack([np.sqrt(radius**2 - across**2), along, across])  # its front half, as the camera sees it
    stray = np.column_stack([np.full(6, 0.004), rng.uniform(-0.1, 0.1, 6), rng.uniform(-0.04, -0.02, 6)])
    panel = np.array([(-0.04, y, z) for y in np.linspace(-0.2, 0.2, 21) for z in np.linspace(-0.1, 0.1, 11)])
    clean = handle_box_from_points(bar, panel, camera, np.random.default_rng(0), pixel_angle=1 / 216)
    noisy = handle_box_from_points(np.vstack([bar, stray]), panel, camera, np.random.default_rng(0),
                                   pixel_angle=1 / 216)
    for box in (clean, noisy):
        assert box is not None
        assert bar_thickness(box) == pytest.approx(2 * radius, abs=0.002)
        assert abs(box.centre[2]) < 0.002  # centred on the bar, not pulled toward the strays


def test_a_bars_axis_is_not_pulled_toward_the_camera_by_noisy_depth():
    """One view sees a bar's near half. With the depth's noise along each ray (a few millimetres at a metre), a
    circle fitted to that arc algebraically sits millimetres toward the camera; fitted by the points' distances
    to it, at the bar's width, its axis stays where it is."""
    rng = np.random.default_rng(5)
    radius, camera = 0.007, np.array([1.0, 0.0, 0.3])  # a 14 mm bar along y at the origin, the camera a metre off
    errors = []
    for _ in range(20):
        along, across = rng.uniform(-0.08, 0.08, 800), rng.uniform(-radius, radius, 800)
        surface = np.column_stack([np.sqrt(radius**2 - across**2), along, across])
        rays = (surface - camera) / np.linalg.norm(surface - camera, axis=1, keepdims=True)
        seen = surface + rays * rng.normal(0.0, 0.0015, (len(surface), 1))  # axial noise, as an Xtion at 1 m
        panel = np.array([(-0.04, y, z) for y in np.linspace(-0.2, 0.2, 21) for z in np.linspace(-0.1, 0.1, 11)])
        box = handle_box_from_points(seen, panel, camera, np.random.default_rng(0), pixel_angle=1 / 216)
        assert box is not None
        errors.append(box.centre[0])  # toward the camera (the panel's normal), m
    assert abs(np.median(errors)) < 0.001  # the algebraic fit alone: +2 to +3 mm
