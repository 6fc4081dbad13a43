"""The ``handlebt`` command line: run, collect, train, bench, validate, show, schema, nodes.

Exit codes: 0 success (every episode succeeded), 1 some episode failed, 2 invalid input,
130/143 interrupted.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
import shutil
import signal
import sys
from collections.abc import Sequence
from typing import Any

from executive.diagnostics import InputError

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 0 <= value < 2**31:
        raise argparse.ArgumentTypeError(f"must be in [0, 2^31), got {value}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not 0 < value < 1e6:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return value


def _assignment(text: str) -> tuple[str, str]:
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name.strip(), value


def _episode_options(command: argparse.ArgumentParser) -> None:
    """The options of every command that runs episodes of a tree."""
    command.add_argument("tree", help="the tree file (YAML)")
    command.add_argument("--seed", type=_seed, default=0, help="seed of the first episode (default 0)")
    command.add_argument("--scene", metavar="PRESET", help="scene preset, overriding the tree's scene: block")
    command.add_argument("--set", type=_assignment, action="append", default=[], metavar="NAME=VALUE",
                         help="set one of the tree's parameters: (repeatable), e.g. --set policy=index")
    command.add_argument("--inject", type=_assignment, action="append", default=[], metavar="FAULT=LEVEL",
                         help="inject a fault (repeatable), e.g. --inject detector_miss=0.3; see README")
    command.add_argument("--max-sim-time", type=_seconds, default=None, metavar="S",
                         help="sim-time limit per episode in seconds (default 120)")


def _scene_override(args: argparse.Namespace) -> dict[str, Any] | None:
    """``--scene PRESET`` as a scene override (None without it); an unknown preset is an input error."""
    if not args.scene:
        return None
    from executive.scene_check import check_preset

    check_preset(args.scene, "--scene")
    return {"preset": args.scene}


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="handlebt",
        description="Run YAML behaviour trees that open drawers and doors on a simulated robot.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="run a tree on the simulated robot")
    run.add_argument("--episodes", type=_count, default=1, help="episodes to run, seeds seed..seed+N-1")
    _episode_options(run)
    run.add_argument("--json", action="store_true", help="print the result as one JSON object")
    run.add_argument("--gui", action="store_true", help="show PyBullet's window (needs a display)")
    run.add_argument("--record", metavar="PATH", help="the rerun recording to write (default runs/TREE-SEED.rrd)")
    run.add_argument("--no-record", action="store_true", help="write no recording")
    run.add_argument("--spawn", action="store_true", help="also stream to a live rerun viewer (if installed)")

    collect = sub.add_parser("collect", help="run episodes and append each to an experience store")
    collect.add_argument("--episodes", type=_count, required=True, help="how many episodes")
    collect.add_argument("--store", required=True, metavar="DB", help="the SQLite experience store (created if new)")
    collect.add_argument("--workers", type=_count, default=1, help="processes running episodes (default 1)")
    _episode_options(collect)
    collect.add_argument("--ray", nargs="?", const="local", metavar="ADDRESS",
                         help="run each episode as a Ray task: on a local Ray instance, or the cluster at ADDRESS "
                              "(needs handlebt[ray])")

    train = sub.add_parser("train", help="fit a W-MLE grasp model to the store's attempts on a handle class")
    train.add_argument("--store", required=True, metavar="DB", help="the experience store to read")
    train.add_argument("--handle", required=True, metavar="CLASS",
                       help="handle class: horizontal_bar, vertical_bar, knob, lever")
    train.add_argument("--out", required=True, metavar="FILE", help="the model file to write (YAML)")
    train.add_argument("--weights", default="5,3,1", metavar="W",
                       help="weights of grasp+pull,grasp,fail (default 5,3,1, the paper's) or paper, no_fail, "
                            "success_only")
    train.add_argument("--rounds", type=_count, default=1,
                       help="refits; each after the first samples the model for --batch new episodes of --tree")
    train.add_argument("--tree", help="the tree later rounds run; it takes the model as its `model` parameter")
    train.add_argument("--batch", type=_count, default=25, help="episodes per later round (default 25)")
    train.add_argument("--scene", metavar="PRESET", help="scene preset for later rounds")
    train.add_argument("--seed", type=_seed, default=0, help="seed of later rounds' episodes (default 0)")
    train.add_argument("--workers", type=_count, default=1, help="processes for later rounds (default 1)")

    bench = sub.add_parser("bench", help="benchmarks that print measured figures")
    bench.add_argument("which", choices=("paper", "workers", "recording", "faults"),
                       help="paper: the reference paper's table, reproduced; workers: collection speed-up of a "
                            "process pool; recording: what a rerun recording costs; faults: success under "
                            "each injected fault")
    bench.add_argument("--tree", help="faults: the tree to run (default trees/open_drawer.yaml)")
    bench.add_argument("--episodes", type=_count, default=None,
                       help="rollouts per row (paper: default 50, the paper's; faults: 20) or per timing "
                            "(workers: 24, recording: 3)")
    bench.add_argument("--seed", type=_seed, default=0, help="first seed (default 0)")
    bench.add_argument("--workers", type=_count, default=2, help="processes running episodes (default 2)")
    bench.add_argument("--out", default="runs/bench-paper", help="folder for the store, models and figures")
    bench.add_argument("--json", action="store_true", help="print the rows as one JSON object")

    detector = sub.add_parser("detector", help="train or evaluate the CNN handle detector")
    detector.add_argument("action", choices=("train", "eval"))
    detector.add_argument("--frames", type=_count, default=None,
                          help="train: rendered frames (default 5000, as the shipped weights)")
    detector.add_argument("--steps", type=_count, default=None,
                          help="train: batches of 32 random crops (default 6000, as the shipped weights)")
    detector.add_argument("--scenes", type=_count, default=200, help="eval: held-out scenes (default 200)")
    detector.add_argument("--seed", type=_seed, default=None,
                          help="seed of the scenes (default: 1 to train, 100000 to evaluate: never the same)")
    detector.add_argument("--weights", default=None, help="the weights file (default: the shipped one)")
    detector.add_argument("--json", action="store_true", help="eval: print the figures as one JSON object")

    validate = sub.add_parser("validate", help="check tree files and report every problem")
    validate.add_argument("trees", nargs="+", help="tree files")

    show = sub.add_parser("show", help="display a tree's structure")
    show.add_argument("tree")
    show.add_argument("--format", choices=("unicode", "dot", "svg", "png"), default="unicode")
    show.add_argument("--output", "-o", help="file to write (svg/png default: NAME.FORMAT)")

    sub.add_parser("schema", help="print the JSON Schema of the tree format")

    nodes = sub.add_parser("nodes", help="list every node type with its parameters")
    nodes.add_argument("--json", action="store_true")
    return parser


def _load(path: str, overrides: dict[str, str] | None = None) -> Any:
    from executive.scene_check import validate_scene
    from executive.tree_loader import load_tree

    return load_tree(path, scene_validator=validate_scene, overrides=overrides)


def _run(args: argparse.Namespace) -> int:
    from executive.faults import active, parse_injections
    from executive.runner import DEFAULT_MAX_SIM_TIME, run_episodes
    from executive.world import simulated_world

    tree = _load(args.tree, dict(args.set))
    override = _scene_override(args)
    world_factory = simulated_world
    if args.gui:
        if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            raise InputError.at("--gui", "no display (DISPLAY is not set); run without --gui for headless mode",
                                  line=0)
        world_factory = functools.partial(simulated_world, gui=True)
    faults = parse_injections(args.inject, tree.faults)
    recorder = _recorder(args, tree)
    results = []
    max_sim_time = args.max_sim_time or DEFAULT_MAX_SIM_TIME
    try:
        for result in run_episodes(tree, args.seed, args.episodes, scene_override=override,
                                   max_sim_time=max_sim_time, world_factory=world_factory,
                                   observers=(recorder,) if recorder else (), faults=faults):
            results.append(result)
            if not args.json:
                _print_episode(result, len(results), args.episodes)
    finally:
        if recorder is not None:
            recorder.close()
            if not args.json:
                print(f"recording: {recorder.path} (open it with: rerun {recorder.path})", flush=True)
    succeeded = sum(r.status == "SUCCESS" for r in results)
    rate = succeeded / len(results)
    first = sum(bool(r.grasps) and r.grasps[0]["outcome"] == "grasp+pull" for r in results)
    attempts = sum(r.attempts for r in results) / len(results)
    if args.json:
        print(json.dumps({"tree": tree.name, "episodes": [r.to_json() for r in results],
                          "success_rate": rate, "first_attempt_rate": first / len(results),
                          "mean_attempts": attempts, "recording": str(recorder.path) if recorder else None,
                          "faults": active(faults)},
                         indent=2))
    else:
        grasping = (f"; the first grasp attempt opened it in {first}/{len(results)}; {attempts:.1f} attempts per "
                    "episode") if attempts else ""
        print(f"{tree.name}: {succeeded}/{len(results)} episodes succeeded ({rate:.0%}){grasping}")
    return EXIT_OK if succeeded == len(results) else EXIT_FAILED


def _recorder(args: argparse.Namespace, tree: Any) -> Any:
    """The run's recorder, or None with --no-record; its file's folder is made, problems are input errors."""
    if args.no_record:
        if args.record or args.spawn:
            raise InputError.at("--no-record", "cannot be combined with --record or --spawn", line=0)
        return None
    from pathlib import Path

    from executive.recorder import Recorder

    path = Path(args.record) if args.record else Path("runs") / f"{_file_safe(tree.name)}-{args.seed}.rrd"
    if path.is_dir():
        raise InputError.at("--record", f"{path} is a folder; expected a file such as run.rrd", line=0)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch()
    except OSError as exc:
        raise InputError.at("--record", f"cannot write {path}: {exc.strerror}", line=0) from None
    spawn = args.spawn
    if spawn and shutil.which("rerun") is None:
        print("handlebt: no rerun viewer on PATH (pip install rerun-sdk); recording to the file only",
              file=sys.stderr)
        spawn = False
    if spawn and sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or
                                                           os.environ.get("WAYLAND_DISPLAY")):
        print("handlebt: no display for a live viewer (DISPLAY is not set); recording to the file only",
              file=sys.stderr)
        spawn = False
    return Recorder(path, application=f"handlebt-{_file_safe(tree.name)}", spawn=spawn)


def _file_safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name) or "tree"


def _open_store(path: str) -> Any:
    from models.experience import ExperienceStore

    return ExperienceStore(path)


def _collect(args: argparse.Namespace) -> int:
    from executive.collect import collect
    from executive.faults import parse_injections
    from executive.runner import DEFAULT_MAX_SIM_TIME, episode_seeds

    tree = _load(args.tree, dict(args.set))
    faults = parse_injections(args.inject, tree.faults)
    override = _scene_override(args)
    with _open_store(args.store) as store:
        before = store.count()
        batch, results = collect(tree, episode_seeds(args.seed, args.episodes), store, args.workers, override,
                                 args.max_sim_time or DEFAULT_MAX_SIM_TIME, faults=faults, ray_address=args.ray)
        total = store.count()
    succeeded = sum(r.status == "SUCCESS" for r in results)
    print(f"{tree.name}: {succeeded}/{len(results)} episodes succeeded; wrote {total - before} rows (batch "
          f"{batch}) to {args.store}, which now holds {total}")
    return EXIT_OK


def _train(args: argparse.Namespace) -> int:
    from pathlib import Path

    from executive.training import train
    from models.grasp_model import parse_weights

    try:
        weights = parse_weights(args.weights)
    except ValueError as exc:
        raise InputError.at("--weights", str(exc), line=0) from None
    if args.rounds > 1 and not args.tree:
        raise InputError.at("--rounds", "rounds after the first run new episodes: give the --tree to run", line=0)
    override = _scene_override(args)
    out = Path(args.out)
    if out.is_dir() or not out.parent.exists():
        raise InputError.at("--out", f"cannot write {out}: expected a file path in an existing folder", line=0)
    if args.tree:
        _load(args.tree, {"model": "null"})  # a tree that cannot take the model fails before any fitting
    with _open_store(args.store) as store:
        train(store, args.handle, out, weights, args.rounds, (lambda sets: _load(args.tree, sets)), args.batch,
              args.seed, args.workers, override)
    return EXIT_OK


def _bench(args: argparse.Namespace) -> int:
    from pathlib import Path

    from executive.bench_paper import bench_paper, format_table

    if args.which == "faults":
        from executive.bench_faults import TREE, bench_faults
        from executive.bench_faults import format_table as faults_table

        tree = Path(args.tree) if args.tree else TREE
        _load(str(tree))
        report = bench_faults(args.episodes or 20, args.seed, args.workers, tree)
        print(json.dumps(report, indent=2) if args.json else faults_table(report))
        return EXIT_OK
    if args.which == "recording":
        from executive.bench_recording import bench_recording

        figures = bench_recording(args.episodes or 3, args.seed)
        if args.json:
            print(json.dumps(figures, indent=2))
        else:
            print(f"{figures['tree']}, {figures['episodes']} episodes, best of {figures['repeats']}: "
                  f"{figures['seconds_without']} s without a recording, {figures['seconds_with']} s with "
                  f"({figures['recording_mb']} MB; wall ratio {figures['wall_ratio']}); the recorder itself "
                  f"takes {figures['recorder_share']:.1%} of the run's time (median run)")
        return EXIT_OK
    if args.which == "workers":
        from executive.bench_workers import bench_workers

        figures = bench_workers(args.episodes or 24, max(2, args.workers), args.seed)
        if args.json:
            print(json.dumps(figures, indent=2))
        else:
            n = figures["workers"]
            print(f"collect {figures['episodes']} episodes: 1 worker {figures['seconds_1']} s, {n} workers "
                  f"{figures[f'seconds_{n}']} s: {figures['speedup']}x faster; same rows: {figures['same_rows']}")
        return EXIT_OK
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError.at("--out", f"{out} is a file; expected a folder", line=0)
    report = bench_paper(args.episodes or 50, args.seed, args.workers, out)
    if args.json:
        print(json.dumps({"rows": [r.to_json() for r in report["rows"]], "figures": report["figures"],
                          "models": report["models"], "store": report["store"]}, indent=2))
    else:
        print(format_table(report["rows"]))
        print(f"figures: {', '.join(report['figures'])}")
    return EXIT_OK


def _detector(args: argparse.Namespace) -> int:
    from pathlib import Path

    from executive.detector_tools import EVAL_SEED, FRAMES, STEPS, TRAIN_SEED, evaluate, train_detector
    from models.detector import WEIGHTS

    weights = Path(args.weights) if args.weights else WEIGHTS
    if args.action == "train":
        if weights.is_dir() or not weights.parent.exists():
            raise InputError.at("--weights", f"cannot write {weights}: expected a file in an existing folder", line=0)
        report = train_detector(args.frames or FRAMES, args.steps or STEPS,
                                TRAIN_SEED if args.seed is None else args.seed, weights)
        print(f"trained on {report['frames']} frames for {report['steps']} steps in {report['seconds']} s; "
              f"final loss {report['loss'][-1]}; wrote {report['weights']}")
        return EXIT_OK
    if not weights.is_file():
        raise InputError.at("--weights", f"no weights at {weights}; train them with `handlebt detector train`",
                            line=0)
    try:
        figures = evaluate(args.scenes, EVAL_SEED if args.seed is None else args.seed, weights)
    except ValueError as exc:
        raise InputError.at("--weights", f"{weights}: {exc}", line=0) from None
    if args.json:
        print(json.dumps(figures, indent=2))
    else:
        per_class = ", ".join(f"{k} {v}" for k, v in figures["per_class"].items())
        print(f"{figures['scenes']} held-out scenes: mAP@0.5 {figures['map50']} ({per_class}); 3D centre error "
              f"median {figures['center_error_mm_median']} mm, p90 {figures['center_error_mm_p90']} mm; "
              f"{figures['latency_ms_median']} ms per frame on one thread")
    return EXIT_OK


def _print_episode(result: Any, index: int, total: int) -> None:
    reason = ""
    if result.failure:
        reason = f"  reason={result.failure.get('reason')} at {result.failure.get('node')!r}"
    opened = f"{math.degrees(result.opened):.1f} deg" if result.kind == "door" else f"{result.opened:.3f} m"
    print(f"episode {index}/{total} seed={result.seed}: {result.status}  grasped={result.grasped} "
          f"opened={opened}  attempts={result.attempts}  ticks={result.ticks} "
          f"sim={result.sim_time:.2f}s wall={result.wall_time:.2f}s{reason}", flush=True)


def _validate(args: argparse.Namespace) -> int:
    problems = 0
    for path in args.trees:
        try:
            _load(path)
        except InputError as exc:
            problems += len(exc.diagnostics)
            print(exc, file=sys.stderr)
        else:
            print(f"{path}: ok")
    return EXIT_INPUT if problems else EXIT_OK


def _show(args: argparse.Namespace) -> int:
    from executive.display import render

    return render(_load(args.tree), args.format, args.output)


def _nodes(args: argparse.Namespace) -> int:
    from executive.node_docs import describe_nodes, nodes_as_json

    if args.json:
        print(json.dumps(nodes_as_json(), indent=2))
    else:
        print(describe_nodes())
    return EXIT_OK


def _schema(args: argparse.Namespace) -> int:
    from executive.schema import tree_schema

    print(json.dumps(tree_schema(), indent=2))
    return EXIT_OK


COMMANDS = {"run": _run, "collect": _collect, "train": _train, "bench": _bench, "detector": _detector,
            "validate": _validate,
            "show": _show, "schema": _schema, "nodes": _nodes}


def _on_sigterm(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``handlebt`` console script."""
    args = _parser().parse_args(argv)
    signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        return COMMANDS[args.command](args)
    except InputError as exc:
        print(exc, file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("handlebt: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())

