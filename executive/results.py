"""The results pages: each table declared once, with the commands that measure it, rendered from their JSON.

Use ``handlebt results measure TABLE`` to run a table's commands and keep what they print, with when,
where and from which code (``docs/results/data/TABLE.json``); the docs site renders each page from that
file (``render``), so re-measuring a figure is running its command again, never editing prose. Every
rate is printed with its 95 % interval (Wilson's).
"""

from __future__ import annotations

import datetime
import json
import math
import os
import platform
import shlex
import statistics
import subprocess
import sys
from collections import Counter
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from handlebt.executive.simulation import ENGINES
from handlebt.models.experience import model_beside, store_files
from handlebt.models.task import OPEN_ENOUGH, ArticulationKind

DATA = Path("docs") / "results" / "data"
"""Where ``handlebt results measure`` keeps each table's measurements (relative to the checkout)."""

TEST_SEEDS = 200_000
"""The first test-split seed (see ``handlebt.executive.learning.splits``): figures are reported here."""


def wilson(successes: int, trials: int, z: float = 1.959964) -> tuple[float, float]:
    """The 95 % Wilson score interval of a rate (``successes`` of ``trials``); (0, 1) with no trials."""
    if trials == 0:
        return 0.0, 1.0
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (1 + z * z / trials)
    return max(0.0, centre - half), min(1.0, centre + half)


def rate(successes: int, trials: int) -> str:
    """A rate as a page prints it: ``92 % [81, 97] (46/50)``."""
    low, high = wilson(successes, trials)
    share = successes / trials if trials else 0.0
    return f"{100 * share:.0f} % [{100 * low:.0f}, {100 * high:.0f}] ({successes}/{trials})"


@dataclass(frozen=True)
class Measurement:
    """One command whose JSON output a table is made from, by its row's name."""

    row: str
    command: tuple[str, ...]
    """The ``handlebt`` command line, without ``handlebt`` (it must print one JSON object)."""
    fresh: tuple[str, ...] = ()
    """Files removed before the command runs, their folders made (a lifelong learner's store and model: it starts
    from nothing)."""


@dataclass(frozen=True)
class ResultsTable:
    """A results page: what it measures, the commands that measure it, and how its table is written."""

    name: str
    title: str
    intro: str
    measurements: tuple[Measurement, ...]
    render_rows: Callable[[dict[str, Any]], list[str]]
    """Markdown lines of the table, from each row's JSON by row name."""


def opened_within(episode: dict[str, Any], attempts: int) -> bool:
    """Whether an episode (as ``run --json`` prints it) opened its handle within its first ``attempts`` grasps,
    by the referee."""
    return any(g.get("outcome") == "grasp+pull" for g in episode.get("grasps", [])[:attempts])


def _run_command(tree: str, episodes: int, *extra: str, engine: str | None = None) -> tuple[str, ...]:
    """``handlebt run TREE`` on the test scenes, its result as JSON (a tree row's measurement)."""
    return ("run", tree, *(("--engine", engine) if engine else ()), "--episodes", str(episodes), "--seed",
            str(TEST_SEEDS), "--json", "--no-record", *extra)


def _peak_force_cells(episodes: list[dict[str, Any]]) -> str:
    """The median and the maximum of the episodes' attempts' peak forces, as two cells."""
    peaks = [g["peak_force"] for e in episodes for g in e.get("grasps", []) if g.get("peak_force") is not None]
    return f"{statistics.median(peaks):.0f} N | {max(peaks):.0f} N" if peaks else "– | –"


def _failure_reasons(episodes: list[dict[str, Any]]) -> Counter[str | None]:
    return Counter((e.get("failure") or {}).get("reason") for e in episodes if e["status"] != "SUCCESS")


def _failure_cell(reasons: Counter[str | None]) -> str:
    return ", ".join(f"`{reason}` {count}" for reason, count in reasons.most_common()) or "–"


def _tree_rows(results: dict[str, Any]) -> list[str]:
    lines = ["| tree | sampling | scenes | senses | pull | opened by the 1st attempt | ≤ 3 attempts | "
             "≤ 6 (after looking again) | tree succeeded | unreachable | attempts per episode | agreement | "
             "peak force, median | maximum | needed to open, median | "
             "wall time per episode |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row, data in results.items():
        tree, rest = row.split(" ", 1)
        sampling, _, variant = rest.partition(" ")
        episodes = data["episodes"]
        n = len(episodes)
        within = {k: sum(opened_within(e, k) for e in episodes) for k in (1, 3, 6)}
        succeeded = sum(e["status"] == "SUCCESS" for e in episodes)
        unreachable = sum((e.get("failure") or {}).get("reason") == "unreachable" for e in episodes)
        wall = sum(e["wall_time"] for e in episodes) / n
        agreement = "–" if data.get("agreement") is None else f"{data['agreement']:.2f}"
        changes = [c for c in variant.strip("()").split(", ") if c]  # the row's changes from the defaults, if any
        senses = next((c.removesuffix(" senses") for c in changes if c.endswith(" senses")), "realistic")
        pull = next((c.removesuffix(" pull") for c in changes if c.endswith(" pull")), "compliant")
        scenes = ", ".join(c for c in changes if not c.endswith((" senses", " pull"))) or "default"
        force = _peak_force_cells(episodes)
        needs = [g["needed_force"] for e in episodes for g in e.get("grasps", []) if g.get("needed_force") is not None]
        force += f" | {statistics.median(needs):.0f} N" if needs else " | –"
        lines.append(f"| {tree} | {sampling} | {scenes} | {senses} | {pull} | {rate(within[1], n)} | "
                     f"{rate(within[3], n)} | **{rate(within[6], n)}** | {rate(succeeded, n)} | {unreachable} | "
                     f"{data['mean_attempts']:.1f} | {agreement} | {force} | {wall:.2f} s |")
    return lines


TREES = ("open_drawer", "open_fridge", "open_lever_door", "open_knob_cabinet")


def _tree_measurements(episodes: int = 50) -> tuple[Measurement, ...]:
    def command(tree: str, *extra: str) -> tuple[str, ...]:
        return _run_command(tree, episodes, *extra)

    rows = [Measurement(f"{tree} {sampling}", command(tree, *extra))
            for tree in TREES for sampling, extra in (("learned", ()), ("uniform", ("--set", "model=null")))]
    rows += [Measurement(f"{tree} learned (stiff pull)", command(tree, "--set", "control=stiff")) for tree in TREES]
    rows += [Measurement(f"{tree} learned (ideal senses)", command(tree, "--sensors", "ideal")) for tree in TREES]
    pushed = ("--scene-set", "swing=push")  # lever doors in a wall's doorway, opening away from the robot
    rows += [Measurement("open_lever_door learned (doors that open away)", command("open_lever_door", *pushed)),
             Measurement("open_lever_door learned (doors that open away, stiff pull)",
                         command("open_lever_door", *pushed, "--set", "control=stiff"))]
    return tuple(rows)


KITCHEN_GOALS = {
    "fridge": (("fridge/",), "door"), "cupboard": (("cupboard/",), "door"), "door": (("pantry/",), "door"),
    "drawer": (("counter/",), "one drawer"), "every drawer": (("counter/",), "every drawer"),
}
"""What each kitchen row asks for: the articulations it is about (by name), and what counts as done."""
KITCHEN_DRAWER_LEFT_OPEN = 0.20  # m: a drawer of the counter left this far open counts (issue 44's bar)


def kitchen_done(episode: dict[str, Any], goal: str) -> bool:
    """Whether a kitchen episode (as ``run --json`` prints it) left what it was asked to open open, by the referee:
    a door at least 60°, one drawer ``OPEN_ENOUGH``, or every drawer of the counter ``KITCHEN_DRAWER_LEFT_OPEN``."""
    prefixes, kind = KITCHEN_GOALS[goal]
    openings = [v for k, v in episode.get("openings", {}).items() if k.startswith(prefixes)]
    if not openings:
        return False
    if kind == "door":
        return max(openings) >= OPEN_ENOUGH[ArticulationKind.DOOR]
    if kind == "one drawer":
        return max(openings) >= OPEN_ENOUGH[ArticulationKind.DRAWER]
    return min(openings) >= KITCHEN_DRAWER_LEFT_OPEN


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):.0f} s" if values else "–"


def _kitchen_rows(results: dict[str, Any]) -> list[str]:
    lines = ["| tree | asked for | senses | opened (by the referee) | tree succeeded | no base collision | "
             "arm collisions (episodes) | time searching, median | driving | opening | how the failures ended | "
             "wall time per episode |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row, data in results.items():
        tree, rest = row.split(" ", 1)
        goal, _, variant = rest.partition(" (")
        episodes = data["episodes"]
        n = len(episodes)
        done = sum(kitchen_done(e, goal) for e in episodes)
        succeeded = sum(e["status"] == "SUCCESS" for e in episodes)
        clear = sum(e.get("collisions", {}).get("base", 0) == 0 for e in episodes)
        arm = sum(e.get("collisions", {}).get("arm", 0) > 0 for e in episodes)
        times = {part: [sum(e.get("time", {}).get(c, 0.0) for c in categories) for e in episodes]
                 for part, categories in (("search", ("base", "perception")), ("drive", ("navigation",)),
                                          ("open", ("grasping", "articulation")))}
        failures = _failure_cell(_failure_reasons(episodes))
        senses = variant.removesuffix(")").removesuffix(" senses") or "realistic"
        wall = sum(e["wall_time"] for e in episodes) / n
        lines.append(f"| {tree} | {goal} | {senses} | **{rate(done, n)}** | {rate(succeeded, n)} | {rate(clear, n)} | "
                     f"{arm} | {_median(times['search'])} | {_median(times['drive'])} | {_median(times['open'])} | "
                     f"{failures} | {wall:.2f} s |")
    return lines


def _kitchen_measurements(episodes: int = 50) -> tuple[Measurement, ...]:
    def command(tree: str, *extra: str) -> tuple[str, ...]:
        return _run_command(tree, episodes, *extra)

    rows = [Measurement("open_fridge_in_kitchen fridge", command("open_fridge_in_kitchen")),
            Measurement("open_drawers_in_kitchen every drawer", command("open_drawers_in_kitchen"))]
    rows += [Measurement(f"open_in_kitchen {target}", command("open_in_kitchen", "--set", f"target={target}"))
             for target in ("drawer", "cupboard", "door")]
    rows.append(Measurement("open_fridge_in_kitchen fridge (ideal senses)",
                            command("open_fridge_in_kitchen", "--sensors", "ideal")))
    return tuple(rows)


def _engine_rows(results: dict[str, Any]) -> list[str]:
    trees = {row: data for row, data in results.items() if not row.startswith(("paper ", "perception ", "kitchen "))}
    lines = _engine_tree_rows(trees)
    rooms = {row.removeprefix("kitchen "): data for row, data in results.items() if row.startswith("kitchen ")}
    if rooms:
        lines += ["", "The kitchen trees on MuJoCo, on the 50 test kitchens (as on [the kitchen page](kitchen.md), "
                      "where PyBullet's are):", ""]
        lines += _kitchen_rows(rooms)
    looks = {row.removeprefix("perception "): data for row, data in results.items() if row.startswith("perception ")}
    if looks:
        lines += ["", "One look with the shipped detector (trained on PyBullet's renders alone) from where each test "
                      "scene puts the robot (`bench perception`, as on [its page](perception.md)), on each engine's "
                      "renders:", ""]
        lines += _perception_rows(looks)
    for row, data in results.items():
        if row.startswith("paper "):
            lines += ["", f"The paper's experiment learned on {row.removeprefix('paper ')} (`bench paper`, as on the "
                          "[paper's page](paper.md): each method trains on its own budget of training-split rollouts, "
                          "then is scored on the test scenes by one grasp attempt and one pull each):", "",
                      "| handle | method | training rollouts | grasped | grasped and opened |", "|---|---|---|---|---|"]
            lines += [f"| {r['handle']} | {r['method']} | {r['training_rollouts']} | "
                      f"{rate(r['grasps'], r['episodes'])} | **{rate(r['pulls'], r['episodes'])}** |"
                      for r in data["rows"]]
    return lines


def _engine_tree_rows(results: dict[str, Any]) -> list[str]:
    lines = ["| tree | engine | opened by the 1st attempt | ≤ 6 attempts | tree succeeded | unreachable | "
             "attempts per episode | agreement | peak force, median | maximum | how the failures ended | "
             "wall time per episode |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row, data in results.items():
        tree, engine = row.split(" ", 1)
        episodes = data["episodes"]
        n = len(episodes)
        within = {k: sum(opened_within(e, k) for e in episodes) for k in (1, 6)}
        succeeded = sum(e["status"] == "SUCCESS" for e in episodes)
        reasons = _failure_reasons(episodes)
        unreachable, failures, force = reasons.get("unreachable", 0), _failure_cell(reasons), _peak_force_cells(
            episodes)
        agreement = "–" if data.get("agreement") is None else f"{data['agreement']:.2f}"
        wall = sum(e["wall_time"] for e in episodes) / n
        lines.append(f"| {tree} | {engine} | {rate(within[1], n)} | **{rate(within[6], n)}** | {rate(succeeded, n)} | "
                     f"{unreachable} | {data['mean_attempts']:.1f} | {agreement} | {force} | {failures} | "
                     f"{wall:.2f} s |")
    return lines


def _engine_measurements(episodes: int = 50) -> tuple[Measurement, ...]:
    rows = [Measurement(f"{tree} {engine}", _run_command(tree, episodes, engine=engine))
            for tree in TREES for engine in ENGINES]
    rows += [Measurement(f"kitchen {tree} {goal}", _run_command(tree, episodes, engine="mujoco"))
             for tree, goal in (("open_fridge_in_kitchen", "fridge"), ("open_drawers_in_kitchen", "every drawer"))]
    rows += [Measurement(f"perception {engine}", ("bench", "perception", "--engine", engine, "--split", "test",
                                                  "--json")) for engine in ENGINES]
    rows.append(Measurement("paper mujoco", ("bench", "paper", "--engine", "mujoco", "--split", "test", "--replicate",
                                             "0", "--workers", "2", "--out", "runs/bench-paper-mujoco", "--json")))
    return tuple(rows)


def _fault_rows(results: dict[str, Any]) -> list[str]:
    lines = ["| fault injected | tree | episodes succeeded | attempts per episode | agreement | peak force, median | "
             "maximum | how the failures ended |",
             "|---|---|---|---|---|---|---|---|"]
    for row in results["faults"]["rows"]:
        n = row["episodes"]
        succeeded = round(row["success_rate"] * n)
        failures = ", ".join(f"`{reason}` {count}" for reason, count in sorted(row["failures"].items())) or "–"
        agreement = "–" if row["agreement"] is None else f"{row['agreement']:.2f}"
        peak = row.get("peak_force")
        force = f"{peak['median']:.0f} N | {peak['max']:.0f} N" if peak else "– | –"
        lines.append(f"| `{row['fault']}` | {row.get('tree', '–')} | {rate(succeeded, n)} | {row['mean_attempts']:.1f} "
                     f"| {agreement} | {force} | {failures} |")
    return lines


def _soak_rows(results: dict[str, Any]) -> list[str]:
    lines = ["| soak | episodes | memory after the first 100 | then at the end | growth | settled growth | "
             "open files | threads | episodes succeeded |", "|---|---|---|---|---|---|---|---|---|"]
    for name, soak in results.items():
        samples = soak["samples"]
        first = next(s for s in samples if s["episodes"] >= soak["every"])
        files = sorted({s["open_files"] for s in samples if s["episodes"] >= soak["every"]})
        threads = sorted({s["threads"] for s in samples if s["episodes"] >= soak["every"]})
        succeeded = round(soak["success_rate"] * soak["episodes"])
        recording = f" ({soak['recording_mb']:.0f} MB recorded)" if soak.get("recording_mb") else ""
        settled = f"{soak['settled_growth_mb']:+.0f} MB" if "settled_growth_mb" in soak else "–"
        lines.append(f"| {name}{recording} | {soak['episodes']} | {first['rss_mb']:.0f} MB | "
                     f"{samples[-1]['rss_mb']:.0f} MB | **{soak['rss_growth_mb']:+.0f} MB** | {settled} | "
                     f"{'–'.join(map(str, files))} | "
                     f"{'–'.join(map(str, threads))} | {rate(succeeded, soak['episodes'])} |")
    lines += ["", "Memory, open descriptors and threads every 100 episodes:", "",
              "| soak | " + " | ".join(str(s["episodes"]) for s in max(results.values(),
                                                                        key=lambda r: len(r["samples"]))["samples"])
              + " |", "|---|" + "---|" * max(len(r["samples"]) for r in results.values())]
    for name, soak in results.items():
        lines.append(f"| {name} | " + " | ".join(f"{s['rss_mb']:.0f} MB, {s['open_files']} files, {s['threads']} "
                                                 "threads" for s in soak["samples"]) + " |")
    return lines


def _perception_rows(results: dict[str, Any]) -> list[str]:
    lines = []
    for name, data in results.items():
        if len(results) > 1:
            lines += [f"**{name}**", ""]
        lines += ["| scene | handles | found | class right (of found) | centre error, median | 90th percentile | "
                  "called |", "|---|---|---|---|---|---|---|"]
        for row in data["rows"]:
            called = ", ".join(f"{kind} {count}" for kind, count in sorted(row["called"].items()))
            lines.append(f"| {row['preset']} | {row['handles']} | {rate(row['found'], row['handles'])} | "
                         f"{rate(row['right_class'], row['found'])} | {row['center_error_mm_median']} mm | "
                         f"{row['center_error_mm_p90']} mm | {called} |")
        lines.append("")
    return lines


PAPER_REPLICATES = 3
"""Replicates of the paper's experiment: each its own block of training and test scenes (see the splits)."""


def _paper_rows(results: dict[str, Any]) -> list[str]:
    replicates = [results[f"replicate {k}"]["rows"] for k in range(PAPER_REPLICATES) if f"replicate {k}" in results]
    first = replicates[0]
    head = " | ".join(f"replicate {k}" for k in range(len(replicates)))
    lines = [f"Grasped and opened (the paper's success), each replicate on its own 50 test scenes"
             f"{', and pooled' if len(replicates) > 1 else ''}; the first replicate's *grasped* beside it.", "",
             f"| handle | method | sampling | training rollouts | grasped (replicate 0) | {head} |"
             + (" pooled |" if len(replicates) > 1 else ""),
             "|---|---|---|---|---|" + "---|" * len(replicates) + ("---|" if len(replicates) > 1 else "")]
    for index, row in enumerate(first):
        same = [rows[index] for rows in replicates]
        assert all((r["handle"], r["method"]) == (row["handle"], row["method"]) for r in same)
        cells = " | ".join(f"**{rate(r['pulls'], r['episodes'])}**" for r in same)
        pooled = (f" {rate(sum(r['pulls'] for r in same), sum(r['episodes'] for r in same))} |"
                  if len(same) > 1 else "")
        lines.append(f"| {row['handle']} | {row['method']} | {row['sampling']} | {row['training_rollouts']} | "
                     f"{rate(row['grasps'], row['episodes'])} | {cells} |{pooled}")
    return lines


def _detector_rows(results: dict[str, Any]) -> list[str]:
    lines = []
    for name, data in results.items():
        runs = data["seeds"]
        classes = list(runs[0]["per_class"])
        lines += [f"**{name}**: mAP@0.5 {data['map50_mean']:.3f} on average over the seeds, {data['map50_min']:.3f} "
                  "at the worst seed.", "",
                  "| seed | mAP@0.5 | " + " | ".join(f"AP {c}" for c in classes) + " | centre error, median (p90) | "
                  "latency, median |", "|---|---|" + "---|" * len(classes) + "---|---|"]
        for run in runs:
            aps = " | ".join("–" if run["per_class"][c] is None else f"{run['per_class'][c]:.3f}" for c in classes)
            lines.append(f"| {run['seed']} | {run['map50']:.3f} | {aps} | {run['center_error_mm_median']} mm "
                         f"({run['center_error_mm_p90']} mm) | {run['latency_ms_median']} ms |")
        lines += ["", "Over the three seeds, each class: what became of its handles, and what its detections that are "
                      "not a handle lay on.", "",
                  "| class | handles | found | loose box | wrong class | not found | detections | on another handle "
                  "| duplicates | loose boxes | on the background |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for c in classes:
            missed = {key: sum(run["misses"][c][key] for run in runs) for key in runs[0]["misses"][c]}
            false = {key: sum(run["false_detections"][c][key] for run in runs)
                     for key in runs[0]["false_detections"][c]}
            lines.append(f"| {c} | {missed['handles']} | {rate(missed['found'], missed['handles'])} | "
                         f"{missed['loose_box']} | {missed['wrong_class']} | {missed['not_found']} | "
                         f"{false['detections']} | {false['another_handle']} | {false['duplicate']} | "
                         f"{false['loose_box']} | {false['background']} |")
        lines.append("")
    return lines


def _cost_rows(results: dict[str, Any]) -> list[str]:
    workers, recording = results["workers"], results["recording"]
    n = workers["workers"]
    return ["| what | without | with | ratio, measured in one run |", "|---|---|---|---|",
            f"| collecting {workers['episodes']} episodes: 1 process, then {n} | {workers['seconds_1']} s | "
            f"{workers[f'seconds_{n}']} s | **{workers['speedup']:.2f}× faster** (the same rows: "
            f"{'yes' if workers['same_rows'] else 'NO'}) |",
            f"| a rerun recording of {recording['episodes']} `{recording['tree']}` episodes (best of "
            f"{recording['repeats']}) | {recording['seconds_without']} s | {recording['seconds_with']} s | "
            f"**{recording['wall_ratio']:.2f}×** ({recording['recording_mb']} MB; the recorder itself "
            f"{100 * recording['recorder_share']:.1f} % of the run) |"]


def _speed_rows(results: dict[str, Any]) -> list[str]:
    speed = results["speed"]
    return ["| | median wall time per episode | physics | rendering the head camera |", "|---|---|---|---|",
            f"| `open_drawer`, the tree | {speed['tree_episode_s']:.3f} s | {speed['tree_physics_s']:.3f} s | "
            f"{speed['tree_render_s']:.3f} s |",
            f"| the same skills' motions, scripted (no tree; {speed.get('scripted_opened', '?')} of "
            f"{speed['episodes']} opened) | {speed['scripted_episode_s']:.3f} s | "
            f"{speed['scripted_physics_s']:.3f} s | – |",
            "", f"The tree's episode takes **{speed['ratio']:.2f}×** the scripted rollout's time, measured side by "
                f"side in one run ({speed['episodes']} episodes each, after one untimed of each"
                + (f"; each seed's episode and rollout run {speed['repeats']} times in turn, each timed by its fastest "
                   f"run; each round alone reads {', '.join(f'{r:.2f}' for r in speed['ratio_per_round'])}×"
                   if "repeats" in speed else "")
                + "); building a world "
                f"takes {1000 * speed['world_build_s']:.1f} ms; physics is {100 * speed['physics_share']:.0f} % of "
                "the tree's episode."
            + (f" A tree episode takes {speed['tree_cpu_s']:.2f} s of CPU (every thread's): "
               f"**{speed['rollouts_per_core_hour']:,} rollouts per core-hour**." if "tree_cpu_s" in speed else "")]


LIFELONG = (("open_drawer", "drawer"), ("open_fridge", "fridge"), ("grasp_and_pull", "drawer"),
            ("grasp_and_pull", "fridge"), ("grasp_and_pull", "knob_cabinet"), ("grasp_and_pull", "lever_door"))
"""The lifelong rows: each tree learning from nothing on its scene."""
LIFELONG_EARLY = 20  # the episodes counted apart, while the model is first being found


def _lifelong_measurements() -> tuple[Measurement, ...]:
    rows = []
    for tree, scene in LIFELONG:
        store = Path(f"runs/lifelong/{tree}-{scene}.sqlite")
        rows.append(Measurement(f"{tree} ({scene})", _run_command(tree, 50, "--scene", scene, "--learn", str(store)),
                                fresh=tuple(map(str, (*store_files(store), model_beside(store))))))
    return tuple(rows)


def _lifelong_rows(results: dict[str, Any]) -> list[str]:
    lines = [f"| tree (scene) | retries | opened, episodes 1–{LIFELONG_EARLY} | opened, episodes "
             f"{LIFELONG_EARLY + 1}–50 | first attempt opened, {LIFELONG_EARLY + 1}–50 | first refit after episode | "
             "robot's verdict right |", "|---|---|---|---|---|---|---|"]
    for tree, scene in LIFELONG:
        row = f"{tree} ({scene})"
        if row not in results:
            continue
        episodes, learning = results[row]["episodes"], results[row]["learning"]
        early, late = episodes[:LIFELONG_EARLY], episodes[LIFELONG_EARLY:]
        refits = learning["refits"]
        first = str(refits[0]["episode"]) if refits else "none"
        accuracy = learning.get("label_accuracy")
        lines.append(f"| {row} | {'no: one grasp' if tree == 'grasp_and_pull' else 'yes'} | "
                     f"{rate(sum(opened_within(e, 6) for e in early), len(early))} | "
                     f"**{rate(sum(opened_within(e, 6) for e in late), len(late))}** | "
                     f"{rate(sum(opened_within(e, 1) for e in late), len(late))} | {first} | "
                     f"{'–' if accuracy is None else f'{100 * accuracy:.0f} %'} |")
    return lines


TABLES = {table.name: table for table in (
    ResultsTable(
        "trees", "The shipped trees",
        "Each shipped tree on the 50 test scenes 200 000–200 049 (never used to choose a setting), in the "
        "default world (realistic senses, resisting mechanisms, kitchens' variety: `handlebt fields scenes` and "
        "`handlebt fields sensors`), with the shipped grasp models (learned) and sampling uniformly in the "
        "handle's box (`--set model=null`); the *stiff pull* rows are the baseline the compliant pull replaced "
        "(`--set control=stiff`: the hand carried along perception's first estimate of the drawer's line or the "
        "door's arc, whatever the handle does); the *ideal senses* rows are an ablation (`--sensors ideal`: exact "
        "depth, encoders, force and odometry, on the same scenes); the *doors that open away* rows are the lever "
        "door hung in a wall's doorway (`--scene-set swing=push`: the robot is not told, and pulls first). The "
        "*peak force* is the referee's: per attempt, "
        "the most net contact force between the robot and the furniture (ground truth, for scoring only); "
        "*needed to open* is the least force at the handle that starts what the attempt was aimed at, by its "
        "mechanism's declaration (static friction, a gasket's or catch's hold, the springs drawing it shut; not a "
        "lever's spring): no pull opens it with less. *Opened within k attempts* is the referee's "
        "verdict from ground truth; *unreachable* counts the episodes that ended so (a scene outside the "
        "robot's reach: counted in every rate, never dropped); *agreement* the share of attempts on which the "
        "robot's own verdict was the referee's; the wall time is this machine's.",
        _tree_measurements(), _tree_rows),
    ResultsTable(
        "kitchen", "A kitchen: search, cross the room, open",
        "The kitchen trees on the 50 test kitchens 200 000–200 049 (`scene: {preset: kitchen}`: a counter of "
        "drawers and a knob cupboard against the back wall, a fridge and a lever cupboard door against the side "
        "walls, clutter on the floor and the counter, each room's size, layout and fixtures drawn by its seed), "
        "the robot starting anywhere on the free floor, turned any way, told only what kind of thing to open. "
        "*Opened* is the referee's verdict on what was asked for, from the true joints at the end: the door "
        "at least 60°, a drawer 0.25 m, or every drawer of the counter left at least 0.20 m open. *No base "
        "collision*: the episodes in which the robot's base touched nothing but the floor (the referee counts "
        "each contact that begins between the base or the arm, not the hand, and the furniture, a wall or the "
        "clutter). The times are sim seconds by what was running: turning to look (*searching*), driving to a "
        "handle or to open floor (*driving*), and grasping and opening (*opening*). The ideal senses are an "
        "ablation.",
        _kitchen_measurements(), _kitchen_rows),
    ResultsTable(
        "lifelong", "A robot that keeps learning",
        "`handlebt run TREE --learn STORE` from an empty store on the 50 test scenes 200 000–200 049, one after "
        "another: after each episode the grasp model is refitted from the robot's own verdicts (never the "
        "referee's), and the next episode samples it. *Opened* is the referee's verdict (the handle opened within "
        "the tree's attempts: up to six with retries, one for `grasp_and_pull`, the paper's setting); the first "
        "refit comes once the store holds 10 attempts with 3 the robot judged opened; *verdict right* is how often "
        "the robot's verdict on an attempt was the referee's. In the default, realistic world; the shipped "
        "models play no part.",
        _lifelong_measurements(), _lifelong_rows),
    ResultsTable(
        "engines", "Two physics engines: the same trees on MuJoCo",
        "Each shipped tree, unchanged, with the shipped grasp models and detector, on the 50 test scenes "
        "200 000–200 049 in the default (realistic) world, on each engine (`--engine`): PyBullet, where everything "
        "shipped was chosen, and MuJoCo, where nothing was (the same scenes, robot interface and referee, built "
        "from the same declarations; MuJoCo's own contacts, solver, servos and renderer). *Opened* is the "
        "referee's verdict from each engine's ground truth; the *peak force* is the referee's (the most net "
        "contact force between the robot and the furniture in an attempt). What differs between the engines, and "
        "why, is on the [simulated world](../concepts/simulated-world.md#two-physics-engines) page.",
        _engine_measurements(), _engine_rows),
    ResultsTable(
        "faults", "Recovering from injected faults",
        "`open_drawer` (or the tree a row names) in the realistic world under each injected fault (on top of the "
        "realistic senses) at the level its row states, on 20 test scenes (200 000 and "
        "up; `handlebt fields faults` says what each fault does). The *stiff pull* rows are the baseline for the "
        "wrong estimates of what a handle is on (`axis_error`, `hinge_error`): the same faults, the hand carried "
        "along the wrong estimate. Every failure ends with a typed reason; "
        "*agreement* is the share of attempts on which the robot's verdict was the referee's; the *peak force* is "
        "the referee's (the most net contact force between the robot and the furniture in an attempt).",
        (Measurement("faults", ("bench", "faults", "--split", "test", "--json")),), _fault_rows),
    ResultsTable(
        "soak", "A thousand episodes in one process",
        "`open_drawer` on the test scenes from 200 000, one episode after another in one process on the world it "
        "reuses, the process's resident memory, open file descriptors and threads read every 100 episodes "
        "(`/proc`); with the recorder (every episode into one rerun file), the Groot2 publisher (no client "
        "attached) and the lifelong learner (refitting after every episode, from an empty store) each on in a run "
        "of its own. *Growth* is the memory at the end less the memory after the first 100 episodes, once the "
        "detector, the renderer and the allocator have warmed up; what a run must keep (each episode's result, "
        "the learner's attempts) is in it. Resident memory also counts garbage the collector has not reached yet "
        "and memory the C allocator keeps after a free; *settled growth* is the same of a second reading at each "
        "sample, taken once garbage is collected and the allocator has handed its free pages back (glibc's "
        "`malloc_trim`), so slack does not show in it and a leak does.",
        (Measurement("drawer, nothing on", ("bench", "soak", "--split", "test", "--json")),
         Measurement("drawer, recording", ("bench", "soak", "--split", "test", "--episodes", "300", "--record",
                                            "--json")),
         Measurement("drawer, Groot2 publisher", ("bench", "soak", "--split", "test", "--groot", "--json")),
         Measurement("drawer, learning", ("bench", "soak", "--split", "test", "--learn", "--json"))), _soak_rows),
    ResultsTable(
        "perception", "Finding handles: one look on the robot's own scenes",
        "`detect_handle` with the shipped detector, one look from where each test scene (200 000 and up, 20 per "
        "preset) puts the robot: how many of the handles in view it found (within 5 cm of the true centre), "
        "whether it called them by their class, and how far its 3D box's centre is from the true one (which, in "
        "the realistic world, includes the camera's calibration error of a few millimetres). The ideal senses are "
        "an ablation.",
        (Measurement("perception", ("bench", "perception", "--split", "test", "--json")),
         Measurement("perception (ideal senses)", ("bench", "perception", "--split", "test", "--sensors", "ideal",
                                                   "--json"))), _perception_rows),
    ResultsTable(
        "paper", "The paper's table, and the baselines",
        "The reference paper's experiment on each handle class: every method trains on its own budget of "
        "training-split rollouts, then is scored on 50 test scenes by one grasp attempt and one pull each "
        "(*grasped*: the referee saw both fingers hold; *grasped and opened*: the paper's success). `uniform` "
        "samples in the handle's inflated box; the `wmle-*` rows are W-MLE Gaussians with the paper's weights "
        "(5, 3, 1) or success-only ones; `cem` is a cross-entropy baseline; `lifelong` learns from the robot's "
        "own verdicts as it goes. The models, the learning curves and the grasp scatters are written under "
        "`runs/bench-paper-K/`; replicate 0's run also writes the shipped grasp models (`--ship`). In the default, "
        "realistic world.",
        tuple(Measurement(f"replicate {k}", ("bench", "paper", "--split", "test", "--replicate", str(k), "--workers",
                                             "2", "--out", f"runs/bench-paper-{k}", "--json", *(("--ship",) if k == 0
                                                                                              else ())))
              for k in range(PAPER_REPLICATES)), _paper_rows),
    ResultsTable(
        "detector", "The handle detector on held-out frames",
        "The shipped CNN (the dense network and its second stage, as `detect_handle` runs them) on 200 held-out "
        "rendered scenes of each of three seeds no training frame came from, the frames as the realistic camera "
        "delivers them (noise, holes; the ideal frames are an ablation): average precision at IoU 0.5, "
        "overall and per class, what it missed and where it saw a handle that is not there, the 3D centre error "
        "of the handles it found wholly in view, and its latency on one core. How the detector was chosen is "
        "in [the hand-measured account](perception-by-hand.md).",
        (Measurement("shipped detector", ("detector", "eval", "--seed", "100000", "--seed", "200000", "--seed",
                                          "300000", "--json")),
         Measurement("shipped detector, ideal frames", ("detector", "eval", "--seed", "100000", "--seed", "200000",
                                                        "--seed", "300000", "--sensors", "ideal", "--json"))),
        _detector_rows),
    ResultsTable(
        "speed", "Speed: a tree's episode beside a scripted rollout",
        "Where `open_drawer`'s time goes, beside a scripted rollout of the same task on the same scenes: the "
        "skills' own motions in the tree's order and with their declared settings, with no tree and no perception "
        "(the grasp placed from ground truth; `handlebt.executive.bench.scripted.scripted_skills`), both in one run "
        "so that the ratio does not depend on "
        "the machine's speed that hour. Wall times move by a third on this shared 2-core machine, and other work "
        "only slows a run down, so each seed runs three times and counts its fastest; the ratio is the figure to "
        "compare.",
        (Measurement("speed", ("bench", "speed", "--split", "test", "--json")),), _speed_rows),
    ResultsTable(
        "costs", "What collecting on more processes, and recording, cost",
        "Collection's speed-up from a process pool (the same rows either way, checked), and what writing a rerun "
        "recording adds to a run, each measured side by side in one run on this 2-core machine.",
        (Measurement("workers", ("bench", "workers", "--split", "test", "--workers", "2", "--json")),
         Measurement("recording", ("bench", "recording", "--split", "test", "--json"))), _cost_rows),
)}
"""Every results page, by name."""


def _machine() -> dict[str, Any]:
    return {"system": platform.system(), "machine": platform.machine(), "processor": platform.processor() or None,
            "cpus": os.cpu_count(), "python": platform.python_version()}


def measure(table: ResultsTable, data: Path = DATA, workers: int = 1,
            rows: Iterable[str] | None = None, progress: Callable[[str], None] | None = None) -> Path:
    """Run a table's commands (``workers`` at a time) and write their JSON, each with its command, date, machine
    and code, to ``data/NAME.json``; rows not asked for keep what they had. Returns the file."""
    from handlebt.executive.learning.provenance import git_commit
    from handlebt.models.experience import project_version

    commit = git_commit()  # the code the commands run, read before they start
    known = [m.row for m in table.measurements]
    wanted = set(rows) if rows is not None else set(known)
    unknown = sorted(wanted - set(known))
    if unknown:
        from handlebt.executive.core.diagnostics import InputError

        raise InputError.at("row", f"{table.name} has no row {unknown[0]!r}; expected one of: {', '.join(known)}",
                            line=0)
    path = data / f"{table.name}.json"
    kept = json.loads(path.read_text()) if path.is_file() else {"rows": {}}

    def one(measurement: Measurement) -> tuple[str, dict[str, Any]]:
        for stale in map(Path, measurement.fresh):
            stale.parent.mkdir(parents=True, exist_ok=True)
            stale.unlink(missing_ok=True)
        started = datetime.datetime.now(datetime.UTC)
        done = subprocess.run([sys.executable, "-m", "handlebt", *measurement.command], capture_output=True,
                              text=True, check=False)
        if not done.stdout.strip().startswith("{"):
            raise RuntimeError(f"`handlebt {shlex.join(measurement.command)}` printed no JSON: {done.stderr[-2000:]}")
        if progress is not None:
            progress(f"{table.name}: {measurement.row} done")
        return measurement.row, {"command": "handlebt " + shlex.join(measurement.command), "commit": commit,
                                 "date": started.isoformat(timespec="seconds"), "result": json.loads(done.stdout)}

    chosen = [m for m in table.measurements if m.row in wanted]
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for row, measured in pool.map(one, chosen):
            kept["rows"][row] = measured
    kept.update(table=table.name, machine=_machine(), handlebt=project_version(), commit=commit)
    kept["rows"] = {m.row: kept["rows"][m.row] for m in table.measurements if m.row in kept["rows"]}
    data.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(kept, separators=(",", ":")) + "\n")  # the raw measurements: compact
    return path


def render(table: ResultsTable, data: Path = DATA) -> str:
    """The table's page, from its measurements (a page that says how to measure them when there are none)."""
    path = data / f"{table.name}.json"
    lines = [f"# {table.title}", "", table.intro, ""]
    if not path.is_file():
        return "\n".join([*lines, f"_Not measured yet: run `handlebt results measure {table.name}`._", ""])
    kept = json.loads(path.read_text())
    measured = kept["rows"]
    lines += table.render_rows({row: m["result"] for row, m in measured.items()})
    machine = kept["machine"]
    dates = sorted(m["date"][:10] for m in measured.values())
    commits = {row: m.get("commit") or kept.get("commit") or "not a checkout" for row, m in measured.items()}
    code = (f"at {next(iter(commits.values()))}" if len(set(commits.values())) == 1 else
            "at the commit each row names")
    lines += ["", f"Measured {dates[0]}{'' if dates[0] == dates[-1] else ' to ' + dates[-1]} on {machine['cpus']} "
              f"CPUs ({machine['machine']}, Python {machine['python']}), handlebt {kept['handlebt']} {code}; "
              f"rates with their 95 % intervals (Wilson). Re-measure with `handlebt results measure "
              f"{table.name}`. The commands:", ""]
    lines += [f"- {row}: `{m['command']}`" + ("" if len(set(commits.values())) == 1 else f" (at {commits[row][:12]})")
              for row, m in measured.items()]
    return "\n".join([*lines, ""])
