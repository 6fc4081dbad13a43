"""A user runs trees from Python: ``handlebt.load_tree`` and ``handlebt.run``, the calls ``handlebt run`` stands on."""

from __future__ import annotations

import json

import pytest

import handlebt
from handlebt.executive.cli.main import main


def test_load_tree_reports_every_problem_at_once_in_one_exception_type():
    with pytest.raises(handlebt.InputError) as raised:
        handlebt.load_tree("open_any", set={"polcy": "index", "index": -1})
    where = {str(d.location).split(":")[0] for d in raised.value.diagnostics}
    assert "set polcy" in where and len(raised.value.diagnostics) == 2
    assert "did you mean 'policy'?" in str(raised.value)
    with pytest.raises(handlebt.InputError, match="no such file, and no shipped tree"):
        handlebt.load_tree("open_drawr")


def test_a_loaded_tree_takes_its_parameters_as_python_values():
    tree = handlebt.load_tree("open_any", set={"policy": "index", "index": 4})
    assert tree.name == "open-any" and tree.overrides == {"policy": "index", "index": "4"}


@pytest.mark.parametrize(("call", "message"), [
    ({"episodes": 0}, "episodes: expected a whole number at least 1"),
    ({"seed": -1}, "seed: expected a whole number in [0, 2147483648)"),
    ({"groot": 80}, "groot: expected a whole number in [1024, 65535)"),
    ({"detector_mis": 0.3}, "detector_mis: neither a fault (did you mean 'detector_miss'?) nor a parameter"),
    ({"detector_miss": 3}, "faults detector_miss:"),
    ({"scene": "drawr"}, "scene: unknown scene preset 'drawr'"),
    ({"scene": {"preset": "lever_door", "swing": "sideways"}}, "scene swing:"),
    ({"spawn": True}, "spawn: a live viewer streams the recording"),
])
def test_a_bad_argument_is_an_input_error_naming_the_keyword_before_anything_runs(call, message, tmp_path):
    with pytest.raises(handlebt.InputError) as raised:
        handlebt.run("smoke", **call)
    assert message in str(raised.value)


def test_the_cli_names_its_own_options_in_the_same_errors(capsys):
    assert main(["run", "smoke", "--inject", "detector_miss=3", "--no-record"]) == 2
    assert "--inject detector_miss:" in capsys.readouterr().err
    assert main(["run", "smoke", "--scene", "lever_door", "--scene-set", "swing=sideways", "--no-record"]) == 2
    assert "--scene-set swing:" in capsys.readouterr().err


def test_run_returns_the_report_that_run_json_prints(capsys, tmp_path):
    seen: list[handlebt.EpisodeDone] = []
    report = handlebt.run("smoke", episodes=2, seed=5, record=tmp_path / "smoke.rrd", on_episode=seen.append)
    assert [done.index for done in seen] == [0, 1] and seen[1].line().startswith("episode 2/2 seed=6: SUCCESS")
    assert report.success_rate == 1.0 and report.recording == tmp_path / "smoke.rrd"
    assert (tmp_path / "smoke.rrd").stat().st_size > 0 and (tmp_path / "smoke.btlog").is_file()
    assert main(["run", "smoke", "--episodes", "2", "--seed", "5", "--json", "--record",
                 str(tmp_path / "smoke.rrd")]) == 0
    printed = json.loads(capsys.readouterr().out)
    api = report.to_json()
    for episode in (*printed["episodes"], *api["episodes"]):
        episode.pop("wall_time")
    assert printed == api


def test_collect_runs_episodes_into_a_store_as_handlebt_collect_does(tmp_path, capsys):
    store = tmp_path / "rollouts.sqlite"
    report = handlebt.collect("smoke", episodes=2, seed=7, store=store, progress=False)
    assert report.success_rate == 1.0 and report.rows_after - report.rows_before == 2
    assert sorted(r.seed for r in report.episodes) == [7, 8] and report.store == store
    assert main(["collect", "smoke", "--episodes", "1", "--seed", "9", "--store", str(store)]) == 0
    assert "which now holds 3" in capsys.readouterr().out
    with pytest.raises(handlebt.InputError, match=r"^store: "):
        handlebt.collect("smoke", episodes=1, store=tmp_path)
    assert main(["collect", "smoke", "--episodes", "1", "--store", str(tmp_path)]) == 2
    assert "--store: " in capsys.readouterr().err
