"""A user drives handlebt from the command line: exit codes, messages, docs and the schema."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from handlebt.executive.cli import main


def handlebt(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "handlebt", *args], capture_output=True, text=True,
                          timeout=120)


def test_validate_reports_problems_with_exit_code_2_and_no_traceback(write_tree):
    good = write_tree("root: {success: }", "good.yaml")
    bad = write_tree("root: {sucess: }", "bad.yaml")
    done = handlebt("validate", str(good), str(bad))
    assert done.returncode == 2
    assert f"{good}: ok" in done.stdout
    assert f"{bad}:1:8: unknown node type 'sucess' (did you mean 'success'?)" in done.stderr
    assert "Traceback" not in done.stderr


def test_validate_accepts_good_trees(write_tree, capsys):
    path = write_tree("root: {sequence: [{success: }, {wait: {duration: 0.1}}]}")
    assert main(["validate", str(path)]) == 0


@pytest.mark.parametrize("args", [
    ["run", "missing.yaml"],
    ["run", "TREE", "--episodes", "0"],
    ["run", "TREE", "--episodes", "many"],
    ["run", "TREE", "--seed", "-3"],
    ["run", "TREE", "--scene", "spaceship"],
    ["run", "TREE", "--max-sim-time", "nan"],
    ["frobnicate"],
])
def test_bad_command_lines_exit_2_without_traceback(args, write_tree):
    tree = write_tree("root: {success: }")
    done = handlebt(*[str(tree) if a == "TREE" else a for a in args])
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert done.stderr.strip()


def test_nodes_lists_every_type_with_its_parameters():
    text = handlebt("nodes").stdout
    for name in ("sequence", "selector", "parallel", "retry", "repeat", "timeout", "inverter", "wait",
                 "set_blackboard", "condition"):
        assert f"\n{name}" in text or text.startswith(name) or f"== \n{name}" in text
    assert "attempts: an integer in [1, 1000]; default 3" in text


def test_schema_is_json_schema_2020_12_covering_every_node(capsys):
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    retry = schema["$defs"]["nodes"]["retry"]["properties"]["retry"]
    attempts = retry["properties"]["attempts"]  # a number, or a ${param} substitution
    assert attempts["anyOf"][0]["minimum"] == 1
    assert "child" in retry["required"]


def test_show_prints_the_tree(write_tree, capsys):
    path = write_tree("root: {sequence: [{success: {name: first}}, {retry: {child: {failure: }}}]}")
    assert main(["show", str(path)]) == 0
    out = capsys.readouterr().out
    assert "first" in out and "retry" in out
    assert main(["show", str(path), "--format", "dot"]) == 0
    assert "digraph" in capsys.readouterr().out


def test_run_on_the_real_simulator_prints_one_json_object():
    smoke = Path(__file__).resolve().parent.parent / "trees" / "smoke.yaml"
    done = handlebt("run", str(smoke), "--seed", "3", "--episodes", "2", "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["tree"] == "smoke"
    assert [e["seed"] for e in report["episodes"]] == [3, 4]
    assert report["success_rate"] == 1.0
    assert set(report["episodes"][0]) >= {"seed", "status", "grasped", "opened", "attempts", "ticks",
                                          "sim_time", "wall_time"}


def test_a_failing_episode_exits_1(write_tree):
    path = write_tree("""
        scene: {preset: drawer}
        root: {failure: }
    """)
    done = handlebt("run", str(path))
    assert done.returncode == 1
    assert "reason=scripted" in done.stdout


def test_the_shipped_schema_matches_the_registry(capsys):
    from pathlib import Path

    assert main(["schema"]) == 0
    shipped = Path(__file__).parent.parent / "trees" / "handlebt.schema.json"
    assert json.loads(shipped.read_text()) == json.loads(capsys.readouterr().out), \
        "regenerate it: handlebt schema > trees/handlebt.schema.json"


def test_bench_speed_prints_its_figures_as_json(capsys):
    assert main(["bench", "speed", "--episodes", "1", "--repeats", "2", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert set(figures) == {"episodes", "repeats", "tree_episode_s", "scripted_episode_s", "ratio",
                            "ratio_per_round", "scripted_opened",
                            "world_build_s",
                            "physics_share", "tree_physics_s", "tree_render_s", "scripted_physics_s", "tree_cpu_s",
                            "rollouts_per_core_hour"}
    assert figures["tree_cpu_s"] > 0.8 * figures["tree_physics_s"] and figures["rollouts_per_core_hour"] > 0
    assert figures["ratio"] == pytest.approx(figures["tree_episode_s"] / figures["scripted_episode_s"], rel=0.02)
    assert figures["repeats"] == 2 and len(figures["ratio_per_round"]) == 2  # the fastest of two runs counts
    assert 0 < figures["physics_share"] < 1 and figures["world_build_s"] > 0
    # the parts lie inside the wholes, and the tree's look renders at least once
    assert figures["tree_render_s"] > 0
    assert figures["tree_physics_s"] + figures["tree_render_s"] < figures["tree_episode_s"]
    assert 0 < figures["scripted_physics_s"] < figures["scripted_episode_s"]
    assert figures["scripted_opened"] == 1  # the baseline opens the drawer the tree opens, or it is no baseline
