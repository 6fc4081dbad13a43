"""``handlebt run``: episodes of a tree on the simulated robot, printed, recorded for rerun."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from handlebt.executive.cli.arguments import (
    DEFAULT_GROOT_PORT,
    EXIT_FAILED,
    EXIT_OK,
    cli_options,
    count,
    episode_options,
    load,
    option_error,
    port,
    positive,
    scene_of,
)
from handlebt.executive.core.diagnostics import InputError

if TYPE_CHECKING:
    from handlebt.executive.running import EpisodeDone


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
    from handlebt.executive.running import default_recording, run

    if args.no_record and (args.record or args.spawn):
        raise option_error("--no-record", "cannot be combined with --record or --spawn")
    with cli_options(RUN_OPTIONS, RUN_NAMED_OPTIONS):
        tree = load(args.tree, dict(args.set))
        record: Path | None = None if args.no_record else Path(args.record) if args.record else default_recording(
            tree, args.seed)
        if args.groot is not None and not args.json:
            print(f"Groot2: connect to 127.0.0.1:{args.groot} (Monitor mode)", flush=True)
        say = record is not None and not args.json
        try:
            report = run(tree, episodes=args.episodes, seed=args.seed, scene=scene_of(args),
                         faults=dict(args.inject), sensors=args.sensors, record=record, learn=args.learn,
                         groot=args.groot, pace=args.pace,
                         max_sim_time=args.max_sim_time, gui=args.gui, spawn=args.spawn, engine=args.engine,
                         on_episode=None if args.json else _print_episode)
        except InputError:
            raise  # nothing was recorded
        except BaseException:  # interrupted: what was recorded so far is kept
            if say and record is not None and record.exists():
                _print_recording(record)
            raise
        if say and record is not None:
            _print_recording(record)
    if args.json:
        print(json.dumps(report.to_json(), indent=2))
    else:
        print(report.summary())
    return EXIT_OK if report.succeeded == len(report.episodes) else EXIT_FAILED


RUN_OPTIONS = {"episodes": "--episodes", "seed": "--seed", "scene": "--scene", "record": "--record",
               "learn": "--learn", "groot": "--groot", "pace": "--pace", "max_sim_time": "--max-sim-time",
               "gui": "--gui", "spawn": "--spawn", "engine": "--engine"}
RUN_NAMED_OPTIONS = {"set": "--set", "scene": "--scene-set", "faults": "--inject"}
"""The keywords of ``handlebt.run`` that ``handlebt run``'s options give (alone, and with a name after them:
``faults detector_miss``), so that its errors name the options a person typed."""


def _print_recording(record: Path) -> None:
    from handlebt.executive.observers.recorder import recording_parts

    parts = recording_parts(record)
    if len(parts) > 1:
        files = (f"{record} and {len(parts) - 1} more part(s) to {parts[-1].name} (open them together with: rerun "
                 f"{record} {record.with_name(record.stem + '.part*' + record.suffix)})")
    else:
        files = f"{record} (open it with: rerun {record})"
    print(f"recording: {files}; replay log: {record.with_suffix('.btlog')} (Groot2's log replay)", flush=True)


def _print_episode(done: EpisodeDone) -> None:
    print(done.line(), flush=True)
