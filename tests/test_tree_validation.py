"""A user writes tree files with mistakes; every problem is reported at once, located, with a hint."""

from __future__ import annotations

import time

import pytest

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.simulation import validate_scene


def problems(path) -> list[str]:
    with pytest.raises(InputError) as caught:
        load_tree(path, scene_validator=validate_scene)
    return [str(d) for d in caught.value.diagnostics]


def test_every_problem_is_reported_with_line_and_column(write_tree):
    path = write_tree("""
        name: mistakes
        scene: {preset: drawr}
        root:
          sequence:
            children:
              - wiat: {duration: 1}
              - wait: {durration: 0.5}
              - retry: {attempts: 0, child: {success: }}
              - timeout: {duration: .inf, child: {success: }}
    """)
    found = problems(path)
    assert f"{path}:2:17: unknown scene preset 'drawr' (did you mean 'drawer'?)" in found[0]
    assert any(p.startswith(f"{path}:6:9: unknown node type 'wiat' (did you mean 'wait'?)") for p in found)
    assert any(p.startswith(f"{path}:7:16: unknown parameter 'durration' for 'wait' (did you mean 'duration'?)")
               for p in found)
    assert any(p.startswith(f"{path}:7:9: 'wait' is missing required parameter 'duration'") for p in found)
    assert any(p.startswith(f"{path}:8:27: attempts is 0, below the minimum; expected an integer in [1, 1000]")
               for p in found)
    assert any(p.startswith(f"{path}:9:29: duration is inf, not a finite number") for p in found)
    assert len(found) == 6


def test_a_node_must_be_a_one_key_mapping(write_tree):
    path = write_tree("""
        root:
          sequence:
            children:
              - {wait: {duration: 1}, success: }
              - just a string
    """)
    found = problems(path)
    assert found[0].startswith(f"{path}:4:9: a node must have exactly one key, found 2 (wait, success)")
    assert found[1].startswith(f"{path}:5:9: expected a node, found str 'just a string'")


def test_composites_need_children_and_decorators_a_child(write_tree):
    path = write_tree("""
        root:
          sequence:
            children:
              - selector: {}
              - retry: {attempts: 2}
              - inverter: {children: [{success: }]}
              - wait: {duration: 1, child: {success: }}
    """)
    found = problems(path)
    assert "'selector' is a composite and needs `children:`" in found[0]
    assert "'retry' is a decorator and needs `child:`" in found[1]
    assert "'inverter' does not take `children:`; use `child:` (one node)" in found[2]
    assert "'wait' does not take `child:`; 'wait' is a leaf and takes no children" in found[3]


def test_types_and_choices_are_checked(write_tree):
    path = write_tree("""
        root:
          sequence:
            memory: "yes"
            children:
              - parallel: {policy: success_on_some, children: [{success: }]}
              - wait: {duration: [1, 2]}
              - condition: {key: x, op: "=~"}
    """)
    found = problems(path)
    assert "memory is a string ('yes'); expected true or false" in found[0]
    assert "policy is 'success_on_some'; expected one of 'success_on_all', 'success_on_one'" in found[1]
    assert "duration is a list of 2 items; expected a number" in found[2]
    assert "op is '=~'; expected one of '=='" in found[3]


def test_unknown_top_level_keys_and_a_missing_root(write_tree):
    path = write_tree("""
        nmae: typo
        blackboard: {"bad key": 1}
    """)
    found = problems(path)
    assert any("unknown key 'nmae' in a tree file (did you mean 'name'?)" in p for p in found)
    assert any("blackboard key 'bad key' must be an identifier" in p for p in found)
    assert any("missing `root:`" in p for p in found)


def test_scene_parameters_are_checked_against_the_preset(write_tree):
    path = write_tree("""
        scene: {preset: fridge, handle_fricton: 0.5, door_width: 5.0}
        root: {success: }
    """)
    found = problems(path)
    assert "unknown parameter 'handle_fricton' for scene 'fridge' (did you mean 'handle_friction'?)" in found[0]
    assert "scene parameter door_width is 5.0, above the maximum; expected a number in [0.3, 0.9] (m)" in found[1]


BAD_INPUTS = {
    "empty": ("", "empty file"),
    "only a comment": ("# nothing here\n", "empty file"),
    "malformed": ("root: {sequence: [\n", "invalid YAML"),
    "tabs": ("root:\n\t- wait: 1\n", "invalid YAML"),
    "python tag": ("root: !!python/object/apply:os.system ['echo hacked']\n", "unsupported tag"),
    "custom tag": ("root: !thing {a: 1}\n", "unsupported tag"),
    "list document": ("- a\n- b\n", "a tree file is a mapping"),
    "scalar document": ("42\n", "a tree file is a mapping"),
    "two documents": ("root: {success: }\n---\nroot: {success: }\n", "invalid YAML"),
    "duplicate keys": ("root: {success: }\nroot: {failure: }\n", "duplicate key 'root'"),
    "alias bomb": (
        "a: &a [x, x, x, x, x, x, x, x, x, x]\n"
        + "".join(f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
                  for p, c in zip("abcdefgh", "bcdefghi", strict=True))
        + "root: *i\n",
        "alias bomb",
    ),
    "deep nesting": ("root: " + "[" * 5000 + "]" * 5000 + "\n", "nesting deeper than"),
    "deep node nesting": ("root:\n" + "".join("  " * (i + 1) + "inverter:\n" + "  " * (i + 2) + "child:\n"
                                             for i in range(0, 80, 2)) + "  " * 82 + "success:\n",
                          "nesting deeper than"),
}


@pytest.mark.parametrize("kind", BAD_INPUTS)
def test_bad_input_of_every_kind_is_a_clean_located_error(kind, write_tree):
    text, expected = BAD_INPUTS[kind]
    path = write_tree(text)
    started = time.perf_counter()
    found = problems(path)
    assert time.perf_counter() - started < 30.0  # refused, not expanded (a hang, not a speed check)
    assert found[0].startswith(f"{path}:")
    assert any(expected in p for p in found), found


def test_binary_garbage_and_non_utf8_are_rejected(tmp_path):
    garbage = tmp_path / "garbage.yaml"
    garbage.write_bytes(bytes(range(256)) * 4)
    assert "binary data" in problems(garbage)[0]
    latin = tmp_path / "latin.yaml"
    latin.write_bytes("name: caf\xe9\n".encode("latin-1"))
    assert "not UTF-8" in problems(latin)[0]


def test_missing_file_and_directory(tmp_path):
    assert problems(tmp_path / "nope.yaml")[0] == f"{tmp_path / 'nope.yaml'}:1:1: file not found"
    assert "is a directory" in problems(tmp_path)[0]


def test_a_node_reading_what_nothing_wrote_is_an_error_that_says_who_could_write_it(write_tree):
    path = write_tree("""
        scene: {preset: drawer}
        root:
          sequence:
            - detect_handle: {}
            - sample_grasp: {}
    """)
    with pytest.raises(InputError) as caught:
        load_tree(path)
    (problem,) = caught.value.diagnostics
    assert str(problem).startswith(f"{path}:5:7: sample_grasp reads {{handle}} (handle) from the blackboard, but "
                                   "nothing before it writes it; written by select_handle (output)")
    fixed = write_tree("""
        scene: {preset: drawer}
        root:
          sequence:
            - detect_handle: {}
            - select_handle: {output: chosen}
            - sample_grasp: {handle: "{chosen}"}
    """, "fixed.yaml")
    assert load_tree(fixed).root.children[2].type == "sample_grasp"
    given = write_tree("""
        blackboard: {handle: {class: horizontal_bar}}
        root: {sample_grasp: {}}
    """, "given.yaml")
    load_tree(given)  # written by the tree's own blackboard: block
