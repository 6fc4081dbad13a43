"""A user injects faults into a run: the trees recover through retries and re-detection, and every failure
that remains ends with a typed reason, never an exception."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from handlebt.executive.cli import main
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.tree_loader import load_tree

TREES = Path(__file__).resolve().parent.parent / "trees"
OPEN_DRAWER = str(TREES / "open_drawer.yaml")
TYPED = {"no_detection", "unreachable", "missed", "slipped", "timeout", "not_opened", "collision", "episode_timeout",
         "driver_error", "no_frame", "ft_saturated"}


def run(capsys, *args: str) -> dict:
    main(["run", OPEN_DRAWER, "--no-record", "--json", *args])
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize(("fault", "expected"), [
    ("detector_miss=1", {"no_detection"}),
    ("ik_failure=1", {"unreachable"}),
    ("slippery=0.02", {"slipped", "missed"}),
])
def test_a_fault_that_always_strikes_fails_with_its_typed_reason(capsys, fault, expected):
    report = run(capsys, "--inject", fault, "--seed", "2")
    (episode,) = report["episodes"]
    assert episode["status"] == "FAILURE"
    assert episode["failure"]["reason"] in expected
    assert report["faults"] == {fault.split("=")[0]: float(fault.split("=")[1])}


@pytest.mark.parametrize("fault", ["detector_miss=0.5", "false_positives=2", "box_noise=0.01", "ik_failure=0.4",
                                   "stall=0.5"])
def test_the_tree_recovers_from_occasional_faults(capsys, fault):
    report = run(capsys, "--inject", fault, "--seed", "20", "--episodes", "3")
    outcomes = [(e["status"], (e["failure"] or {}).get("reason")) for e in report["episodes"]]
    assert sum(status == "SUCCESS" for status, _ in outcomes) >= 2, outcomes
    assert all(reason in TYPED for status, reason in outcomes if status == "FAILURE"), outcomes
    events = [event for e in report["episodes"] for event in e["events"]]
    assert not any("internal_error" in event for event in events), events


def test_stalled_controllers_only_cost_time(capsys):
    calm = run(capsys, "--seed", "5")["episodes"][0]
    stalled = run(capsys, "--seed", "5", "--inject", "stall=1", "--inject", "stall_time=0.5")["episodes"][0]
    assert stalled["status"] == calm["status"] == "SUCCESS"
    assert stalled["sim_time"] > calm["sim_time"]  # the motions waited for the robot to catch up


def test_a_faults_block_in_a_tree_is_validated_and_can_be_overridden(write_tree, capsys):
    bad = write_tree("""
        scene: {preset: drawer}
        faults: {detector_mis: 0.3, box_noise: 2}
        root: {success: }
    """, "bad.yaml")
    with pytest.raises(InputError) as caught:
        load_tree(bad)
    found = [str(d) for d in caught.value.diagnostics]
    assert f"{bad}:2:10: unknown fault 'detector_mis' (did you mean 'detector_miss'?)" in found[0]
    assert f"{bad}:2:40: box_noise is 2.0, above the maximum" in found[1]
    good = write_tree("""
        scene: {preset: drawer}
        faults: {detector_miss: 1.0}
        root: {detect_handle: {}}
    """, "good.yaml")
    assert main(["run", str(good), "--no-record"]) == 1
    assert "reason=no_detection" in capsys.readouterr().out
    assert main(["run", str(good), "--no-record", "--inject", "detector_miss=0"]) == 0


def test_every_row_of_the_faults_bench_injects_declared_faults_into_a_tree_that_loads():
    from handlebt.executive.bench.faults import LEVELS
    from handlebt.executive.core.faults import FAULTS_BY_NAME
    from handlebt.executive.loading import load_tree as load_named

    for level in LEVELS:
        assert set(level.faults) <= set(FAULTS_BY_NAME), level.label
        load_named(level.tree or OPEN_DRAWER, set=level.set)  # InputError if a row names what is not there
    labels = {level.label for level in LEVELS}
    # the wrong estimates of what a handle is on, each beside the stiff pull as its baseline
    assert {"axis_error=10", "axis_error=10, stiff pull", "hinge_error=0.05", "hinge_error=0.05, stiff pull"} <= labels


def test_a_fridge_whose_hinge_the_robot_misplaces_still_opens(capsys):
    main(["run", str(TREES / "open_fridge.yaml"), "--no-record", "--json", "--seed", "3", "--inject",
          "hinge_error=0.05"])
    report = json.loads(capsys.readouterr().out)
    (episode,) = report["episodes"]
    assert report["faults"] == {"hinge_error": 0.05}
    assert episode["status"] == "SUCCESS" and episode["outcome"] == "grasp+pull", episode["failure"]
