"""``handlebt train``: fit a W-MLE grasp model to a store's attempts, once or in rounds of fresh rollouts."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, count, load, open_store, option_error, scene_override, seed


def register(sub: Any) -> None:
    train = sub.add_parser("train", help="fit a W-MLE grasp model to the store's attempts on a handle class")
    train.add_argument("--store", required=True, metavar="DB", help="the experience store to read")
    train.add_argument("--handle", required=True, metavar="CLASS",
                       help="handle class: horizontal_bar, vertical_bar, knob, lever")
    train.add_argument("--out", required=True, metavar="FILE", help="the model file to write (YAML)")
    train.add_argument("--weights", default="5,3,1", metavar="W",
                       help="weights of grasp+pull,grasp,fail (default 5,3,1, the paper's) or paper, no_fail, "
                            "success_only")
    train.add_argument("--rounds", type=count, default=1,
                       help="refits; each after the first samples the model for --batch new episodes of --tree")
    train.add_argument("--tree", help="the tree later rounds run; it takes the model as its `model` parameter")
    train.add_argument("--batch", type=count, default=25, help="episodes per later round (default 25)")
    train.add_argument("--scene", metavar="PRESET", help="scene preset for later rounds")
    train.add_argument("--seed", type=seed, default=None,
                       help="first seed of later rounds' episodes, all training seeds (default: after the store's "
                            "last training seed, so no scene is used twice)")
    train.add_argument("--workers", type=count, default=1, help="processes for later rounds (default 1)")
    train.set_defaults(handler=train_command)


def train_command(args: argparse.Namespace) -> int:
    from handlebt.executive.learning.training import next_training_seed, train
    from handlebt.models.grasp_model import parse_weights

    try:
        weights = parse_weights(args.weights)
    except ValueError as exc:
        raise option_error("--weights", str(exc)) from None
    if args.rounds > 1 and not args.tree:
        raise option_error("--rounds", "rounds after the first run new episodes: give the --tree to run")
    override = scene_override(args)
    out = Path(args.out)
    if out.is_dir() or not out.parent.exists():
        raise option_error("--out", f"cannot write {out}: expected a file path in an existing folder")
    if args.tree:
        load(args.tree, {"model": "null"})  # a tree that cannot take the model fails before any fitting
    with open_store(args.store) as store:
        first = args.seed if args.seed is not None else next_training_seed(store)
        train(store, args.handle, out, weights, args.rounds, (lambda sets: load(args.tree, sets)), args.batch,
              first, args.workers, override)
    return EXIT_OK
