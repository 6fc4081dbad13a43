"""The skills pass each other typed values, a Handle and a GraspSample, which recordings and trees see as JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from handlebt.executive.btcpp.groot import _plain
from handlebt.executive.core.context import BlackboardView
from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.params import Param
from handlebt.executive.core.runner import run_episode
from handlebt.executive.loading import load_tree
from handlebt.executive.simulation import simulated_world
from handlebt.models.handle import GraspSample, Handle, json_form

BOX = {"centre": [0.8, 0.0, 0.9], "rotation": np.eye(3).tolist(), "half_extents": [0.01, 0.07, 0.01]}
HANDLE = {"class": "horizontal_bar", "score": 0.9, "detector": "cnn", "box2d": [10, 20, 30, 40], "pixels": 400,
          "box": BOX, "distance": 0.7, "opens": {"kind": "drawer", "evidence": "panel", "axis": [-1.0, 0.0, 0.0]},
          "index": 0}


def test_a_handle_and_a_grasp_are_their_json_forms_read_back():
    assert Handle.from_json(HANDLE).to_json() == HANDLE
    grasp = {"position": [0.0, 0.01, 0.0], "world": [0.8, 0.01, 0.9], "source": "uniform",
             "handle_class": "horizontal_bar", "fallback": "no model given", "detector": "cnn", "box": BOX}
    assert GraspSample.from_json(grasp).to_json() == grasp
    with pytest.raises(KeyError):
        Handle.from_json({"box": BOX})  # no class


def test_a_tree_reads_a_typed_value_by_its_json_keys_and_a_mapping_parameter_takes_it():
    board = BlackboardView()
    board.clear()
    board.set("handle", Handle.from_json(HANDLE))
    assert board.get("handle.class") == "horizontal_bar" and board.get("handle.box.centre") == BOX["centre"]
    handle_param = Param("handle", "mapping", "The handle.", "{handle}", value_type="handle")
    value, problem = handle_param.check(board.get("handle"))
    assert problem is None and isinstance(value, Handle)
    assert handle_param.check(3)[1] == "handle is a number (3); expected a mapping"
    board.clear()


def test_the_skills_write_typed_values_that_groot_and_recordings_show_as_json(write_tree):
    path = write_tree("""
        scene: {preset: drawer}
        root:
          sequence: [{detect_handle: {}}, {select_handle: {}}, {sample_grasp: {}}]
    """)
    seen: dict = {}

    class Watch(Observer):
        def tick(self, info: TickInfo) -> None:
            seen.update(info.ctx.blackboard.items())

    result = run_episode(load_tree(path), 3, simulated_world, observers=(Watch(),))
    assert result.succeeded
    assert all(isinstance(h, Handle) for h in seen["detections"]) and isinstance(seen["handle"], Handle)
    assert isinstance(seen["grasp"], GraspSample) and seen["grasp"].handle_class == seen["handle"].handle_class
    shown = json.loads(json.dumps(seen["grasp"], default=_plain))  # Groot2's blackboard
    assert shown == json_form(seen["grasp"]) and shown["source"] in ("gaussian", "uniform")
