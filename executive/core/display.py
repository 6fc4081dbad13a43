"""Show a tree's structure: unicode in the terminal, or dot/svg/png through py_trees' display."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import py_trees

from handlebt.executive.core.builder import build_tree
from handlebt.executive.core.context import BlackboardView, EpisodeContext, SimClock
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.tree_loader import TreeSpec


def _root(tree: TreeSpec) -> py_trees.behaviour.Behaviour:
    ctx = EpisodeContext(None, SimClock(1 / 60), np.random.default_rng(0), BlackboardView(), tree.path.parent)
    root: py_trees.behaviour.Behaviour = build_tree(tree.root, ctx)
    return root


def render_text(tree: TreeSpec) -> str:
    """The tree as ``handlebt show`` prints it."""
    return py_trees.display.unicode_tree(_root(tree))


def render(tree: TreeSpec, fmt: str, output: str | None) -> int:
    """Print or write the tree; returns the exit code."""
    if fmt == "unicode":
        text = render_text(tree)
        if output:
            Path(output).write_text(text, encoding="utf-8")
        else:
            print(text)
        return 0
    graph = py_trees.display.dot_tree(_root(tree))
    if fmt == "dot":
        text = graph.to_string()
        if output:
            Path(output).write_text(text, encoding="utf-8")
        else:
            print(text)
        return 0
    if shutil.which("dot") is None:
        raise InputError.at("--format", f"{fmt} output needs Graphviz's `dot` (apt-get install graphviz); "
                                        "`--format dot` works without it", line=0)
    target = Path(output or f"{tree.name}.{fmt}")
    image: bytes = graph.create(format=fmt)  # type: ignore[assignment]  # pydot's annotation says str; it is bytes
    target.write_bytes(image)
    print(f"wrote {target}")
    return 0
