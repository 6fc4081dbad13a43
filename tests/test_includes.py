"""A user factors a tree into subtrees with `include:` and passes them parameters."""

from __future__ import annotations

import pytest

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree


def test_an_included_subtree_takes_parameters_and_defaults(write_tree, fake_world):
    write_tree("""
        name: pause
        parameters: {seconds: 0.25, label: pause}
        root: {wait: {name: "${label} for ${seconds}", duration: "${seconds}"}}
    """, "subtrees/pause.yaml")
    path = write_tree("""
        root:
          sequence:
            children:
              - include: subtrees/pause.yaml
              - include: {file: subtrees/pause.yaml, with: {seconds: 0.5, label: long}}
    """)
    tree = load_tree(path)
    first, second = tree.root.children
    assert (first.name, first.params["duration"]) == ("pause for 0.25", 0.25)
    assert (second.name, second.params["duration"]) == ("long for 0.5", 0.5)
    result = run_episode(tree, 0, fake_world)
    assert result.status == "SUCCESS"
    assert result.sim_time == pytest.approx(0.75, abs=1 / 60 + 1e-9)


def test_include_problems_are_located(write_tree):
    write_tree("""
        parameters: {seconds: 1}
        root: {wait: {duration: "${secnds}"}}
    """, "sub/bad_ref.yaml")
    write_tree("""
        root: {wait: {duration: "${seconds}"}}
        parameters: {seconds: 1}
    """, "sub/ok.yaml")
    path = write_tree("""
        root:
          sequence:
            children:
              - include: sub/missing.yaml
              - include: sub/bad_ref.yaml
              - include: {file: sub/ok.yaml, with: {secs: 2}}
              - include: {file: sub/ok.yaml, with: {seconds: -2}}
    """)
    with pytest.raises(InputError) as caught:
        load_tree(path)
    found = [str(d) for d in caught.value.diagnostics]
    assert found[0].startswith(f"{path}:4:18: included file not found: sub/missing.yaml")
    assert found[1].startswith(f"{path}:6:51: unknown subtree parameter 'secs' (did you mean 'seconds'?)")
    assert found[2].startswith(f"{path}:7:54: duration is -2.0, below the minimum")
    assert "bad_ref.yaml:2:25: unknown parameter ${secnds} (did you mean 'seconds'?)" in found[3]


def test_include_cycles_are_rejected(write_tree):
    write_tree("root: {include: b.yaml}", "a.yaml")
    write_tree("root: {sequence: [{include: a.yaml}]}", "b.yaml")
    path = write_tree("root: {include: a.yaml}")
    with pytest.raises(InputError) as caught:
        load_tree(path)
    assert "include cycle: tree.yaml → a.yaml → b.yaml → a.yaml" in str(caught.value)
