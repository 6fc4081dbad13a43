"""``handlebt collect``: episodes of a tree, each appended to an experience store as it finishes."""

from __future__ import annotations

import argparse
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, cli_options, count, episode_options, load, scene_of


def register(sub: Any) -> None:
    collect = sub.add_parser("collect", help="run episodes and append each to an experience store")
    collect.add_argument("--episodes", type=count, required=True, help="how many episodes")
    collect.add_argument("--store", required=True, metavar="DB", help="the SQLite experience store (created if new)")
    collect.add_argument("--workers", type=count, default=1, help="processes running episodes (default 1)")
    episode_options(collect)
    collect.add_argument("--ray", nargs="?", const="local", metavar="ADDRESS",
                         help="run each episode as a Ray task: on a local Ray instance, or the cluster at ADDRESS "
                              "(needs handlebt[ray])")
    collect.set_defaults(handler=collect_command)


def collect_command(args: argparse.Namespace) -> int:
    from handlebt.executive.running import collect

    with cli_options(COLLECT_OPTIONS, {"set": "--set", "scene": "--scene-set", "faults": "--inject"}):
        tree = load(args.tree, dict(args.set))
        report = collect(tree, episodes=args.episodes, store=args.store, seed=args.seed, workers=args.workers,
                         scene=scene_of(args), faults=dict(args.inject), sensors=args.sensors,
                         max_sim_time=args.max_sim_time, ray=args.ray, engine=args.engine)
    print(report.summary())
    return EXIT_OK


COLLECT_OPTIONS = {"episodes": "--episodes", "store": "--store", "seed": "--seed", "workers": "--workers",
                   "scene": "--scene", "max_sim_time": "--max-sim-time", "engine": "--engine"}
"""The keywords of ``handlebt.collect`` that ``handlebt collect``'s options give, for its error messages."""
