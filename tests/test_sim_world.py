"""The simulated world: physics decides whether a grasp holds, and where it is placed matters."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from handlebt.executive.bench.scripted import scripted_open, scripted_skills
from handlebt.sim.scene_config import scene_from_dict
from handlebt.sim.sensors import IDEAL
from handlebt.sim.world import build_world


@pytest.fixture
def world_of():
    made = []

    def make(preset: str, seed: int = 0, **params):
        made.append(build_world({"preset": preset, "randomize": False, **params}, seed))
        return made[-1]

    yield make
    for world in made:
        world.close()


def test_a_centred_grasp_opens_the_drawer(world_of):
    result = scripted_open(world_of("drawer"))
    assert result.grasped and result.held_after_pull
    assert result.opened >= 0.25


def test_the_fingers_read_in_one_query_as_in_two(world_of):
    world = world_of("drawer")
    scripted_open(world)  # the fingers closed on the bar, their motors pushing
    gap, force = world.robot.finger_readings()
    assert (gap, force) == (world.robot.finger_gap(), world.robot.grip_force_measured())
    assert force > 0 and 0 < gap < 2 * world.robot.finger_open


def test_a_centred_grasp_opens_the_fridge_door_past_60_degrees(world_of):
    result = scripted_open(world_of("fridge"))
    assert result.grasped
    assert np.degrees(result.opened) >= 60


def test_a_grasp_3cm_too_shallow_fails(world_of):
    result = scripted_open(world_of("drawer"), grasp_local=(0.03, 0.0, 0.0))
    assert not result.grasped
    assert result.opened < 0.02


def test_a_grasp_beyond_the_bars_end_fails(world_of):
    world = world_of("drawer")
    beyond = world.target.handle_half[1] + 0.02
    result = scripted_open(world, grasp_local=(0.0, beyond, 0.0))
    assert not result.grasped
    assert result.opened < 0.02


def test_a_slippery_handle_slips_where_a_grippy_one_holds(world_of):
    slippery = scripted_open(world_of("drawer", handle_friction=0.05, joint_friction=40.0))
    assert slippery.opened < 0.25


def test_the_same_seed_builds_the_same_world_and_another_seed_another():
    a, b, c = (scene_from_dict({"preset": "drawer"}, s) for s in (5, 5, 6))
    assert a == b
    assert a != c
    fixed = scene_from_dict({"preset": "drawer", "handle_friction": 0.5}, 6)
    assert fixed.handle_friction == 0.5
    assert fixed.bar_length == c.bar_length  # other parameters are drawn exactly as without it


def test_randomised_start_poses_stay_in_the_documented_range():
    for seed in range(20):
        cfg = scene_from_dict({"preset": "fridge"}, seed)
        assert 0.6 <= cfg.distance <= 1.2 and cfg.start_dx == 0.0  # how far away it starts: the distance's draw
        assert abs(cfg.start_dy) <= 0.25 and abs(cfg.start_yaw) <= 30


def test_back_projected_handle_pixels_lie_on_the_true_handle(world_of):
    world = world_of("drawer")
    world.robot.reset(tuple(world.robot.base_pose), (0.0, -1.2, 0.0, -2.9, 0.0, 1.8, 0.785))  # stowed
    frame = world.camera_frame()
    mask = frame.link_mask(world.target.body, world.target.handle_link)
    assert mask.sum() > 50
    box = world.handle_box(world.target)
    local = np.array([box.to_local(point) for point in frame.back_project(mask)])
    radial = np.hypot(local[:, 0], local[:, 2])
    assert np.median(np.abs(radial - world.target.handle_half[0])) < 0.003
    assert np.all(np.abs(local[:, 1]) < box.half_extents[1] + 0.004)


def test_a_window_of_the_image_back_projects_to_the_points_a_whole_image_mask_gives(world_of):
    frame = world_of("drawer").camera_frame()
    valid = frame.valid_depth()
    window = (slice(60, 150), slice(40, 230))
    whole = np.zeros_like(valid)
    whole[window] = valid[window]
    assert whole.sum() > 1000
    assert np.array_equal(frame.back_project(valid[window], origin=(60, 40)), frame.back_project(whole))


def test_the_camera_leaves_out_only_robot_parts_that_colour_no_pixel(world_of):
    world = world_of("drawer")
    robot, rng = world.robot, np.random.default_rng(3)
    postures = [robot.posture("stow"), robot.posture("ready"),
                *(rng.uniform(robot.lower, robot.upper) for _ in range(10))]
    left_out = []
    for arm in postures:
        robot.reset(tuple(robot.base_pose), tuple(arm))
        position, orientation = robot.link_pose(robot.camera_link)
        left_out.append(len(world._robot_meshes_out_of_view(position, orientation)))
        culled = world.camera_frame()
        floor = world.stage.floor  # TinyRenderer's renders alternate between two images an odd pixel apart
        world.camera.capture(world.client, position, orientation, floor=floor)
        drawn = world.camera.capture(world.client, position, orientation, floor=floor)
        for image in ("rgb", "depth", "segmentation"):
            assert np.array_equal(getattr(culled, image), getattr(drawn, image))
    assert min(left_out) < max(left_out)  # postures that hide more or less of the arm
    ahead = position + Rotation.from_quat(orientation).apply([1.0, 0.0, 0.0])
    behind = position - Rotation.from_quat(orientation).apply([1.0, 0.0, 0.0])
    corners = np.array([[dx, dy, dz] for dx in (-0.05, 0.05) for dy in (-0.05, 0.05) for dz in (-0.05, 0.05)])
    assert world.camera.may_see(position, orientation, ahead + corners)
    assert not world.camera.may_see(position, orientation, behind + corners)


@pytest.mark.parametrize("preset", ["drawer", "lever_door"])
def test_the_floor_the_camera_draws_is_the_floor_the_renderer_draws(world_of, preset):
    """The camera draws the ground by casting rays, not by TinyRenderer: the same pixels, colours and
    segmentation but for a few pixels on the squares' edges, and depth within the renderer's float32 buffer."""
    world = world_of(preset)
    robot, floor = world.robot, world.stage.floor
    for yaw in (0.0, 0.4, -0.5):
        robot.reset((robot.base_pose[0], robot.base_pose[1], robot.base_pose[2] + yaw), tuple(robot.posture("stow")))
        position, orientation = robot.link_pose(robot.camera_link)
        rendered = world.camera.capture(world.client, position, orientation)
        drawn = world.camera.capture(world.client, position, orientation, floor=floor)
        ground = rendered.segmentation == floor.body
        assert ground.sum() > 0.2 * ground.size  # the ground fills much of a look
        assert np.array_equal(drawn.segmentation, rendered.segmentation)
        assert np.any(drawn.rgb != rendered.rgb, axis=-1).sum() <= 10
        assert np.abs(drawn.depth - rendered.depth).max() < 2e-4
        assert len(np.unique(drawn.rgb[ground], axis=0)) == 2  # two colours of squares, evenly lit


@pytest.mark.parametrize("preset", ["drawer", "fridge", "knob_cabinet"])
def test_the_stowed_arm_is_out_of_the_head_cameras_view(world_of, preset):
    """Perception looks with the arm stowed: no pixel of the robot shows, and the camera draws none of its
    meshes, with the joints anywhere within the tolerance a look accepts as stowed (0.02 rad)."""
    world = world_of(preset)
    robot, rng = world.robot, np.random.default_rng(5)
    for _ in range(8):
        robot.reset(tuple(robot.base_pose), tuple(robot.posture("stow") + rng.uniform(-0.025, 0.025, 7)))
        position, orientation = robot.link_pose(robot.camera_link)
        assert len(world._robot_meshes_out_of_view(position, orientation)) == len(robot.meshes)
        assert not world.camera_frame().body_mask(robot.body).any()


def test_only_links_drawn_as_one_obj_mesh_get_an_outline_to_be_left_out_by():
    import pybullet_data

    from handlebt.sim.bullet import connect, p
    from handlebt.sim.visual_meshes import visual_meshes

    data, client = Path(pybullet_data.getDataPath()), connect()
    try:
        shapes = [p.createVisualShape(p.GEOM_MESH, fileName=str(data / "cube.obj"), meshScale=[0.1, 0.2, 0.3],
                                      physicsClientId=client),
                  p.createVisualShape(p.GEOM_MESH, fileName=str(data / "kiva_shelf/meshes/pod_lowres.stl"),
                                      physicsClientId=client),
                  p.createVisualShape(p.GEOM_BOX, halfExtents=[0.1, 0.1, 0.1], physicsClientId=client)]
        links = len(shapes)
        body = p.createMultiBody(0, -1, -1, linkMasses=[0] * links, linkCollisionShapeIndices=[-1] * links,
                                 linkVisualShapeIndices=shapes, linkPositions=[[0, 0, 1], [0, 1, 0], [1, 0, 0]],
                                 linkOrientations=[[0, 0, 0, 1]] * links,
                                 linkInertialFramePositions=[[0, 0, 0]] * links,
                                 linkInertialFrameOrientations=[[0, 0, 0, 1]] * links, linkParentIndices=[0] * links,
                                 linkJointTypes=[p.JOINT_FIXED] * links, linkJointAxis=[[0, 0, 1]] * links,
                                 physicsClientId=client)
        (cube,) = visual_meshes(body, client)  # the STL mesh and the box are always drawn
        assert cube.link == 0
        assert len(cube.outline) == 8  # the scaled cube's corners
        assert np.allclose(cube.outline.min(axis=0), [-0.05, -0.1, -0.15])
        assert np.allclose(cube.outline.max(axis=0), [0.05, 0.1, 0.15])
    finally:
        p.disconnect(client)


def test_out_of_reach_targets_fail_ik_clearly(world_of):
    world = world_of("drawer")
    _, orientation = world.robot.ee_pose()
    solution = world.robot.solve_ik([2.0, 0.0, 0.9], orientation)
    assert not solution.ok
    assert solution.position_error > 0.5


def test_a_cabinet_has_several_handles_and_visual_only_knobs_and_levers(world_of):
    world = world_of("cabinet", drawers=3, decoys=2)
    assert len(world.articulations) == 3
    assert [d.handle_class for d in world.scene.decoys] == ["knob", "lever"]
    world.robot.reset(tuple(world.robot.base_pose), (0.0, -1.2, 0.0, -2.9, 0.0, 1.8, 0.785))  # stowed
    frame = world.camera_frame()
    for decoy in world.scene.decoys:
        assert frame.link_mask(world.scene.body, decoy.link).sum() > 10
    heights = [world.handle_box(a).centre[2] for a in world.articulations]
    assert heights == sorted(heights, reverse=True)
    result = scripted_open(world)
    assert result.opened >= 0.25
    assert all(world.opening(a) < 0.01 for a in world.articulations if a is not world.target)


@pytest.mark.slow  # 18 s: two processes of the CLI; the step-by-step trace test below checks the same quickly
def test_a_world_built_after_others_in_the_same_process_runs_as_a_fresh_one():
    """Worlds reuse their process's physics client and kinematic model; an episode must not notice."""
    import json
    import subprocess
    import sys

    def episodes(*args: str) -> list[dict]:
        done = subprocess.run([sys.executable, "-m", "handlebt", "run", "open_fridge", "--json", "--no-record",
                               "--set", "model=null", *args], capture_output=True, text=True, timeout=300)
        found = json.loads(done.stdout)["episodes"]
        for episode in found:
            episode.pop("wall_time")
        return found

    after_others = episodes("--seed", "11", "--episodes", "3")[-1]  # the third world of its process
    fresh = episodes("--seed", "13", "--episodes", "1")[0]
    assert after_others == fresh


_STEP_TRACE = """
import hashlib
import handlebt.sim.world
from handlebt.sim.bullet import p
from handlebt.sim.self_calibration import camera_correction
from handlebt.sim.sensors import REALISTIC

camera_correction(handlebt.sim.world.SimWorld, REALISTIC)  # the robot's camera calibration, once per process,
# before anything is traced: its steps are its own world's, whatever history comes after

trace, _step = hashlib.sha1(), handlebt.sim.world.SimWorld.step

def _traced(world):
    _step(world)
    for body in (world.robot.body, world.scene.body):
        for state in p.getJointStates(body, range(p.getNumJoints(body, physicsClientId=world.client)),
                                      physicsClientId=world.client):
            trace.update(repr(state).encode())

handlebt.sim.world.SimWorld.step = _traced
"""  # a subprocess script's prelude: `trace` hashes every joint of the robot and the scene at every step

_TRACE = _STEP_TRACE + """
import sys
from handlebt.executive.bench.scripted import scripted_open, scripted_skills
from handlebt.sim.world import build_world

for preset, seed in (arg.split(":") for arg in sys.argv[1:]):
    world, trace = build_world({"preset": preset}, int(seed)), hashlib.sha1()
    scripted_open(world)
    world.close()
print(trace.hexdigest())
"""


def test_a_world_on_a_stage_another_scene_used_steps_exactly_as_on_a_new_stage():
    """The robot stays loaded between worlds; every joint of a fridge episode after a lever door and a drawer
    episode in the same process matches, step by step, the same episode in a new process."""
    import subprocess
    import sys

    def last_trace(*episodes: str) -> str:
        done = subprocess.run([sys.executable, "-c", _TRACE, *episodes], capture_output=True, text=True,
                              timeout=300, check=True)
        return done.stdout.strip()

    assert last_trace("lever_door:5", "drawer:7", "fridge:13") == last_trace("fridge:13")


_LEVER_MODEL = """format: handlebt.grasp_model/1
handle_class: lever
frame: handle
mean: [-0.005224, 0.000927, 0.001961]
covariance:
- [0.000216824, -8.2042e-05, 5.654e-06]
- [-8.2042e-05, 0.001763816, 5.3239e-05]
- [5.654e-06, 5.3239e-05, 0.000186116]
weights: {grasp+pull: 5.0, grasp: 3.0, fail: 1.0}
samples: 100
outcomes: {grasp+pull: 19, grasp: 9, fail: 72}
floor: 0.002
rounds: 1
"""

_HISTORY_THEN_LEVER = _STEP_TRACE + """
import random, sys, torch
from handlebt.executive.bench import faults, paper
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.core.runner import run_episode
from handlebt.executive.simulation import simulated_world

torch.set_num_threads(1)
model, history = sys.argv[1], int(sys.argv[2])
lever = load_tree(paper.TREE, overrides={"model": model, "min_samples": "1", "spread": "1.0", "detector": "cnn"})
uniform = load_tree(paper.TREE, overrides={"model": "null", "min_samples": "1", "spread": "1.0", "detector": "cnn"})
drawer = load_tree(faults.TREE)
picks = random.Random(2)
for _ in range(history):
    if picks.random() < 0.5:
        seed = picks.randrange(5000, 7000)
        preset = picks.choice(["knob_cabinet", "fridge", "drawer", "lever_door"])
        run_episode(uniform, seed, simulated_world, scene_override={"preset": preset})
    else:
        seed = picks.randrange(200000, 200100)
        fault = picks.choice([None, {"detector_miss": 0.3}, {"false_positives": 1}])
        run_episode(drawer, seed, simulated_world, faults=fault)
trace = hashlib.sha1()
episode = run_episode(lever, 200012, simulated_world, scene_override={"preset": "lever_door"})
print(episode.report.outcome, trace.hexdigest())
"""


@pytest.mark.slow
def test_a_lever_episode_after_eight_trees_of_every_kind_steps_exactly_as_on_a_new_stage(tmp_path):
    """Bullet keeps its broadphase pairs in the order past motions left them: without sorting them, this
    lever episode (a learned model, the CNN detector) opened after this history and not on a new stage."""
    import subprocess
    import sys

    model = tmp_path / "lever.yaml"
    model.write_text(_LEVER_MODEL)

    def lever_after(history: int) -> str:
        done = subprocess.run([sys.executable, "-c", _HISTORY_THEN_LEVER, str(model), str(history)],
                              capture_output=True, text=True, timeout=600, check=True)
        return done.stdout.strip()

    assert lever_after(8) == lever_after(0)


def test_a_world_on_a_reused_stage_numbers_its_bodies_as_a_new_stage_does(world_of):
    """A new stage loads the robot, the ground, then the scene; a reused one must hand out the same ids (a
    recording, or anything else keyed by body, then reads the same whatever ran before)."""
    world_of("cabinet", drawers=2).close()
    world = world_of("fridge", seed=4)
    assert (world.robot.body, world.ground, world.scene.body) == (0, 1, 2)


def test_a_stage_retires_after_its_share_of_worlds_and_the_next_world_gets_a_new_one(world_of, monkeypatch):
    """PyBullet frees what a removed body left in its renderer and shape tables only when the client goes
    (~70 kB a world, 70 MB over a thousand episodes): a stage serves STAGE_WORLDS worlds, then is disconnected."""
    from handlebt.sim import stage
    from handlebt.sim.bullet import p

    first = world_of("drawer", seed=0)
    monkeypatch.setattr(stage, "STAGE_WORLDS", first.stage.worlds + 3)
    stages = [first.stage]
    first.close()
    for seed in range(1, 5):
        world = world_of("drawer", seed=seed)
        stages.append(world.stage)
        world.close()
    assert stages[0] is stages[1] is stages[2]
    assert stages[3] is not stages[2] and stages[3] is stages[4]  # a new stage (PyBullet may reuse the client's id)
    assert p.isConnected(stages[3].client)


def test_a_reused_stage_hands_its_next_world_no_contact_and_no_effort_of_the_last(world_of, monkeypatch):
    """Bullet warm-starts each contact from the impulses it kept for the pair: a world on a reused stage must
    begin, as on a new one, with no contact and no measured effort left by the episode before it."""
    from handlebt.sim import stage
    from handlebt.sim.bullet import p

    monkeypatch.setattr(stage, "STAGE_WORLDS", 10**6)  # this stage is reused, however many worlds it served

    last = world_of("drawer", seed=3)
    for _ in range(30):  # the chassis settles on the ground, the motors hold the arm
        last.step()
    assert p.getContactPoints(physicsClientId=last.client)
    client = last.client
    last.close()

    world = world_of("fridge", seed=4)
    assert world.client == client  # the stage was reused
    assert p.getContactPoints(physicsClientId=world.client) == ()
    world.use_sensors(IDEAL)  # the efforts themselves, not a real wrist sensor's offset
    senses = world.robot_interface()
    assert not senses.wrist_wrench().any() and not senses.arm_efforts().any() and not senses.finger_efforts().any()
    world.step()
    assert senses.arm_efforts().any()  # measured from the first step on


@pytest.mark.parametrize("preset", ["drawer", "fridge"])
def test_the_speed_baseline_opens_what_the_tree_opens_from_where_the_robot_starts(preset):
    """``bench speed`` times the tree against the skills' motions run as a plain script: in the realistic world
    the robot starts up to 1.2 m away, so the script must drive in as the approach skill does, or it times out
    reaching for a handle out of reach (what the shortest script, ``scripted_open``, does there)."""
    scene, seed = {"preset": preset}, 2  # a scene whose handle is out of the arm's reach from where the robot starts
    shortest, world = build_world(scene, seed), build_world(scene, seed)
    try:
        assert scripted_open(shortest).failed_at == "pre_grasp"
        result = scripted_skills(world)
    finally:
        shortest.close()
        world.close()
    assert result.failed_at == "" and result.held_after_pull
    assert result.opened >= (0.25 if preset == "drawer" else np.radians(60))


def test_the_speed_baseline_refuses_a_handle_its_skills_do_not_open():
    world = build_world({"preset": "knob_cabinet"}, 0)
    try:
        with pytest.raises(ValueError, match="bar handle, not a knob"):
            scripted_skills(world)
    finally:
        world.close()
