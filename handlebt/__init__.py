"""handlebt: a behaviour-tree task executive for robots that open drawers and doors by their handles.

Use this module to run trees from Python, the way ``handlebt run`` does from a shell::

    import handlebt

    report = handlebt.run("open_drawer", episodes=5, seed=11)
    print(report.success_rate, report.to_json()["episodes"][0]["status"])

``load_tree`` checks a tree (a file, or a shipped tree by name) and raises ``InputError`` with
every located problem; ``run`` runs it on the simulated robot and returns a ``RunReport``;
``collect`` runs many episodes into an experience store (for ``handlebt train``);
``run_tree_tests`` runs a tree test file without physics. To add your own node, decorate an
``Action`` with ``node`` and declare its ``Param`` s (register the module under the
``handlebt.nodes`` entry point); to drive your own robot, implement ``Robot`` (raising ``DriverError`` when
your driver refuses a command).

The layers live below: ``handlebt.executive`` (the engine in ``core`` and the programs on it),
``handlebt.behaviours`` (the skills), ``handlebt.models`` (learned and estimated models) and
``handlebt.sim`` (the PyBullet world); the shipped trees are package data in ``handlebt/trees``.
"""

from __future__ import annotations

__version__ = "0.3.0.dev0"
"""The package's version: the one place it is written (``pyproject.toml`` reads it from here)."""

from handlebt.behaviours.robot import DriverError, NoFrame, Robot  # noqa: E402 (after the version, which the build reads)
from handlebt.executive.core.behaviour import Action, FailureReason, ParameterError  # noqa: E402
from handlebt.executive.core.diagnostics import Diagnostic, InputError, Location  # noqa: E402
from handlebt.executive.core.params import Param  # noqa: E402
from handlebt.executive.core.registry import PluginError, node  # noqa: E402
from handlebt.executive.core.runner import EpisodeResult  # noqa: E402
from handlebt.executive.core.tree_loader import TreeSpec  # noqa: E402
from handlebt.executive.loading import load_tree  # noqa: E402
from handlebt.executive.running import CollectReport, EpisodeDone, RunReport, collect, run  # noqa: E402
from handlebt.executive.shipped import shipped_names as shipped_trees  # noqa: E402
from handlebt.executive.tree_tests import TreeTestResult, run_tree_tests  # noqa: E402

__all__ = [
    "Action",
    "CollectReport",
    "Diagnostic",
    "DriverError",
    "EpisodeDone",
    "EpisodeResult",
    "FailureReason",
    "InputError",
    "Location",
    "NoFrame",
    "Param",
    "ParameterError",
    "PluginError",
    "Robot",
    "RunReport",
    "TreeSpec",
    "TreeTestResult",
    "__version__",
    "collect",
    "load_tree",
    "node",
    "run",
    "run_tree_tests",
    "shipped_trees",
]
