"""``handlebt run``: episodes of a tree on the simulated robot, printed, recorded for rerun."""

from __future__ import annotations

import argparse
import functools
import json
import os
import shutil
import sys
from pathlib import Path
from typing import Any

from executive.cli.arguments import (
    DEFAULT_GROOT_PORT,
    EXIT_FAILED,
    EXIT_OK,
    count,
    episode_options,
    load,
    open_store,
    option_error,
    port,
    positive,
    scene_override,
    tree_path,
)
from executive.core.tree_loader import file_safe
from models.task import agreement


def register(sub: Any) -> None:
    run = sub.add_parser("run", help="run a tree on the simulated robot")
    run.add_argument("--episodes", type=count, default=1, help="episodes to run, seeds seed..seed+N-1")
    episode_options(run)
    run.add_argument("--json", action="store_true", help="print the result as one JSON object")
    run.add_argument("--gui", action="store_true", help="show PyBullet's window (needs a display)")
    run.add_argument("--record", metavar="PATH", help="the rerun recording to write (default runs/TREE-SEED.rrd)")
    run.add_argument("--no-record", action="store_true", help="write no recording")
    run.add_argument("--spawn", action="store_true", help="also stream to a live rerun viewer (if installed)")
    run.add_argument("--groot", type=port, nargs="?", const=DEFAULT_GROOT_PORT, metavar="PORT",
                     help=f"serve the run to Groot2's live monitor (ZeroMQ on 127.0.0.1:PORT and PORT+1; "
                          f"default {DEFAULT_GROOT_PORT}); paces the run to real time unless --pace says otherwise")
    run.add_argument("--learn", metavar="STORE",
                     help="lifelong learning: refit the grasp model after every episode from the robot's own verdicts "
                          "(episodes go into the experience store STORE; the model is STORE's name with .model.yaml)")
    run.add_argument("--pace", type=positive, metavar="FACTOR",
                     help="hold simulation time to FACTOR x the wall clock (1: real time), to watch a run live")
    run.set_defaults(handler=run_command)


def run_command(args: argparse.Namespace) -> int:
    from executive.core.faults import active, parse_injections
    from executive.core.runner import DEFAULT_MAX_SIM_TIME, run_episodes
    from executive.simulation import simulated_world

    learned_model = _learned_model(args)
    tree = load(args.tree, {**dict(args.set), **({"model": str(learned_model)} if learned_model else {})})
    override = scene_override(args, tree.scene)
    world_factory = simulated_world
    if args.gui:
        if sys.platform.startswith("linux") and not os.environ.get("DISPLAY"):
            raise option_error("--gui", "no display (DISPLAY is not set); run without --gui for headless mode")
        world_factory = functools.partial(simulated_world, gui=True)
    faults = parse_injections(args.inject, tree.faults)
    recorder = _recorder(args, tree)
    observers: tuple[Any, ...] = ()
    learner = store = None
    results = []
    try:  # every input is valid by now: what is opened from here on is closed whatever happens
        observers = _watchers(args, tree, recorder)
        learner, store = _learner(args, learned_model)
        for result in run_episodes(tree, args.seed, args.episodes, world_factory, scene_override=override,
                                   max_sim_time=args.max_sim_time or DEFAULT_MAX_SIM_TIME,
                                   observers=observers, faults=faults):
            results.append(result)
            learned = ""
            if learner is not None:
                refit = learner.learn(result, tree, len(results) - 1)
                learned = (f"  | model: {refit.successes} successes of {refit.attempts} attempts, spread x"
                           f"{refit.scale:.2f}" if refit else "  | model: too few successes yet, sampling uniformly")
            if not args.json:
                print(f"episode {len(results)}/{args.episodes} {result.summary()}{learned}", flush=True)
    finally:
        for observer in observers or ((recorder,) if recorder is not None else ()):  # the recorder alone when
            observer.close()                                                          # the others failed to start
        if store is not None:
            store.close()
        if recorder is not None and not args.json:
            print(f"recording: {recorder.path} (open it with: rerun {recorder.path}); "
                  f"replay log: {recorder.path.with_suffix('.btlog')} (Groot2's log replay)", flush=True)
    succeeded = sum(r.succeeded for r in results)
    rate = succeeded / len(results)
    first = sum(r.report is not None and r.report.first_attempt_opened for r in results)
    attempts = sum(r.attempts for r in results) / len(results)
    if args.json:
        print(json.dumps({"tree": tree.name, "episodes": [r.to_json() for r in results],
                          "success_rate": rate, "first_attempt_rate": first / len(results),
                          "mean_attempts": attempts, "agreement": agreement(r.report for r in results),
                          "recording": str(recorder.path) if recorder else None, "faults": active(faults),
                          **({"learning": learner.to_json()} if learner else {})},
                         indent=2))
    else:
        grasping = (f"; the first grasp attempt opened it in {first}/{len(results)}; {attempts:.1f} attempts per "
                    "episode") if attempts else ""
        print(f"{tree.name}: {succeeded}/{len(results)} episodes succeeded ({rate:.0%}){grasping}")
    return EXIT_OK if succeeded == len(results) else EXIT_FAILED


def _learned_model(args: argparse.Namespace) -> Path | None:
    """The model file ``--learn STORE`` keeps refitting (STORE's name with ``.model.yaml``), once the tree is
    known to take it; None without ``--learn``."""
    if args.learn is None:
        return None
    if any(name == "model" for name, _ in args.set):
        raise option_error("--learn", "the learner sets the tree's `model` parameter; leave out --set model=...")
    from executive.core.yaml_source import load_yaml_file

    doc = load_yaml_file(tree_path(args.tree), args.tree)
    declared = doc.value.get("parameters") if doc is not None and doc.is_map else None
    if declared is None or not declared.is_map or "model" not in declared.value:
        raise option_error("--learn", f"{args.tree} has no `model` parameter for the learner to set; a tree learns "
                                      "when its sample_grasp takes `model: \"${model}\"` (as the shipped trees do)")
    from executive.learning.lifelong import model_beside

    return model_beside(Path(args.learn))


def _learner(args: argparse.Namespace, model: Path | None) -> tuple[Any, Any]:
    """The lifelong learner of ``--learn STORE`` and its store (both None without it)."""
    if model is None:
        return None, None
    import uuid

    from executive.learning.lifelong import LifelongLearner

    store = open_store(args.learn)
    batch = f"learn-{file_safe(Path(args.tree).stem)}-{args.seed}-{uuid.uuid4().hex[:8]}"
    learner = LifelongLearner(store, model, batch)
    learner.start()
    return learner, store


def _watchers(args: argparse.Namespace, tree: Any, recorder: Any) -> tuple[Any, ...]:
    """The run's observers: the recorder and its BT.CPP replay log, the Groot2 publisher, the pacer."""
    observers: list[Any] = []
    if recorder is not None:
        from executive.btcpp.btlog import BtLogWriter

        observers += [recorder, BtLogWriter(recorder.path.with_suffix(".btlog"), tree)]
    if args.groot is not None:
        from executive.btcpp.groot import GrootPublisher

        observers.append(GrootPublisher(tree, args.groot))
        if not args.json:
            print(f"Groot2: connect to 127.0.0.1:{args.groot} (Monitor mode)", flush=True)
    pace = args.pace if args.pace is not None else 1.0 if args.groot is not None else None
    if pace is not None:
        from executive.observers.pacer import Pacer

        observers.append(Pacer(pace))
    return tuple(observers)


def _recorder(args: argparse.Namespace, tree: Any) -> Any:
    """The run's recorder, or None with --no-record; its file's folder is made, problems are input errors."""
    if args.no_record:
        if args.record or args.spawn:
            raise option_error("--no-record", "cannot be combined with --record or --spawn")
        return None
    from executive.observers.recorder import Recorder

    path = Path(args.record) if args.record else Path("runs") / f"{file_safe(tree.name)}-{args.seed}.rrd"
    if path.is_dir():
        raise option_error("--record", f"{path} is a folder; expected a file such as run.rrd")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch()
    except OSError as exc:
        raise option_error("--record", f"cannot write {path}: {exc.strerror}") from None
    return Recorder(path, application=f"handlebt-{file_safe(tree.name)}", spawn=args.spawn and _can_spawn())


def _can_spawn() -> bool:
    """Whether a live viewer can start here; says why not on stderr (the file is recorded either way)."""
    if shutil.which("rerun") is None:
        print("handlebt: no rerun viewer on PATH (pip install rerun-sdk); recording to the file only",
              file=sys.stderr)
        return False
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        print("handlebt: no display for a live viewer (DISPLAY is not set); recording to the file only",
              file=sys.stderr)
        return False
    return True
