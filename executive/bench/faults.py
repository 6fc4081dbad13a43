"""``handlebt bench faults``: how often a tree still succeeds under each injected fault.

Runs the same seeds with no fault and with each fault at a stated level, and prints the success
rate, the typed reasons of the failures, and how many failures were internal errors (there must be
none: every failure ends with a typed reason).
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from handlebt.executive.core.faults import no_faults
from handlebt.executive.learning.collect import run_many
from handlebt.executive.loading import load_tree
from handlebt.executive.running import with_sensors
from handlebt.executive.shipped import SHIPPED_TREES
from handlebt.executive.simulation import DEFAULT_ENGINE
from handlebt.models.task import agreement, peak_forces

TREE = SHIPPED_TREES / "open_drawer.yaml"


@dataclass(frozen=True)
class FaultLevel:
    """A row of the bench: ``faults`` injected into the bench's tree, or into the shipped ``tree`` it names, with
    the tree's ``set`` parameters (``{"control": "stiff"}``: the stiff pull, a baseline)."""

    label: str
    faults: dict[str, Any]
    tree: str | None = None
    set: dict[str, Any] = field(default_factory=dict)


LEVELS: tuple[FaultLevel, ...] = (
    FaultLevel("none", {}),
    FaultLevel("detector_miss=0.3", {"detector_miss": 0.3}),
    FaultLevel("false_positives=1", {"false_positives": 1.0}),
    FaultLevel("box_noise=0.005", {"box_noise": 0.005}),
    FaultLevel("box_noise=0.01", {"box_noise": 0.01}),
    FaultLevel("slippery=0.3", {"slippery": 0.3}),
    FaultLevel("slippery=0.1", {"slippery": 0.1}),
    FaultLevel("ik_failure=0.3", {"ik_failure": 0.3}),
    FaultLevel("stall=0.3", {"stall": 0.3, "stall_time": 1.0}),
    FaultLevel("odometry_noise=0.02", {"odometry_noise": 0.02}),
    FaultLevel("odometry_noise=0.05", {"odometry_noise": 0.05}),
    FaultLevel("ft_noise=2", {"ft_noise": 2.0}),
    FaultLevel("camera_pose_error=0.005", {"camera_pose_error": 0.005}),
    FaultLevel("camera_pose_error=0.01", {"camera_pose_error": 0.01}),
    # the robot's driver: frames late or missing, commands refused, a wrist sensor with a smaller range
    FaultLevel("stale_frame=0.3", {"stale_frame": 0.3}),
    FaultLevel("dropped_frame=0.3", {"dropped_frame": 0.3}),
    FaultLevel("driver_error=0.01", {"driver_error": 0.01}),
    FaultLevel("ft_saturation=145", {"ft_saturation": 145.0}),  # an ATI Mini45 calibrated SI-145-5
    # wrong estimates of what the handle is on, each beside the stiff pull that follows the estimate regardless
    FaultLevel("axis_error=10", {"axis_error": 10.0}, tree="open_drawer"),
    FaultLevel("axis_error=10, stiff pull", {"axis_error": 10.0}, tree="open_drawer", set={"control": "stiff"}),
    FaultLevel("hinge_error=0.05", {"hinge_error": 0.05}, tree="open_fridge"),
    FaultLevel("hinge_error=0.05, stiff pull", {"hinge_error": 0.05}, tree="open_fridge", set={"control": "stiff"}),
)


def bench_faults(episodes: int = 20, seed: int = 0, workers: int = 2, tree_path: Path = TREE,
                 sensors: str | None = None, engine: str = DEFAULT_ENGINE) -> dict[str, Any]:
    """The tree under each fault of ``LEVELS`` (rows naming their own tree run on it), the robot's senses as
    ``sensors`` says (default: realistic), on ``engine``."""
    rows = []
    for level in LEVELS:
        tree = with_sensors(load_tree(level.tree or tree_path, set=level.set), sensors)
        faults = {**no_faults(), **level.faults}
        results = list(run_many(tree, [seed + i for i in range(episodes)], workers, faults=faults, engine=engine))
        reasons = collections.Counter((r.failure or {}).get("reason", "?") for r in results if not r.succeeded)
        rows.append({"fault": level.label, "tree": tree.name, "episodes": len(results),
                     "success_rate": round(sum(r.succeeded for r in results) / len(results), 4),
                     "mean_attempts": round(sum(r.attempts for r in results) / len(results), 2),
                     "agreement": agreement(r.report for r in results),  # type: ignore[misc]
                     "peak_force": peak_forces(r.report for r in results),  # type: ignore[misc]
                     "failures": dict(reasons), "internal_errors": reasons.get("internal_error", 0)})
    return {"tree": with_sensors(load_tree(tree_path), sensors).name, "rows": rows}


def format_table(report: dict[str, Any]) -> str:
    lines = [f"{report['tree']}: success under injected faults",
             f"{'fault':30} {'tree':18} {'success':>8} {'attempts':>9} {'agreement':>10} {'peak force N':>13}  "
             "failures (typed reasons)"]
    for row in report["rows"]:
        failures = ", ".join(f"{k} {v}" for k, v in sorted(row["failures"].items())) or "-"
        peak = row.get("peak_force")
        force = f"{peak['median']:.0f} / {peak['max']:.0f}" if peak else "-"
        lines.append(f"{row['fault']:30} {row['tree']:18} {row['success_rate']:>8.0%} {row['mean_attempts']:>9} "
                     f"{row['agreement']!s:>10} {force:>13}  {failures}")
    return "\n".join(lines)
