"""Loading a tree the way a user names it: a file, or a shipped tree by its name, with parameters set.

Use ``load_tree`` wherever a program or a notebook starts from what a person typed: it finds the
file, sets the tree's ``parameters:`` and checks everything (the tree, its includes, its ``scene:``
block against the simulator's presets), raising one ``InputError`` that lists every located
problem, exactly as ``handlebt validate`` prints them.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.tree_loader import TreeSpec
from handlebt.executive.core.tree_loader import load_tree as load_tree_file
from handlebt.executive.shipped import shipped_names, shipped_tree

TreeSource = str | os.PathLike[str]
"""A tree as a user names it: a path to a YAML file, or a shipped tree's name (``"open_drawer"``)."""


def as_written(value: object) -> str:
    """A Python value as the text a user would type after ``--set name=`` (read back as YAML)."""
    if isinstance(value, str):
        return value
    if isinstance(value, os.PathLike):
        return str(os.fspath(value))
    return json.dumps(value)  # numbers, booleans, None and lists: JSON is YAML


def tree_path(written: TreeSource) -> Path:
    """The tree file a user named: a path, or a shipped tree's name (``open_drawer``); InputError if neither."""
    path = Path(written)
    if path.exists():
        return path
    shipped = shipped_tree(os.fspath(written))
    if shipped is None:
        raise InputError.at(os.fspath(written), f"no such file, and no shipped tree of that name; expected a tree "
                                                f"file or one of: {', '.join(shipped_names())}", line=0)
    return shipped


def load_tree(tree: TreeSource, set: Mapping[str, object] | None = None) -> TreeSpec:
    """A tree file, or a shipped tree by name, validated against the node registry and the simulator's scenes.

    ``set`` gives the tree's own ``parameters:`` (``{"policy": "index", "index": 4}``; strings are read as
    YAML, as after ``--set name=``). Raises ``InputError`` with every problem, each at ``file:line:col``.
    """
    from handlebt.executive.simulation import validate_scene, validate_sensors

    written = {name: as_written(value) for name, value in (set or {}).items()}
    return load_tree_file(tree_path(tree), scene_validator=validate_scene, overrides=written,
                          sensors_validator=validate_sensors)
