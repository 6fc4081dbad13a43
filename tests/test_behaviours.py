"""A user composes the handle-opening behaviours into small trees and runs them on the real simulator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.simulation import simulated_world
from handlebt.models.handle import json_form
from handlebt.sim.robot import STOW_POSE
from handlebt.sim.world import build_world

FIXED_DRAWER = "{preset: drawer, randomize: false}"


def run_watching(path, seed=0, **kwargs):
    """Run a tree on the simulator; return its result and what the last tick saw (blackboard, world probes)."""
    seen = {"hand_path": []}

    class Watch(Observer):
        def tick(self, info: TickInfo) -> None:
            world = info.world
            seen["hand_path"].append(world.robot.ee_pose()[0].copy())
            blackboard = {key: json_form(value) for key, value in info.ctx.blackboard.items().items()}  # as recorded
            seen.update(blackboard=blackboard, base=world.robot.base_pose.copy(),
                        arm=world.robot.arm_positions.copy(), hand=world.robot.ee_pose()[0].copy(),
                        truth={a.name: world.handle_box(a) for a in world.articulations},
                        hinges={a.name: a.hinge_point_world for a in world.articulations},
                        openings=world.openings())
            if "handle" in blackboard:  # ground truth, as the referee has it: what the chosen handle is on
                owner = world.referee.aimed_at(np.array(blackboard["handle"]["box"]["centre"]))
                seen["handle_owner"] = owner.name if owner else None

    result = run_episode(load_tree(path), seed, simulated_world, observers=(Watch(),), **kwargs)
    return result, seen


@pytest.mark.parametrize(("sensors", "within_mm", "within_deg"), [("ideal", 4, 3), ("realistic", 15, 5)])
@pytest.mark.parametrize("detector", ["cnn", "oracle"])
@pytest.mark.parametrize(("preset", "handle_class", "owner"), [("drawer", "horizontal_bar", "drawer"),
                                                              ("fridge", "vertical_bar", "door")])
def test_detect_handle_places_a_3d_box_on_the_true_handle(write_tree, preset, handle_class, owner, detector, sensors,
                                                          within_mm, within_deg):
    """Exact senses place the box within millimetres; a real camera's noise, holes and its calibration's few
    millimetres of error (the robot has not moved yet: its odometry is the world's) within 1.5 cm (most of it along
    a vertical bar, whose ends the camera's holes and jitter blur)."""
    path = write_tree(f"""
        scene: {{preset: {preset}, randomize: false, start_dx: 0.05, start_dy: -0.05, start_yaw: 5}}
        sensors: {{profile: {sensors}}}
        root: {{detect_handle: {{detector: {detector}}}}}
    """)
    result, seen = run_watching(path, seed=5)
    assert result.status == "SUCCESS"
    truth = seen["truth"][owner]
    on_owner = [d for d in seen["blackboard"]["detections"]
                if np.linalg.norm(np.array(d["box"]["centre"]) - truth.centre) < 0.05]
    (detection,) = on_owner  # one detection on the handle (a learned detector may see other things too)
    assert detection["class"] == handle_class
    opens = detection["opens"]  # what the robot estimates it belongs to, from the panel it sees
    assert opens["kind"] == owner
    if owner == "door":  # the hinge at the panel's far edge, where it truly is
        assert np.linalg.norm(np.array(opens["hinge_point"])[:2] - seen["hinges"]["door"][:2]) < 0.03
    centre = np.array(detection["box"]["centre"])
    rotation = np.array(detection["box"]["rotation"])
    assert np.linalg.norm(centre - truth.centre) < within_mm / 1000  # one-view bias toward the camera corrected
    assert np.degrees(np.arccos(np.clip(np.diag(rotation.T @ truth.rotation), -1, 1))).max() < within_deg
    assert detection["box"]["half_extents"][1] == pytest.approx(truth.half_extents[1], abs=0.01)
    u0, v0, u1, v1 = detection["box2d"]
    assert 0 <= u0 < u1 <= 320 and 0 <= v0 < v1 <= 240


def test_detect_handle_stows_the_arm_first_so_it_does_not_hide_the_handle(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root:
          sequence: [{{move_arm: {{posture: ready}}}}, {{detect_handle: {{}}}}]
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS"
    assert np.allclose(seen["arm"], STOW_POSE, atol=0.03)


def test_nothing_to_detect_fails_with_a_typed_reason(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root:
          sequence: [{{move_base: {{turn: 180, speed: 1.0}}}}, {{detect_handle: {{}}}}]
    """)
    result, _ = run_watching(path)
    assert result.status == "FAILURE"
    assert result.failure["reason"] == "no_detection" and result.failure["node"] == "detect_handle"


def test_a_robot_that_sees_no_handle_steps_back_between_looks(write_tree):
    look = Path(__file__).resolve().parent.parent / "trees" / "subtrees" / "look.yaml"
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        faults: {{detector_miss: 1.0}}
        root: {{include: {{file: {look}, with: {{attempts: 3, forward: -0.1}}}}}}
    """)
    start = build_world({"preset": "drawer", "randomize": False}, 0)
    before = start.robot.base_pose.copy()
    start.close()
    result, seen = run_watching(path)
    assert result.status == "FAILURE" and result.failure["reason"] == "no_detection"
    assert sum(event.startswith("detect_handle: no_detection") for event in result.events) == 3
    heading = np.array([np.cos(before[2]), np.sin(before[2])])
    assert (seen["base"][:2] - before[:2]) @ heading == pytest.approx(-0.3, abs=0.02)  # three looks, three steps


@pytest.mark.parametrize(("selection", "expected"), [
    ("{policy: index, index: 0}", "drawer0"),
    ("{policy: index, index: 4}", "drawer2"),
    ("{policy: class, handle_class: horizontal_bar}", "drawer0"),
    ("{policy: class, handle_class: knob}", None),
    ("{policy: largest}", "drawer0"),
    ("{policy: highest}", "drawer0"),
    ("{policy: lowest}", "drawer2"),
])
def test_select_handle_picks_by_the_stated_policy(write_tree, selection, expected):
    path = write_tree(f"""
        scene: {{preset: cabinet, drawers: 3, decoys: 2, randomize: false}}
        root:
          sequence: [{{detect_handle: {{detector: oracle}}}}, {{select_handle: {selection}}}]  # exact boxes
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS"
    detections = seen["blackboard"]["detections"]
    assert [d["class"] for d in detections] == ["horizontal_bar", "horizontal_bar", "knob", "lever",
                                                "horizontal_bar"]  # top to bottom, then left to right
    assert seen["handle_owner"] == expected


@pytest.mark.parametrize(("policy", "handle_class"), [("leftmost", "knob"), ("rightmost", "lever")])
def test_left_and_right_are_as_the_robot_faces_the_handles(write_tree, policy, handle_class):
    path = write_tree(f"""
        scene: {{preset: cabinet, drawers: 3, decoys: 2, randomize: false}}
        root:
          sequence: [{{detect_handle: {{detector: oracle}}}}, {{select_handle: {{policy: {policy}}}}}]
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS"
    assert seen["blackboard"]["handle"]["class"] == handle_class  # the knob stands at the robot's left


def test_a_drawer_the_robot_opened_is_passed_over_when_it_chooses_again(write_tree):
    path = write_tree("""
        scene: {preset: cabinet, drawers: 3, randomize: false}
        root:
          sequence:
            - detect_handle: {detector: oracle}
            - select_handle: {policy: highest}
            - sample_grasp: {margin: 0.0}
            - approach: {}
            - grasp: {}
            - verify: {check: grasp}
            - pull: {distance: 0.30}
            - verify: {check: opened}
            - release: {}
            - retreat: {}
            - detect_handle: {detector: oracle}
            - select_handle: {policy: highest}
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS", result.failure
    assert seen["openings"]["drawer0"] > 0.25  # the top drawer is open, by the referee's truth
    assert seen["handle_owner"] == "drawer1"  # so the highest handle not yet opened is the next one down
    assert len(seen["blackboard"]["opened_handles"]) == 1


def test_select_handle_fails_when_no_handle_has_the_class(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root:
          sequence: [{{detect_handle: {{}}}}, {{select_handle: {{policy: class, handle_class: lever}}}}]
    """)
    result, _ = run_watching(path)
    assert result.failure["reason"] == "no_detection"
    assert "no 'lever' handle among the detections (horizontal_bar)" in result.failure["message"]


def test_sample_grasp_draws_inside_the_inflated_box_in_the_handle_frame(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root:
          sequence:
            - detect_handle: {{}}
            - select_handle: {{}}
            - repeat:
                times: 40
                child: {{sample_grasp: {{margin: 0.02}}}}
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS" and result.attempts == 40
    box = seen["blackboard"]["handle"]["box"]
    half = np.array(box["half_extents"]) + 0.02
    positions = np.array([g.position for g in result.report.grasps])
    assert np.all(np.abs(positions) <= half + 1e-9)
    assert np.all(positions.max(axis=0) - positions.min(axis=0) > half)  # spread over the box, not a point
    centre, rotation = np.array(box["centre"]), np.array(box["rotation"])
    world = np.array([g.world for g in result.report.grasps])
    assert np.allclose(world, centre + positions @ rotation.T, atol=1e-4)
    assert {g.source for g in result.report.grasps} == {"uniform"}
    assert {g.outcome for g in result.report.grasps} == {"fail"}  # nothing was grasped


# look, choose, sample inside the true-size box, reach, close, check (a YAML flow list's items)
GRASP_ATTEMPT = ("{detect_handle: {}}, {select_handle: {}}, {sample_grasp: {margin: 0.0}}, {approach: {}}, "
                 "{grasp: {}}, {verify: {check: grasp}}")


SHIPPED_MODEL = Path(__file__).resolve().parent.parent / "models" / "params" / "horizontal_bar.yaml"
LEARNED_GRASP_ATTEMPT = GRASP_ATTEMPT.replace("{sample_grasp: {margin: 0.0}}",
                                              f"{{sample_grasp: {{model: '{SHIPPED_MODEL}', spread: 0.5}}}}")
"""A grasp drawn as the shipped trees draw it: the learned model at half spread (a uniform sample in the box
holds only on some seeds)."""


def test_a_grasp_from_the_shipped_model_holds_from_a_randomised_start(write_tree):
    # the tree holds on for a moment after the check, as the referee counts 0.1 s
    path = write_tree(f"""
        scene: {{preset: drawer}}
        root:
          sequence: [{LEARNED_GRASP_ATTEMPT}, {{wait: {{duration: 0.2}}}}]
    """)
    result, seen = run_watching(path, seed=3)
    assert result.status == "SUCCESS", result.failure
    assert result.report.grasped
    assert result.report.grasps[0].source == "gaussian"
    assert result.report.grasps[0].outcome == "grasp"  # held, not yet pulled
    grasp = np.array(seen["blackboard"]["grasp"]["world"])
    assert np.linalg.norm(seen["hand"] - grasp) < 0.02


def test_pull_opens_the_drawer_and_verify_confirms_it(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root:
          sequence: [{LEARNED_GRASP_ATTEMPT}, {{pull: {{distance: 0.30}}}},
                     {{verify: {{check: opened, min_distance: 0.25}}}}]
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS", result.failure
    assert seen["openings"]["drawer"] == pytest.approx(0.30, abs=0.02)
    assert result.report.outcome == "grasp+pull" and result.report.grasps[0].outcome == "grasp+pull"


def test_pull_swings_the_fridge_door_along_its_hinge(write_tree):
    path = write_tree(f"""
        scene: {{preset: fridge, randomize: false}}
        root:
          sequence: [{LEARNED_GRASP_ATTEMPT}, {{pull: {{angle: 70}}}}, {{verify: {{check: opened, min_angle: 60}}}}]
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS", result.failure
    # by its odometry, the base carried the hand 70 degrees round; its wheels' few per cent of error, the
    # hand's compliance and the door's closing torque leave the door within a few degrees of that
    assert np.degrees(seen["openings"]["door"]) == pytest.approx(70, abs=8)
    assert result.report.kind == "door"


def test_a_slippery_handle_slips_during_the_pull(write_tree):
    path = write_tree(f"""
        scene: {{preset: drawer, randomize: false, handle_friction: 0.05, joint_friction: 60}}
        root:
          sequence: [{LEARNED_GRASP_ATTEMPT}, {{pull: {{distance: 0.30}}}}]
    """)
    result, _ = run_watching(path)
    assert result.status == "FAILURE"
    assert result.failure["reason"] == "slipped" and result.failure["node"] == "pull"
    assert result.report.grasps[0].outcome == "grasp"  # held, then lost: the paper's middle outcome level


def test_verify_reports_a_missed_grasp(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root:
          sequence: [{{detect_handle: {{}}}}, {{select_handle: {{}}}}, {{verify: {{check: grasp}}}}]
    """)
    result, _ = run_watching(path)
    assert result.failure["reason"] == "missed"
    assert result.failure["message"].startswith("the hand is open (fingers 40.0 and 40.0 mm")


def test_approach_without_repositioning_fails_as_unreachable_when_the_handle_is_far(write_tree):
    path = write_tree("""
        scene: {preset: drawer, randomize: false, distance: 1.0, start_dx: -0.3}
        root:
          sequence:
            - detect_handle: {}
            - select_handle: {}
            - sample_grasp: {margin: 0.0}
            - selector:
                - approach: {reposition: false}
                - approach: {reposition: true}
    """)
    result, _ = run_watching(path)
    assert result.status == "SUCCESS"  # the second approach drove the base closer
    assert any("approach: unreachable" in event for event in result.events)


def test_an_interrupted_approach_holds_the_arm_where_it_is(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root:
          sequence:
            - detect_handle: {{}}
            - select_handle: {{}}
            - sample_grasp: {{}}
            - failure_is_success:
                child: {{timeout: {{duration: 0.5, child: {{approach: {{}}}}}}}}
            - wait: {{duration: 1.0}}
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS"
    hand_late_in_wait = np.array(seen["hand_path"][-30:])  # stopped mid-reach, the hand settles within
    assert np.ptp(hand_late_in_wait, axis=0).max() < 0.005  # 0.4 s: still through the wait's last 0.5 s
    assert np.linalg.norm(seen["hand"] - np.array(seen["blackboard"]["grasp"]["world"])) > 0.1


def test_move_base_drives_by_an_offset_in_the_robots_frame(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root: {{move_base: {{forward: -0.2, left: 0.1, turn: 30}}}}
    """)
    result, seen = run_watching(path)
    assert result.status == "SUCCESS"
    assert seen["base"] == pytest.approx([-0.2, 0.1, np.radians(30)], abs=0.01)


def test_release_and_retreat_let_go_and_back_the_hand_out(write_tree):
    path = write_tree(f"""
        scene: {FIXED_DRAWER}
        root:
          sequence: [{LEARNED_GRASP_ATTEMPT}, {{wait: {{duration: 0.2}}}}, {{release: {{}}}},
                     {{retreat: {{distance: 0.10}}}}]
    """)  # the referee counts a grasp held 0.1 s: the hand holds on a moment before letting go
    result, seen = run_watching(path)
    assert result.status == "SUCCESS", result.failure
    grasp = np.array(seen["blackboard"]["grasp"]["world"])
    box = seen["truth"]["drawer"]
    out_of_the_panel = box.rotation[:, 0]
    assert (seen["hand"] - grasp) @ out_of_the_panel == pytest.approx(0.10, abs=0.015)
    assert result.report.grasps[0].outcome == "grasp" and seen["openings"]["drawer"] < 0.01
