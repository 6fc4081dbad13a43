"""A plain ``pytest`` covers every feature at small scale: a user collects and trains a grasp model, and runs each
bench that prints figures, on a few episodes each (the full runs are what ``handlebt results measure`` does)."""

from __future__ import annotations

import json
import re
from pathlib import Path

from handlebt.behaviours.model_files import load_grasp_model
from handlebt.executive.cli import main

TREES = Path(__file__).resolve().parent.parent / "trees"
GRASP_ONCE = str(TREES / "grasp_and_pull.yaml")


def test_a_user_collects_rollouts_trains_a_model_on_them_and_the_tree_samples_from_it(tmp_path, capsys):
    store, model = tmp_path / "store.sqlite", tmp_path / "bar.yaml"
    assert main(["collect", GRASP_ONCE, "--episodes", "10", "--seed", "0", "--store", str(store), "--set",
                 "detector=oracle", "--set", "model=null"]) == 0
    assert "wrote 10 rows" in capsys.readouterr().out
    assert main(["train", "--store", str(store), "--handle", "horizontal_bar", "--out", str(model)]) == 0
    capsys.readouterr()
    fitted = load_grasp_model(model)
    assert fitted.handle_class == "horizontal_bar" and fitted.samples == 10
    assert fitted.weights == {"grasp+pull": 5.0, "grasp": 3.0, "fail": 1.0}  # the paper's, by default
    assert fitted.provenance["store"] == str(store) and fitted.provenance["seeds"] == [0, 9]
    assert sum(fitted.outcomes.values()) == 10
    assert main(["run", GRASP_ONCE, "--seed", "10", "--set", "detector=oracle", "--set", f"model={model}",
                 "--no-record", "--json"]) in (0, 1)
    (episode,) = json.loads(capsys.readouterr().out)["episodes"]
    assert episode["grasps"][0]["source"] == "gaussian"  # the tree sampled the model it was given
    assert main(["train", "--store", str(store), "--handle", "knob", "--out", str(tmp_path / "k.yaml")]) == 2
    assert "knob" in capsys.readouterr().err  # no attempt on a knob to fit: said so, nothing written
    assert not (tmp_path / "k.yaml").exists()


def test_bench_faults_runs_each_row_and_names_every_failure(monkeypatch, capsys):
    from handlebt.executive.bench import faults

    rows = (faults.LEVELS[0], next(level for level in faults.LEVELS if level.label == "detector_miss=0.3"),
            next(level for level in faults.LEVELS if level.label.startswith("driver_error")))
    monkeypatch.setattr(faults, "LEVELS", rows)
    assert main(["bench", "faults", "--episodes", "2", "--workers", "1", "--split", "validation", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert [row["fault"] for row in report["rows"]] == [level.label for level in rows]
    for row in report["rows"]:
        assert row["episodes"] == 2 and row["internal_errors"] == 0
        failed = round((1 - row["success_rate"]) * row["episodes"])
        assert sum(row["failures"].values()) == failed  # each failure counted under its typed reason


def test_bench_recording_measures_the_recorder_in_the_same_run(capsys):
    assert main(["bench", "recording", "--episodes", "1", "--split", "validation", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["repeats"] == 5 and figures["recording_mb"] > 0.1
    assert 0 < figures["recorder_share"] < 1 and figures["seconds_with"] > 0 and figures["seconds_without"] > 0


def test_bench_physics_steps_the_world_and_opens_scripted_drawers_and_fridges(capsys):
    assert main(["bench", "physics", "--episodes", "1"]) == 0
    out = capsys.readouterr().out
    steps = re.search(r"physics steps/s \(idle drawer scene\): ([\d,]+)", out)
    assert steps and int(steps.group(1).replace(",", "")) > 1000
    drawer = re.search(r"drawer: .* mean opening ([\d.]+) m", out)
    fridge = re.search(r"fridge: .* mean opening ([\d.]+) deg", out)
    assert drawer and float(drawer.group(1)) > 0.2  # the scripted grasp, from ground truth, opens it
    assert fridge and float(fridge.group(1)) > 0
