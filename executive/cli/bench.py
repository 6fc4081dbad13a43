"""``handlebt bench``: benchmarks that print measured figures (the docs' results tables come from these)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from handlebt.executive.cli.arguments import (
    EXIT_OK,
    cli_options,
    count,
    engine_option,
    load,
    option_error,
    sensors_option,
)
from handlebt.executive.loading import tree_path


def replicate(text: str) -> int:
    from handlebt.executive.learning.splits import REPLICATES

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value < REPLICATES:
        raise argparse.ArgumentTypeError(f"must be in [0, {REPLICATES}), got {value}")
    return value


def _first_seed(args: argparse.Namespace, episodes: int) -> int:
    """The first of the split's seeds for this replicate (the benches run consecutive seeds from it)."""
    from handlebt.executive.learning.splits import seeds

    return seeds(args.split, episodes, args.replicate)[0]

BENCHES = {
    "paper": "the reference paper's table, reproduced",
    "workers": "collection speed-up of a process pool",
    "recording": "what a rerun recording costs",
    "faults": "success under each injected fault",
    "physics": "physics steps per second and the CPU time of scripted episodes (no tree)",
    "sweep": "what a scripted grasp offset along each handle axis achieves (no tree)",
    "speed": "a tree episode's wall time beside a scripted rollout of the same task, world set-up, physics share",
    "perception": "how well detect_handle finds and places the handles of the robot's own scenes",
    "soak": "a thousand episodes in one process: its memory, open files and threads every 100",
}


def register(sub: Any) -> None:
    bench = sub.add_parser("bench", help="benchmarks that print measured figures")
    bench.add_argument("which", choices=tuple(BENCHES), help="; ".join(f"{k}: {v}" for k, v in BENCHES.items()))
    bench.add_argument("--tree", help="faults, soak: the tree to run (default trees/open_drawer.yaml)")
    bench.add_argument("--episodes", type=count, default=None,
                       help="rollouts per row (paper: default 50, the paper's; faults: 20) or per timing "
                            "(workers: 24, recording: 3, physics: 5, speed: 10, perception: 20 scenes per preset); "
                            "soak: in all (default 1000)")
    bench.add_argument("--split", choices=("validation", "test"), default="test",
                       help="the scenes scored: validation (for choosing settings) or test (what is reported; "
                            "default)")
    bench.add_argument("--replicate", type=replicate, default=0,
                       help="which block of each split's seeds (default 0): replicates share no scene")
    bench.add_argument("--ship", action="store_true",
                       help="paper: write the shipped grasp models (models/params) and the rollouts they were "
                            "fitted on")
    bench.add_argument("--handle", action="append", dest="handles", metavar="SCENE",
                       help="paper: a scene to learn on, drawer, fridge, knob_cabinet or lever_door (repeat for "
                            "several; default all four)")
    bench.add_argument("--workers", type=count, default=2, help="processes running episodes (default 2)")
    bench.add_argument("--out", help="paper: the folder for the store, models and figures (default runs/bench-paper); "
                                     "soak: the folder for its recording or store (default: a temporary one, removed)")
    bench.add_argument("--every", type=count, default=None,
                       help="soak: sample the process every this many episodes (default 100)")
    bench.add_argument("--record", action="store_true", help="soak: record every episode to one rerun recording")
    bench.add_argument("--groot", type=int, nargs="?", const=1667, default=None, metavar="PORT",
                       help="soak: serve Groot2's live monitor (on PORT and PORT+1, default 1667), unpaced")
    bench.add_argument("--learn", action="store_true",
                       help="soak: learn a grasp model after every episode, from a store it starts empty")
    bench.add_argument("--repeats", type=count, default=3,
                       help="speed: runs of each seed's episode and rollout, each timed by its fastest (default 3)")
    bench.add_argument("--json", action="store_true", help="print the rows as one JSON object")
    sensors_option(bench)
    engine_option(bench)
    bench.set_defaults(handler=bench_command)


SENSING_BENCHES = ("perception", "faults")
"""The benches ``--sensors`` applies to (the others run in the default, realistic world)."""
ENGINE_BENCHES = ("paper", "faults", "perception")
"""The benches ``--engine`` applies to (the others measure PyBullet's world: its speed, its costs, a soak)."""


def bench_command(args: argparse.Namespace) -> int:
    if args.which != "soak":
        for name in SOAK_OPTIONS:
            if getattr(args, name) not in (None, False):
                raise option_error(f"--{name}", "applies to bench soak only")
    if args.sensors is not None and args.which not in SENSING_BENCHES:
        raise option_error("--sensors", f"bench {args.which} runs in the default (realistic) world; --sensors "
                                        f"applies to: {', '.join(SENSING_BENCHES)}")
    if args.engine != "pybullet" and args.which not in ENGINE_BENCHES:
        raise option_error("--engine", f"bench {args.which} measures the PyBullet world; --engine applies to: "
                                       f"{', '.join(ENGINE_BENCHES)}")
    if args.engine != "pybullet":
        from handlebt.executive.simulation import check_engine

        with cli_options({"engine": "--engine"}, {}):
            check_engine(args.engine)
    return {"paper": _paper, "workers": _workers, "recording": _recording, "faults": _faults,
            "physics": _physics, "sweep": _sweep, "speed": _speed, "perception": _perception,
            "soak": _soak}[args.which](args)


SOAK_OPTIONS = ("every", "record", "groot", "learn")


def _soak(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.soak import EVERY, TREE, bench_soak, format_soak

    episodes = args.episodes or 1000
    tree = tree_path(args.tree) if args.tree else TREE
    load(str(tree))

    def progress(sample: Any, successes: int) -> None:
        print(f"soak: {sample.episodes}/{episodes} episodes, {successes} succeeded; {sample.rss_mb:.1f} MB "
              f"({sample.settled_rss_mb:.1f} MB settled), "
              f"{sample.open_files} files, {sample.threads} threads", file=sys.stderr, flush=True)

    figures = bench_soak(episodes, _first_seed(args, episodes), every=args.every or EVERY, tree_path=tree,
                         record=args.record, groot=args.groot, learn=args.learn,
                         out=Path(args.out) if args.out else None, progress=progress)
    return _print(args, figures, format_soak(figures))


def _perception(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.perception import bench_perception, format_table

    episodes = args.episodes or 20
    rows = bench_perception(episodes, _first_seed(args, episodes), sensors=args.sensors, engine=args.engine)
    return _print(args, {"rows": rows}, format_table(rows))


def _speed(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.speed import bench_speed

    figures = bench_speed(args.episodes or 10, _first_seed(args, args.episodes or 10), args.repeats)
    return _print(args, figures, (
        f"{figures['episodes']} drawer episodes, each the fastest of {figures['repeats']} runs: a tree episode "
        f"{figures['tree_episode_s']} s, a scripted rollout {figures['scripted_episode_s']} s (ratio "
        f"{figures['ratio']}; each round's: {', '.join(map(str, figures['ratio_per_round']))}; "
        f"{figures['scripted_opened']} of the "
        f"{figures['episodes']} scripted rollouts opened their drawer); building the world {figures['world_build_s']} "
        f"s; physics {figures['physics_share']:.0%} of the tree episodes' time; a median tree episode's physics "
        f"{figures['tree_physics_s']} s and renders {figures['tree_render_s']} s, a scripted rollout's physics "
        f"{figures['scripted_physics_s']} s; {figures['tree_cpu_s']} s of CPU a tree episode: "
        f"{figures['rollouts_per_core_hour']} rollouts per core-hour"))


def _print(args: argparse.Namespace, figures: dict[str, Any], text: str) -> int:
    print(json.dumps(figures, indent=2) if args.json else text)
    return EXIT_OK


def _faults(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.faults import TREE, bench_faults, format_table

    tree = tree_path(args.tree) if args.tree else TREE
    load(str(tree))
    report = bench_faults(args.episodes or 20, _first_seed(args, args.episodes or 20), args.workers, tree,
                          sensors=args.sensors, engine=args.engine)
    return _print(args, report, format_table(report))


def _recording(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.recording import bench_recording

    figures = bench_recording(args.episodes or 3, _first_seed(args, args.episodes or 3))
    return _print(args, figures, (
        f"{figures['tree']}, {figures['episodes']} episodes, best of {figures['repeats']}: "
        f"{figures['seconds_without']} s without a recording, {figures['seconds_with']} s with "
        f"({figures['recording_mb']} MB; wall ratio {figures['wall_ratio']}); the recorder itself "
        f"takes {figures['recorder_share']:.1%} of the run's time (median run)"))


def _workers(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.workers import bench_workers

    figures = bench_workers(args.episodes or 24, max(2, args.workers), _first_seed(args, args.episodes or 24))
    n = figures["workers"]
    return _print(args, figures, (
        f"collect {figures['episodes']} episodes: 1 worker {figures['seconds_1']} s, {n} workers "
        f"{figures[f'seconds_{n}']} s: {figures['speedup']}x faster; same rows: {figures['same_rows']}"))


def _physics(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.physics import speed

    speed(args.episodes or 5)
    return EXIT_OK


def _sweep(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.physics import sweep

    sweep()
    return EXIT_OK


def _paper(args: argparse.Namespace) -> int:
    from handlebt.executive.bench.paper import HANDLES, bench_paper, format_table
    from handlebt.executive.learning.splits import Split

    out = Path(args.out or "runs/bench-paper")
    if out.exists() and not out.is_dir():
        raise option_error("--out", f"{out} is a file; expected a folder")
    episodes = args.episodes or 50
    if 2 * episodes > 10_000:
        raise option_error("--episodes", f"{episodes} per row needs {2 * episodes} training scenes; a replicate's "
                                         "block holds 10000")
    ship = Path(__file__).resolve().parents[2] / "models" / "params" if args.ship else None
    handles = tuple(dict.fromkeys(args.handles)) if args.handles else tuple(HANDLES)
    for handle in handles:
        if handle not in HANDLES:
            raise option_error("--handle", f"no bench for {handle!r}; expected one of {', '.join(HANDLES)}")
    if args.ship and args.engine != "pybullet":
        raise option_error("--ship", "the shipped grasp models are learned on PyBullet; --ship applies to it alone")
    report = bench_paper(episodes, args.replicate, Split(args.split), args.workers, out, ship=ship, handles=handles,
                         engine=args.engine)
    summary = {"rows": [r.to_json() for r in report["rows"]], "curves": [c.to_json() for c in report["curves"]],
               "figures": report["figures"], "models": report["models"], "store": report["store"],
               "shipped": report["shipped"]}
    shipped = f"\nshipped: {', '.join(report['shipped'])}" if report["shipped"] else ""
    return _print(args, summary, f"{format_table(report['rows'])}\nfigures: {', '.join(report['figures'])}"
                                 f"{shipped}\nmodels (each with its provenance): {out}")
