"""``handlebt bench faults``: how often a tree still succeeds under each injected fault.

Runs the same seeds with no fault and with each fault at a stated level, and prints the success
rate, the typed reasons of the failures, and how many failures were internal errors (there must be
none: every failure ends with a typed reason).
"""

from __future__ import annotations

import collections
from pathlib import Path
from typing import Any

from handlebt.executive.core.faults import no_faults
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.learning.collect import run_many
from handlebt.executive.running import with_sensors
from handlebt.executive.shipped import SHIPPED_TREES
from handlebt.models.task import agreement

TREE = SHIPPED_TREES / "open_drawer.yaml"
LEVELS: tuple[tuple[str, dict[str, Any]], ...] = (
    ("none", {}),
    ("detector_miss=0.3", {"detector_miss": 0.3}),
    ("false_positives=1", {"false_positives": 1.0}),
    ("box_noise=0.005", {"box_noise": 0.005}),
    ("box_noise=0.01", {"box_noise": 0.01}),
    ("slippery=0.3", {"slippery": 0.3}),
    ("slippery=0.1", {"slippery": 0.1}),
    ("ik_failure=0.3", {"ik_failure": 0.3}),
    ("stall=0.3", {"stall": 0.3, "stall_time": 1.0}),
    ("odometry_noise=0.02", {"odometry_noise": 0.02}),
    ("odometry_noise=0.05", {"odometry_noise": 0.05}),
    ("ft_noise=2", {"ft_noise": 2.0}),
    ("camera_pose_error=0.005", {"camera_pose_error": 0.005}),
    ("camera_pose_error=0.01", {"camera_pose_error": 0.01}),
)


def bench_faults(episodes: int = 20, seed: int = 0, workers: int = 2, tree_path: Path = TREE,
                 sensors: str | None = None) -> dict[str, Any]:
    """The tree under each fault of ``LEVELS``, the robot's senses as ``sensors`` says (default: realistic)."""
    tree = with_sensors(load_tree(tree_path), sensors)
    rows = []
    for label, injected in LEVELS:
        faults = {**no_faults(), **injected}
        results = list(run_many(tree, [seed + i for i in range(episodes)], workers, faults=faults))
        reasons = collections.Counter((r.failure or {}).get("reason", "?") for r in results if not r.succeeded)
        rows.append({"fault": label, "episodes": len(results),
                     "success_rate": round(sum(r.succeeded for r in results) / len(results), 4),
                     "mean_attempts": round(sum(r.attempts for r in results) / len(results), 2),
                     "agreement": agreement(r.report for r in results),  # type: ignore[misc]
                     "failures": dict(reasons), "internal_errors": reasons.get("internal_error", 0)})
    return {"tree": tree.name, "rows": rows}


def format_table(report: dict[str, Any]) -> str:
    lines = [f"{report['tree']}: success under injected faults",
             f"{'fault':24} {'success':>8} {'attempts':>9} {'agreement':>10}  failures (typed reasons)"]
    for row in report["rows"]:
        failures = ", ".join(f"{k} {v}" for k, v in sorted(row["failures"].items())) or "-"
        lines.append(f"{row['fault']:24} {row['success_rate']:>8.0%} {row['mean_attempts']:>9} "
                     f"{row['agreement']!s:>10}  {failures}")
    return "\n".join(lines)
