"""Whatever a user feeds handlebt — random YAML, mangled trees, scenes, model files, arguments — it ends in a
valid result or a clean, located error: never a traceback, a hang or anything executed."""

from __future__ import annotations

import functools
import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from handlebt.behaviours.model_files import load_grasp_model
from handlebt.executive.cli import main
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.registry import default_registry
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.simulation import validate_scene
from handlebt.models import grasp_model
from handlebt.models.task import GraspAttempt, Outcome

TREES = Path(__file__).resolve().parent.parent / "trees"
SHIPPED = sorted(p for p in TREES.rglob("*.yaml"))
LOCATED = re.compile(r"^(\S.*:\d+:\d+|--[a-z-]+( \S+)?): \S")
FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

words = st.sampled_from([*default_registry().names(), "root", "scene", "blackboard", "faults", "parameters",
                         "name", "children", "child", "include", "file", "with", "preset", "drawer", "fridge",
                         "duration", "attempts", "policy", "model", "margin", "detector_miss", "{handle}",
                         "${margin}", "distance", "angle", "check", "grasp", "opened", "x"])
scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12), words)
documents = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.one_of(words, st.text(max_size=6)), inner, max_size=4)),
    max_leaves=30)


def assert_clean(error: InputError) -> None:
    for diagnostic in error.diagnostics:
        assert LOCATED.match(str(diagnostic)), str(diagnostic)


def load_or_error(path: Path):
    try:
        return load_tree(path, scene_validator=validate_scene)
    except InputError as error:
        assert_clean(error)
        return None


@FUZZ
@given(doc=documents, wrap=st.booleans())
def test_random_yaml_documents_load_or_fail_cleanly(tmp_path, doc, wrap):
    path = tmp_path / "random.yaml"
    path.write_text(yaml.safe_dump({"root": doc} if wrap else doc), encoding="utf-8")
    load_or_error(path)


def mutate(text: str, data: st.DataObject) -> str:
    lines = text.splitlines(keepends=True)
    for _ in range(data.draw(st.integers(1, 4))):
        kind = data.draw(st.sampled_from(["delete", "insert", "duplicate", "swap", "replace"]))
        if not lines:
            break
        i = data.draw(st.integers(0, len(lines) - 1))
        if kind == "delete":
            del lines[i]
        elif kind == "insert":
            piece = data.draw(st.text(alphabet=st.sampled_from(list(":-{}[],'\"#&*!|> \t\n0123456789abc$.")),
                                      max_size=10))
            column = data.draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:column] + piece + lines[i][column:]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "swap":
            j = data.draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        else:
            lines[i] = re.sub(r"\d+(\.\d+)?", data.draw(st.sampled_from(["-1", "1e9", "nan", "x", "", "[]"])),
                              lines[i], count=1)
    return "".join(lines)


@FUZZ
@given(data=st.data())
def test_mangled_shipped_trees_load_or_fail_cleanly(tmp_path, data):
    source = data.draw(st.sampled_from(SHIPPED))
    target = tmp_path / source.relative_to(TREES)
    target.parent.mkdir(parents=True, exist_ok=True)
    for other in SHIPPED:  # the includes must resolve as they do next to the originals
        copy = tmp_path / other.relative_to(TREES)
        copy.parent.mkdir(parents=True, exist_ok=True)
        copy.write_text(other.read_text(encoding="utf-8"), encoding="utf-8")
    target.write_text(mutate(source.read_text(encoding="utf-8"), data), encoding="utf-8")
    load_or_error(target)


@FUZZ
@given(scene=st.dictionaries(st.sampled_from(["preset", "randomize", "distance", "handle_height", "bar_length",
                                              "bar_radius", "handle_friction", "drawers", "decoys", "start_dx",
                                              "start_yaw", "door_width", "panel_color", "travel", "spaceship"]),
                             scalars, max_size=5))
def test_random_scene_blocks_validate_or_fail_cleanly(tmp_path, scene):
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump({"scene": scene, "root": {"success": None}}), encoding="utf-8")
    tree = load_or_error(path)
    if tree is not None:  # a valid block builds a scene configuration
        from handlebt.sim.scene_config import scene_from_dict

        scene_from_dict(tree.scene, 0)


@FUZZ
@given(data=st.data())
def test_mangled_model_files_load_or_fail_cleanly(tmp_path, data):
    attempts = [GraspAttempt([0.001 * i, 0.0, 0.0], [0.6, 0.0, 0.9], "uniform", "horizontal_bar",
                             outcome=Outcome.GRASP_PULL if i % 2 else Outcome.FAIL) for i in range(12)]
    path = tmp_path / "model.yaml"
    grasp_model.save(grasp_model.fit("horizontal_bar", attempts), path)
    path.write_text(mutate(path.read_text(encoding="utf-8"), data), encoding="utf-8")
    try:
        model = load_grasp_model(path)
    except InputError as error:
        assert_clean(error)
    else:
        assert model.mean.shape == (3,) and np.all(np.linalg.eigvalsh(model.covariance) > 0)


def test_nothing_in_a_tree_is_ever_executed(tmp_path):
    marker = tmp_path / "executed"
    path = tmp_path / "evil.yaml"
    path.write_text(f"root: !!python/object/apply:os.system ['touch {marker}']\n", encoding="utf-8")
    with pytest.raises(InputError):
        load_tree(path)
    assert not marker.exists()


TREE = str(TREES / "smoke.yaml")


@pytest.mark.parametrize(("argv", "message"), [
    (["run", TREE, "--episodes", "-2"], "--episodes: must be at least 1"),
    (["run", TREE, "--scene", "spaceship"], "unknown scene preset 'spaceship'"),
    (["run", TREE, "--inject", "detector_mis=0.3"], "--inject detector_mis: unknown fault 'detector_mis'"),
    (["run", TREE, "--inject", "detector_miss=2"], "--inject detector_miss: detector_miss is 2.0, above the maximum"),
    (["run", TREE, "--set", "nothing=1"], "--set nothing: unknown parameter 'nothing'"),
    (["run", TREE, "--record", "/proc/forbidden/run.rrd"], "--record: cannot write"),
    (["run", TREE, "--no-record", "--record", "x.rrd"], "--no-record: cannot be combined"),
    (["collect", TREE, "--episodes", "1", "--store", "/proc/forbidden.sqlite"], "--store"),
    (["collect", TREE, "--episodes", "0", "--store", "x.sqlite"], "--episodes: must be at least 1"),
    (["train", "--store", "missing-dir/x.sqlite", "--handle", "knob", "--out", "m.yaml"], "--store: folder"),
    (["train", "--store", "x.sqlite", "--handle", "knob", "--out", "m.yaml", "--weights=-1,0,0"],
     "--weights: expected three weights"),
    (["train", "--store", "x.sqlite", "--handle", "knob", "--out", "m.yaml", "--rounds", "2"],
     "--rounds: rounds after the first"),
    (["bench", "paper", "--out", TREE], "--out:"),
    (["detector", "train", "--robot-views", "6000"], "--robot-views: must be in [0, 3000], got 6000"),
])
def test_bad_command_lines_exit_2_with_a_message(argv, message, capsys):
    try:
        code = main(argv)
    except SystemExit as exit_:  # argparse's own checks
        code = exit_.code
    assert code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


@functools.cache
def _exported(name: str) -> str:
    from handlebt.executive.btcpp.export import export_tree

    return export_tree(TREES / name)


def _mutated_xml(data: st.DataObject) -> str:
    """An exported tree's XML with a few of its attributes, tags or characters changed."""
    text = _exported(data.draw(st.sampled_from(["open_drawer.yaml", "open_fridge.yaml", "smoke.yaml"])))
    for _ in range(data.draw(st.integers(1, 4))):
        kind = data.draw(st.sampled_from(["value", "tag", "cut", "char"]))
        if not re.search(r'="[^"]*"', text) or not re.search(r"<[A-Za-z_]", text):
            kind = "char"
        if kind == "value":
            values = re.findall(r'="([^"]*)"', text)
            old = data.draw(st.sampled_from(values))
            new = data.draw(st.one_of(words, st.text(alphabet="abc{}$-.0123456789 <&", max_size=8)))
            text = text.replace(f'="{old}"', '="' + new.replace('"', "").replace("<", "").replace("&", "") + '"', 1)
        elif kind == "tag":
            tags = re.findall(r"<([A-Za-z_]+)", text)
            text = text.replace("<" + data.draw(st.sampled_from(tags)), "<" + data.draw(words).strip("{}$"), 1)
        elif kind == "cut":
            at = data.draw(st.integers(0, len(text)))
            text = text[:at]
        elif text:
            at = data.draw(st.integers(0, len(text) - 1))
            text = text[:at] + data.draw(st.sampled_from(["<", ">", "&", '"', "/", "x"])) + text[at + 1:]
    return text


@FUZZ
@given(data=st.data())
def test_mangled_btcpp_xml_imports_or_fails_cleanly(tmp_path, data):
    from handlebt.executive.btcpp.importer import import_tree

    path = tmp_path / "mangled.xml"
    path.write_text(_mutated_xml(data), encoding="utf-8")
    try:
        imported = import_tree(path, tmp_path / "out" / "tree.yaml")
    except InputError as error:
        assert_clean(error)
        return
    for file, text in imported.files.items():
        file.parent.mkdir(parents=True, exist_ok=True)
        file.write_text(text)
    load_or_error(imported.main)
