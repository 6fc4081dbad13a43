"""``handlebt bench perception``: how well ``detect_handle`` sees the handles of the robot's own scenes.

For each scene preset, on the split's seeds: the robot looks once from its randomised start pose, as
the trees' first look does (the arm stowed, the shipped CNN), and every true handle (ground truth, read
by this bench only) is matched to the detection whose 3D centre is nearest, within
``MATCH_WITHIN``. Reported per preset: handles found, found with the right class, and the 3D centre
error (median, 90th percentile). Use it after changing the detector or the 2D → 3D step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import load_tree
from handlebt.executive.running import with_sensors
from handlebt.executive.shipped import SHIPPED_TREES
from handlebt.executive.simulation import DEFAULT_ENGINE, engine_world
from handlebt.models.handle import json_form
from handlebt.sim.scene_config import FIXTURE_PRESETS

LOOK = SHIPPED_TREES / "subtrees" / "look.yaml"
PRESETS = FIXTURE_PRESETS
MATCH_WITHIN = 0.03  # m: a detection this close to a true handle's centre is that handle's


@dataclass
class _Seen(Observer):
    """The first look's detections and the true handles at that moment (the world's truth)."""

    detections: list[dict[str, Any]] | None = None
    truth: list[tuple[str, np.ndarray]] = field(default_factory=list)

    def tick(self, info: TickInfo) -> None:
        found = info.ctx.blackboard.get("detections", None)
        if found is None or self.detections is not None:
            return
        self.detections = json_form(found)
        world = info.world
        self.truth = [(art.handle_class, world.handle_box(art).centre) for art in world.articulations]


@dataclass
class PresetFigures:
    preset: str
    handles: int = 0
    found: int = 0
    right_class: int = 0
    errors_mm: list[float] = field(default_factory=list)
    classes: dict[str, int] = field(default_factory=dict)  # what the found handles were called

    def to_json(self) -> dict[str, Any]:
        errors = np.array(self.errors_mm) if self.errors_mm else np.array([np.nan])
        return {"preset": self.preset, "handles": self.handles, "found": self.found, "right_class": self.right_class,
                "center_error_mm_median": round(float(np.median(errors)), 2),
                "center_error_mm_p90": round(float(np.percentile(errors, 90)), 2), "called": self.classes}


def bench_perception(episodes: int = 20, seed: int = 0, presets: tuple[str, ...] = PRESETS,
                     sensors: str | None = None, engine: str = DEFAULT_ENGINE) -> list[dict[str, Any]]:
    """Look once in each of ``episodes`` scenes of every preset (seeds ``seed``…), the robot's senses as
    ``sensors`` says (default: realistic), on ``engine``; one row per preset."""
    tree = with_sensors(load_tree(LOOK), sensors)
    rows = []
    for preset in presets:
        figures = PresetFigures(preset)
        for episode_seed in range(seed, seed + episodes):
            seen = _Seen()
            run_episode(tree, episode_seed, engine_world(engine), scene_override={"preset": preset},
                        observers=(seen,))
            for handle_class, centre in seen.truth:
                figures.handles += 1
                near = [(float(np.linalg.norm(np.asarray(d["box"]["centre"]) - centre)), d)
                        for d in seen.detections or []]
                near = [(distance, d) for distance, d in near if distance <= MATCH_WITHIN]
                if not near:
                    continue
                distance, detection = min(near, key=lambda pair: pair[0])
                figures.found += 1
                figures.right_class += detection["class"] == handle_class
                figures.errors_mm.append(1000 * distance)
                figures.classes[detection["class"]] = figures.classes.get(detection["class"], 0) + 1
        rows.append(figures.to_json())
    return rows


def format_table(rows: list[dict[str, Any]]) -> str:
    head = (f"{'scene':13} {'handles':>7} {'found':>6} {'class right':>11} {'centre error median':>20} {'p90':>6}"
            "  called")
    lines = [head, "-" * len(head)]
    for row in rows:
        called = ", ".join(f"{k} {v}" for k, v in sorted(row["called"].items()))
        lines.append(f"{row['preset']:13} {row['handles']:>7} {row['found']:>6} {row['right_class']:>11} "
                     f"{row['center_error_mm_median']:>17} mm {row['center_error_mm_p90']:>6}  {called}")
    return "\n".join(lines)
