"""``handlebt collect``: episodes of a tree, each appended to an experience store as it finishes."""

from __future__ import annotations

import argparse
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, count, episode_options, load, open_store, scene_override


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
    from handlebt.executive.core.faults import parse_injections
    from handlebt.executive.core.runner import DEFAULT_MAX_SIM_TIME, episode_seeds
    from handlebt.executive.learning.collect import collect

    tree = load(args.tree, dict(args.set))
    faults = parse_injections(args.inject, tree.faults)
    override = scene_override(args, tree.scene)
    with open_store(args.store) as store:
        before = store.count()
        batch, results = collect(tree, episode_seeds(args.seed, args.episodes), store, args.workers, override,
                                 args.max_sim_time or DEFAULT_MAX_SIM_TIME, faults=faults, ray_address=args.ray)
        total = store.count()
    succeeded = sum(r.succeeded for r in results)
    print(f"{tree.name}: {succeeded}/{len(results)} episodes succeeded; wrote {total - before} rows (batch "
          f"{batch}) to {args.store}, which now holds {total}")
    return EXIT_OK
