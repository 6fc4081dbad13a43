"""Benchmarks: programs that measure and print the figures the README reports (``handlebt bench ...``).

One module per benchmark: the paper's experiment (:mod:`.paper`), success under faults
(:mod:`.faults`), the process pool (:mod:`.workers`), the recorder's cost (:mod:`.recording`), and the
simulator alone, without a tree (:mod:`.physics`, driving :mod:`.scripted` episodes). Each runs the
project's shipped trees, from :data:`SHIPPED_TREES`.
"""

from executive.shipped import SHIPPED_TREES

__all__ = ["SHIPPED_TREES"]
