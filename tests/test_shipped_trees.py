"""A user runs the shipped trees from the command line and reads the episode's outcome."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from handlebt.executive.cli import main

TREES = Path(__file__).resolve().parent.parent / "trees"


def run_json(capsys, *args: str) -> tuple[int, dict]:
    code = main(["run", *args, "--json"])
    return code, json.loads(capsys.readouterr().out)


@pytest.mark.parametrize(("tree", "kind", "least", "model", "source", "successes"), [
    ("open_drawer.yaml", "drawer", 0.25, [], "gaussian", 2),  # the shipped W-MLE model: 100 % on test scenes
    ("open_fridge.yaml", "door", 1.047, [], "gaussian", 2),
    # the uniform fallback: ~90 % of episodes (docs/results), so one of two may run out of retries
    ("open_drawer.yaml", "drawer", 0.25, ["--set", "model=null"], "uniform", 1),
    ("open_fridge.yaml", "door", 1.047, ["--set", "model=null"], "uniform", 1),
])
def test_the_opening_trees_open_their_scene(capsys, tree, kind, least, model, source, successes):
    code, report = run_json(capsys, str(TREES / tree), "--seed", "11", "--episodes", "2", *model)
    opened = [e for e in report["episodes"] if e["status"] == "SUCCESS"]
    assert len(opened) >= successes, report
    assert code == (0 if len(opened) == 2 else 1)  # any failed episode fails the run
    for episode in opened:
        assert episode["grasped"] and episode["kind"] == kind and episode["opened"] >= least
        assert episode["outcome"] in ("grasp", "grasp+pull")  # opened, maybe by more than one attempt's pull
        assert episode["attempts"] == len(episode["grasps"]) >= 1
        last = episode["grasps"][-1]
        # the last attempt held; it opened the rest of the way (an earlier one, which slipped, may have opened
        # part of it: the referee credits each attempt with what it opened)
        assert last["outcome"] in ("grasp", "grasp+pull") and len(last["position"]) == 3
        assert all(g["outcome"] in ("fail", "grasp") for g in episode["grasps"][:-1])
    for episode in report["episodes"]:
        assert all(g["source"] == source for g in episode["grasps"])


def test_the_same_seed_gives_the_same_episode(capsys):
    runs = [run_json(capsys, str(TREES / "open_drawer.yaml"), "--seed", "14")[1] for _ in range(2)]
    for report in runs:
        for episode in report["episodes"]:
            episode.pop("wall_time")
    assert runs[0] == runs[1]


@pytest.mark.parametrize(("settings", "opened"), [((), "drawer0"),
                                                  (("--set", "policy=index", "--set", "index=4"), "drawer2")])
def test_open_any_opens_the_handle_its_policy_names(capsys, settings, opened):
    code, report = run_json(capsys, str(TREES / "open_any.yaml"), "--seed", "2", *settings)
    assert code == 0
    (episode,) = report["episodes"]
    assert episode["articulation"] == opened
    assert episode["openings"][opened] >= 0.25
    assert all(value < 0.01 for name, value in episode["openings"].items() if name != opened)


def test_a_tree_parameter_that_does_not_exist_is_a_clear_error(capsys):
    code = main(["run", str(TREES / "open_any.yaml"), "--set", "polcy=index"])
    assert code == 2
    assert "--set polcy: unknown parameter 'polcy' (did you mean 'policy'?)" in capsys.readouterr().err


def test_every_shipped_tree_validates(capsys):
    trees = sorted(str(p) for p in TREES.rglob("*.yaml"))
    assert main(["validate", *trees]) == 0
    assert capsys.readouterr().out.count(": ok") == len(trees)


def test_open_all_drawers_opens_each_drawer_in_turn_and_passes_over_one_out_of_reach(capsys):
    # bars of the classical 20 mm (on this seed's 8.5 mm ones the upper drawers were hooked by one finger), drawers
    # 25 cm apart: the hand, 20 cm across its fingers, then fits between an open drawer and the next one's bar (at the
    # default 17 cm it meets the open drawer above, and the compliant pull stops there: docs/limitations.md)
    code, report = run_json(capsys, "open_all_drawers", "--seed", "1001", "--no-record", "--scene-set",
                            "bar_radius=0.01", "--scene-set", "drawer_spacing=0.25")
    assert code == 0
    (episode,) = report["episodes"]
    opened = {g["articulation"] for g in episode["grasps"] if g["outcome"] == "grasp+pull"}
    assert opened == {"drawer0", "drawer1"}  # by the referee: each attempt opened its drawer
    assert all(g["judged"] == g["outcome"] for g in episode["grasps"])
    assert "unreachable" in " ".join(episode["events"])  # the lowest, 72 cm up, is below the arm's reach: passed over
    assert all(episode["openings"][name] >= 0.20 for name in opened)  # and opening one left the other open
