"""Benchmarks: programs that measure and print the figures the README reports (``handlebt bench ...``).

One module per benchmark: the paper's experiment (:mod:`.paper`), success under faults
(:mod:`.faults`), the process pool (:mod:`.workers`), the recorder's cost (:mod:`.recording`), and the
simulator alone, without a tree (:mod:`.physics`, driving :mod:`.scripted` episodes). Each runs the
project's shipped trees, from :data:`SHIPPED_TREES`.
"""

from pathlib import Path

SHIPPED_TREES = Path(__file__).resolve().parents[2] / "trees"
"""The trees that come with the project."""
