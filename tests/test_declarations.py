"""A user reads what a scene block, a faults block or a model file may hold, and every tool agrees.

Each field is declared once, beside its code (a scene's in ``sim/scene_config.py``, a model file's in
``models/grasp_model.py``, a fault's in ``executive/core/faults.py``); the same declaration validates
the input, lists it (``handlebt fields``) and describes it in the JSON Schema an editor uses.
"""

from __future__ import annotations

import json

import jsonschema
import pytest
import yaml

from handlebt.executive.cli import main
from handlebt.executive.cli.schema import project_schema
from handlebt.executive.simulation import scene_params


def scene_validator() -> jsonschema.Draft202012Validator:
    schema = project_schema()
    return jsonschema.Draft202012Validator({"$defs": schema["$defs"], **schema["properties"]["scene"]})


def test_fields_lists_each_scene_parameter_with_its_unit_range_and_randomisation(capsys):
    assert main(["fields", "scenes"]) == 0
    out = capsys.readouterr().out
    assert "== scene: {preset: fridge} ==" in out
    assert "door_width: a number in [0.3, 0.9] (m); default 0.55" in out
    assert "bar_length: a number in [0.06, 0.5] (m); default 0.24; drawn from [0.12, 0.45] when not written" in out
    assert main(["fields", "grasp-model", "--json"]) == 0
    (fields,) = json.loads(capsys.readouterr().out).values()
    by_name = {f["name"]: f for f in fields}
    assert by_name["covariance"]["type"] == "matrix3" and by_name["mean"]["unit"] == "m"
    assert by_name["format"]["choices"] == ["handlebt.grasp_model/1"]


@pytest.mark.parametrize(("block", "valid"), [
    ({"preset": "fridge", "door_width": 0.6, "handle_color": [0.1, 0.2, 0.3]}, True),
    ({"bar_length": 0.12}, True),  # no preset: the drawer
    ({"preset": "fridge", "door_width": 5.0}, False),  # above its declared maximum
    ({"preset": "drawer", "door_width": 0.6}, False),  # a fridge's parameter on a drawer
    ({"preset": "cabinet", "drawers": 2.5}, False),
    ({"preset": "drawer", "handle_color": [0.1, 0.2]}, False),
])
def test_the_schema_and_the_loader_agree_on_scene_blocks(write_tree, block, valid):
    assert scene_validator().is_valid(block) == valid
    path = write_tree(json.dumps({"scene": block, "root": {"success": None}}))
    assert (main(["validate", str(path)]) == 0) == valid


def test_every_declared_scene_parameter_is_what_the_simulator_builds_from():
    from handlebt.sim.scene_config import PRESETS, scene_from_dict

    for preset in PRESETS:
        defaults = {name: p.default for name, p in scene_params(preset).items()}
        config = scene_from_dict({"preset": preset, **defaults}, seed=0)
        assert all(getattr(config, name) == pytest.approx(value) for name, value in defaults.items())


def test_a_grasp_model_file_validates_against_its_schema_and_a_mangled_one_does_not(tmp_path, capsys):
    from handlebt.models import grasp_model
    from handlebt.models.task import GraspAttempt, Outcome

    attempts = [GraspAttempt([0.001 * i, 0.0, 0.0], [0.6, 0.0, 0.9], "uniform", "horizontal_bar",
                             outcome=Outcome.GRASP_PULL) for i in range(12)]
    path = tmp_path / "model.yaml"
    grasp_model.save(grasp_model.fit("horizontal_bar", attempts), path)
    assert main(["schema", "--of", "grasp-model"]) == 0
    validator = jsonschema.Draft202012Validator(json.loads(capsys.readouterr().out))
    written = yaml.safe_load(path.read_text())
    assert validator.is_valid(written)
    assert not validator.is_valid({**written, "samples": -1})
    assert not validator.is_valid({**written, "weights": {"grasp+pull": 1.0, "wiggle": 2.0}})


def test_every_shipped_tree_validates_in_an_editor_and_a_typo_does_not():
    """The shipped schema accepts every shipped tree and subtree (``${param}`` and ``{key}`` included)."""
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    validator = jsonschema.Draft202012Validator(json.loads((root / "trees" / "handlebt.schema.json").read_text()))
    files = sorted((root / "trees").rglob("*.yaml"))
    assert len(files) >= 8
    for path in files:
        assert not list(validator.iter_errors(yaml.safe_load(path.read_text()))), path
    typo = {"root": {"select_handle": {"policy": "nearst"}}}
    assert not validator.is_valid(typo)
    assert validator.is_valid({"root": {"select_handle": {"policy": "${policy}"}}, "parameters": {"policy": "lowest"}})
