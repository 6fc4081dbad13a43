"""A user opens drawers and doors whose motion the robot misjudged: the compliant pull follows what the handle
allows, and re-estimates the drawer's line or the door's hinge from its own hand's path; the stiff pull, the
baseline, fights the mechanism along the wrong estimate. A door that opens away is cracked open by its handle and
pushed open by its panel, the camera checking how far."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from handlebt.behaviours.compliance import REFIT_AFTER, ArticulationTracker
from handlebt.behaviours.contact import ContactWatch, GuardedMove
from handlebt.behaviours.grasping import DRAWN_BEHIND, ready_clear_of
from handlebt.behaviours.motions import MotionState
from handlebt.behaviours.pushing import PushPlan, door_seen
from handlebt.executive.cli import main
from handlebt.models.articulation import ArticulationModel, misestimated
from handlebt.models.task import ArticulationKind


def test_a_drawer_pulled_off_its_estimated_axis_is_refitted_to_the_line_its_handle_takes():
    wrong = ArticulationModel(ArticulationKind.DRAWER, axis=np.array([np.cos(0.2), np.sin(0.2), 0.0]))
    start = np.array([1.0, 0.0, 0.9])
    tracker = ArticulationTracker(wrong, start)
    for step in range(1, 61):  # the handle comes straight out along -x, 5 mm a step, whatever the estimate said
        tracker.update(start + np.array([0.005 * step, 0.0, 0.0]))
    assert tracker.refits > 0
    assert tracker.model.axis == pytest.approx([1.0, 0.0, 0.0], abs=1e-3)
    assert tracker.opened(start + np.array([0.3, 0.0, 0.0])) == pytest.approx(0.3, abs=1e-3)
    assert tracker.curved is None


def test_a_door_whose_hinge_was_misplaced_is_refitted_to_the_circle_its_handle_takes():
    hinge, radius = np.array([0.5, 0.5, 0.9]), 0.5
    estimate = ArticulationModel(ArticulationKind.DOOR, hinge_point=hinge + np.array([0.05, -0.04, 0.0]),
                                 hinge_axis=np.array([0.0, 0.0, 1.0]), radius=0.45)
    start = hinge + np.array([0.0, -radius, 0.0])
    tracker = ArticulationTracker(estimate, start)
    for angle in np.radians(np.linspace(0.2, 60.0, 300)):  # 60 deg in 5 s, a point each control step (60 Hz)
        tracker.update(hinge + radius * np.array([np.sin(angle), -np.cos(angle), 0.0]))
    assert tracker.model.hinge_point[:2] == pytest.approx(hinge[:2], abs=0.01)
    assert tracker.model.radius == pytest.approx(radius, abs=0.01)
    assert np.degrees(tracker.opened(hinge + radius * np.array([np.sin(1.0), -np.cos(1.0), 0.0]))) == pytest.approx(
        np.degrees(1.0), abs=1.0)


def test_a_short_path_says_too_little_to_replace_perceptions_estimate():
    estimate = ArticulationModel(ArticulationKind.DRAWER, axis=np.array([1.0, 0.0, 0.0]))
    tracker = ArticulationTracker(estimate, np.zeros(3))
    for step in range(1, 20):
        tracker.update(np.array([0.0, 0.9 * REFIT_AFTER * step / 20, 0.0]))  # sideways, but less than REFIT_AFTER
    assert tracker.refits == 0 and tracker.model is estimate


def test_the_estimate_faults_make_perceptions_estimate_wrong_by_the_stated_spread():
    rng = np.random.default_rng(0)
    drawer = ArticulationModel(ArticulationKind.DRAWER, axis=np.array([1.0, 0.0, 0.0]))
    turns = [np.degrees(np.arctan2(m.axis[1], m.axis[0]))
             for m in (misestimated(drawer, np.zeros(3), 0.0, np.radians(10.0), rng) for _ in range(400))]
    assert np.std(turns) == pytest.approx(10.0, rel=0.15)
    door = ArticulationModel(ArticulationKind.DOOR, hinge_point=np.zeros(3), hinge_axis=np.array([0.0, 0.0, 1.0]),
                             radius=0.5)
    moved = misestimated(door, np.array([0.0, -0.5, 0.0]), 0.05, 0.0, rng)
    assert moved.hinge_point[2] == 0.0 and np.all(moved.hinge_axis == door.hinge_axis)
    assert moved.radius == pytest.approx(np.linalg.norm(moved.hinge_point[:2] - [0.0, -0.5]))
    assert "(injected)" in moved.evidence
    assert misestimated(door, np.zeros(3), 0.0, 0.0, rng) is door  # no fault set: nothing drawn, nothing changed


MODELS = Path(__file__).parent / "grasp_models"
"""Grasp models once shipped (fitted at 0662379), kept for the scenes below: each scene's story depends on where its
grasp is sampled, and the shipped models are refitted as the skills change."""


def run_drawer(capsys, *extra: str) -> dict:
    code = main(["run", "open_drawer", "--seed", "0", "--no-record", "--json", "--inject", "axis_error=15",
                 "--set", f"model={MODELS / 'horizontal_bar-0662379.yaml'}", *extra])
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    return {"code": code, **episode}


def test_a_drawer_whose_axis_the_robot_misjudges_opens_compliantly_where_the_stiff_pull_slips(capsys):
    compliant = run_drawer(capsys)
    stiff = run_drawer(capsys, "--set", "control=stiff")
    assert compliant["code"] == 0 and compliant["grasps"][0]["outcome"] == "grasp+pull"  # the referee's verdict
    assert compliant["openings"]["drawer"] >= 0.25
    assert stiff["code"] == 1 and stiff["failure"]["reason"] == "slipped"  # it dragged the handle out of the fingers
    # each attempt's peak contact force with the furniture (the referee's): the stiff pull fights the runners
    assert max(g["peak_force"] for g in compliant["grasps"]) < min(g["peak_force"] for g in stiff["grasps"])


@pytest.fixture
def pushed_robot(monkeypatch):
    """A robot on the real simulator, arm held in its ready posture, that the test pushes on one of its links
    (``push["force"]``: a force, or a function of the link's position that gives one)."""
    from handlebt.sim import world as world_module
    from handlebt.sim.world import build_world

    world = build_world({"preset": "drawer", "randomize": False, "distance": 1.5}, 0)
    push = {"link": world.robot.ee_link, "force": np.zeros(3)}
    step = world_module.p.stepSimulation

    def pushed_step(**kwargs):
        position = world_module.p.getLinkState(world.robot.body, push["link"], physicsClientId=world.client)[0]
        force = push["force"](np.asarray(position)) if callable(push["force"]) else push["force"]
        world_module.p.applyExternalForce(world.robot.body, push["link"], force.tolist(), position,
                                          world_module.p.WORLD_FRAME, physicsClientId=world.client)
        return step(**kwargs)

    monkeypatch.setattr(world_module.p, "stepSimulation", pushed_step)
    robot = world.robot_interface()
    robot.command_arm(robot.posture("ready"))
    for _ in range(60):
        world.step()
    yield world, robot, push
    world.close()


def test_the_arm_feels_a_push_on_its_forearm_but_not_one_its_wrist_sensor_accounts_for(pushed_robot):
    world, robot, push = pushed_robot
    watch = ContactWatch(robot, robot.wrist_wrench())
    push["force"] = np.array([-40.0, 0.0, -40.0])  # a handle pulling the hand: the wrist reads it
    for _ in range(60):
        world.step()
        assert watch.touched() is None
    assert np.max(np.abs(watch.residual())) < 5.0  # N·m: the model accounts for it
    push["force"] = np.array([0.0, 150.0, 0.0])  # a forearm pressed sideways into a door frame
    push["link"] = world.robot.link_index["panda_link5"]
    felt = None
    for _ in range(30):
        world.step()
        felt = felt or watch.touched()
    assert felt is not None and felt.residual == pytest.approx(watch.residual()[felt.joint - 1], rel=0.2)
    assert "something touches the arm" in felt.why


def test_a_door_that_opens_away_is_cracked_by_its_lever_then_pushed_open_by_its_panel(capsys):
    # this seed's door opens away, and is wide: its hinge was outside the camera's view, estimated 16 cm short
    code = main(["run", "open_lever_door", "--seed", "100008", "--scene-set", "swing=push", "--no-record", "--json"])
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    assert episode["events"][0].startswith("pull: timeout")  # pulled first: it will not come toward the robot
    assert code == 0 and episode["grasps"][-1]["judged"] == "grasp+pull"  # the robot's verdict ...
    assert episode["openings"]["door"] >= np.radians(60.0)  # ... and the referee's
    assert episode["grasps"][-1]["outcome"] == "grasp+pull"


def test_a_lever_that_slips_from_a_door_coming_toward_the_robot_is_grasped_again_not_pushed_shut(capsys):
    # this seed's first pull loses the lever with the door 4 deg open toward the robot: the push the other way that
    # followed any failed pull drove the door shut into its frame with 261 N, and the hand backed out from under
    # the lever as it sprang up (429 N once the push was left out)
    code = main(["run", "open_lever_door", "--seed", "100004", "--no-record", "--json",
                 "--set", f"model={MODELS / 'lever-0662379.yaml'}"])
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    [failed] = episode["events"]  # nothing failed but the first pull ...
    assert failed.startswith("pull: slipped")
    assert code == 0 and [g["outcome"] for g in episode["grasps"]] == ["grasp", "grasp+pull"]  # held again, pulled open
    assert max(g["peak_force"] for g in episode["grasps"]) < 80.0


def test_a_hand_holding_a_pressed_lever_yields_up_and_down_as_it_yields_across_and_does_not_rattle_it(capsys):
    # on this seed the lever rattled between the fingers through the pull, their sides pressed along its length with
    # up to 120 N, while the hand yielded across the pull at once and vertically only as its adaptive gain grew
    code = main(["run", "open_lever_door", "--seed", "100034", "--no-record", "--json"])
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    assert code == 0 and [g["outcome"] for g in episode["grasps"]] == ["grasp+pull"]
    assert episode["grasps"][0]["peak_force"] < 80.0


def test_a_hand_whose_lever_slipped_as_it_was_pressed_rises_off_it_only_until_it_is_held_down(capsys):
    # this door opens away; its lever slips out of the fingers as it is pressed and springs back to its rest with a
    # finger under it: the back-off's rise pressed that finger into the lever with 56-76 N until it timed out (8 s)
    code = main(["run", "open_lever_door", "--seed", "100079", "--scene-set", "swing=push", "--no-record", "--json",
                 "--set", f"model={MODELS / 'lever-0662379.yaml'}"])
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    assert episode["events"][0].startswith("press_lever: slipped")
    assert not any(event.startswith("retreat:") for event in episode["events"])  # it rose, stopped, backed out
    assert code == 0 and episode["openings"]["door"] >= np.radians(60.0)


def test_a_fridge_held_shut_by_its_gasket_is_pulled_through_it_and_not_much_harder(capsys):
    code = main(["run", "open_fridge", "--seed", "100000", "--scene-set", "gasket_force=35", "--no-record", "--json"])
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    opening = next(g for g in episode["grasps"] if g["outcome"] == "grasp+pull")
    assert code == 0
    # the referee's account: what the door needed (its gasket at the handle, and its hinge's friction and closing
    # torque), and what the pull that opened it pressed with: at least that, and within 15 N of it
    assert opening["needed_force"] >= 35.0
    assert opening["needed_force"] <= opening["peak_force"] <= opening["needed_force"] + 15.0


def test_a_robot_that_drives_up_to_a_fridge_draws_its_hand_in_first_and_does_not_strike_the_bar(capsys):
    # this seed stands the robot close: driving up with the hand in its ready posture, the open fingers struck
    # the fridge's bar with 634 N before any pull
    code = main(["run", "open_fridge", "--seed", "100035", "--no-record", "--json"])
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    assert code == 0
    assert max(g["peak_force"] for g in episode["grasps"]) < 80.0


def panel_plan() -> PushPlan:
    """A door closed along +y from a hinge at the origin, the robot on its -x side, opening away about +z."""
    return PushPlan(base=np.array([-0.6, 0.2, 0.0]), hinge=np.zeros(3), axis=np.array([0.0, 0.0, -1.0]),
                    closed=np.array([0.0, 1.0, 0.0]), radius=0.2, height=1.0, start=0.0, goal=np.radians(80.0),
                    handle=np.array([-0.05, 0.55, 1.0]), wall=np.array([0.0, 0.3, 1.0]))


def seen_room(angle: float, rng: np.random.Generator) -> np.ndarray:
    """Depth points of that room with the door open ``angle``: its panel (front face), the wall beside the doorway
    and the doorway's side at the hinge, each with a few millimetres of noise."""
    along = rng.uniform(0.0, 0.6, 3000)
    heights = rng.uniform(0.1, 1.9, 3000)
    panel = np.stack([along * np.sin(angle), along * np.cos(angle), heights], axis=1)
    wall = np.stack([np.zeros(2000), rng.uniform(-1.0, -0.01, 2000), rng.uniform(0.1, 1.9, 2000)], axis=1)
    jamb = np.stack([rng.uniform(0.0, 0.12, 1000), np.full(1000, -0.003), rng.uniform(0.1, 1.9, 1000)], axis=1)
    points = np.concatenate([panel, wall, jamb])
    return points + rng.normal(0.0, 0.003, points.shape)


def test_the_camera_sees_how_far_a_pushed_door_is_open_and_where_its_hinge_is():
    rng = np.random.default_rng(0)
    plan = panel_plan()
    for degrees in (30.0, 55.0, 80.0, 100.0):  # past 90 deg, beside the doorway's side
        angle = np.radians(degrees)
        hand = np.array([0.25 * np.sin(angle) - 0.01, 0.25 * np.cos(angle), 1.0])  # its fingertips on the panel
        seen = door_seen(seen_room(angle, rng), plan, hand)
        assert seen is not None and abs(np.degrees(seen.angle) - degrees) < 2.0
        assert np.linalg.norm(seen.hinge[:2]) < 0.03
    # a hand that is nowhere near the line fitted: what the camera saw is not the panel it pushes
    assert door_seen(seen_room(np.radians(55.0), rng), plan, np.array([0.3, 0.0, 1.0])) is None
    # a door still shut shows no panel past the doorway
    assert door_seen(seen_room(0.0, rng), plan, np.array([-0.01, 0.25, 1.0])) is None


def test_a_guarded_move_in_stops_where_the_hand_is_pressed_back(pushed_robot):
    world, robot, push = pushed_robot
    start, orientation = robot.ee_pose()
    goal = start + np.array([0.08, 0.0, 0.0])

    def move_in(pressed_back: float) -> GuardedMove:
        robot.command_arm(robot.posture("ready"))
        push["force"] = np.zeros(3)
        for _ in range(60):
            world.step()
        move = GuardedMove(robot, goal, orientation, robot.wrist_wrench(), speed=0.1)
        push["force"] = np.array([-pressed_back, 0.0, 0.0])
        while move.step() == MotionState.RUNNING:
            world.step()
        return move

    free = move_in(0.0)
    assert free.state == MotionState.DONE and not free.touched
    assert np.linalg.norm(robot.ee_pose()[0] - goal) < 0.005  # all the way in
    held_up = move_in(40.0)  # the fingertips on a panel: 40 N pressing the hand back
    assert held_up.state == MotionState.DONE and held_up.touched
    assert np.linalg.norm(robot.ee_pose()[0] - goal) > 0.05  # it stopped where it was pressed back


def test_a_hand_that_meets_something_rigid_rests_on_it_before_the_fingers_close(pushed_robot):
    # a stiff surface 7 cm in, 1 cm short of the move's goal (where a palm meets a knob): what closes the fingers
    # next holds the hand where the move left it, so the move must not leave it pressing
    world, robot, push = pushed_robot
    start, orientation = robot.ee_pose()
    goal, wall, stiffness = start + np.array([0.08, 0.0, 0.0]), start[0] + 0.07, 3e4  # N/m
    felt: list[float] = []

    def surface(position: np.ndarray) -> np.ndarray:
        felt.append(stiffness * max(0.0, float(position[0]) - wall))
        return np.array([-felt[-1], 0.0, 0.0])

    push["force"] = surface
    move = GuardedMove(robot, goal, orientation, robot.wrist_wrench(), speed=0.1)
    while move.step() == MotionState.RUNNING:
        world.step()
    assert move.touched and felt[-1] < 8.0  # resting on it as the move ends (N)
    assert max(felt) < 40.0  # and it met it slowly


def test_a_robot_standing_near_a_knob_swings_its_arm_to_ready_without_striking_it(capsys):
    # this scene's robot starts so near the cabinet that its ready posture ends with the fingertips 4 cm from the
    # knob: swinging there from the stowed posture, the hand struck the knob with 155 N on its way
    from handlebt.sim.world import build_world

    world = build_world({"preset": "knob_cabinet"}, 100011)
    try:
        robot, box = world.robot_interface(), world.handle_box(world.target)  # the true knob: the test's own view
        out, ready = box.rotation[:, 0], robot.posture("ready")
        out = out if (np.append(robot.base_pose[:2], box.centre[2]) - box.centre) @ out > 0 else -out  # toward it
        reach = 0.10 + DRAWN_BEHIND  # the approach's pre-grasp standoff, and the margin behind it
        assert (robot.forward_kinematics(ready)[0] - box.centre) @ out < reach - 0.05
        clear = ready_clear_of(robot, ready, box.centre, out, 0.10)
        assert (robot.forward_kinematics(clear)[0] - box.centre) @ out == pytest.approx(reach, abs=0.005)
    finally:
        world.close()
    assert main(["run", "open_knob_cabinet", "--seed", "100011", "--json", "--no-record"]) == 0
    first = json.loads(capsys.readouterr().out)["episodes"][0]["grasps"][0]
    assert first["outcome"] == "grasp+pull" and first["peak_force"] < 40.0  # the referee's contact force, N


def test_a_palm_that_meets_a_knob_rests_on_it_while_the_fingers_close(capsys):
    # on this scene the approach's palm met the knob at 3.5 cm/s with 51 N, and the close, holding the hand where it
    # touched, pressed the knob with up to 88 N; the move in now slows for its last centimetre and eases back
    assert main(["run", "open_knob_cabinet", "--seed", "100005", "--json", "--no-record"]) == 0
    first = json.loads(capsys.readouterr().out)["episodes"][0]["grasps"][0]
    assert first["outcome"] == "grasp+pull" and first["peak_force"] < 45.0  # the referee's contact force, N


def test_a_grasp_sampled_off_the_bars_middle_is_squeezed_by_both_fingers(capsys):
    # this scene's learned model samples a grasp 10 mm above the bar's middle: one finger reached the end of its
    # travel before the bar bore on it, the squeeze pressed the bar with the other alone, and the arm held the
    # difference through the pull (54 N at its peak); the hand now moves over the bar by its fingers' encoders
    assert main(["run", "open_drawer", "--seed", "100033", "--json", "--no-record"]) == 0
    first = json.loads(capsys.readouterr().out)["episodes"][0]["grasps"][0]
    assert first["outcome"] == "grasp+pull" and first["peak_force"] < 35.0  # the referee's contact force, N


def test_a_squeeze_the_wrist_feels_pressing_the_handle_opens_the_fingers_and_fails_missed(write_tree, capsys):
    # a squeeze limit below what any squeeze presses with: the first step of the squeeze trips it
    tree = write_tree("""
        scene: {preset: drawer}
        root:
          sequence:
            children:
              - detect_handle: {}
              - select_handle: {policy: nearest}
              - sample_grasp: {}
              - approach: {}
              - grasp: {squeeze_limit: 1.0}
    """)
    assert main(["run", str(tree), "--seed", "100000", "--json", "--no-record"]) == 1
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    assert episode["failure"]["reason"] == "missed"
    assert "the wrist felt" in episode["failure"]["message"] and "limit 1" in episode["failure"]["message"]
    # the fingers let go at once: the referee's peak force is that of the close, well under a full squeeze's
    assert episode["grasps"][0]["peak_force"] < 30.0 and episode["opened"] < 0.01


def test_a_grasp_whose_fingers_slip_round_the_bar_and_press_it_into_its_drawer_lets_go_and_the_retry_opens_it(capsys):
    # on this scene the first grasp's squeeze pressed the bar into its drawer, its force jumping from 32 to 101 N
    # as a finger slipped round the bar: the guard now opens the fingers at the step it feels it
    assert main(["run", "open_drawer", "--seed", "100006", "--json", "--no-record"]) == 0
    episode = json.loads(capsys.readouterr().out)["episodes"][0]
    assert episode["events"][0].startswith("grasp: missed: squeeze:")
    assert max(g["peak_force"] for g in episode["grasps"]) < 90.0
