"""``handlebt detector``: train the CNN handle detector from rendered frames, or evaluate a weights file."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, count, option_error, seed, sensors_option, whole_number_in
from handlebt.executive.learning.detector_recipe import (
    EVAL_SEED,
    FRAMES,
    MAX_REFINER_ROBOT_VIEWS,
    MAX_ROBOT_VIEWS,
    REFINER_FRAMES,
    REFINER_ROBOT_VIEWS,
    REFINER_SEED,
    REFINER_STEPS,
    ROBOT_VIEWS,
    STEPS,
    TRAIN_SEED,
    WIDTH,
)
from handlebt.models.detection_metrics import FALSE_KINDS, MISS_KINDS


def register(sub: Any) -> None:
    detector = sub.add_parser("detector", help="train or evaluate the CNN handle detector")
    detector.add_argument("action", choices=("train", "eval"))
    detector.add_argument("--stage", choices=("dense", "refiner"), default="dense",
                          help="train: the dense network (default) or its second stage, the refiner, over the "
                               "dense network in --weights")
    detector.add_argument("--frames", type=count, default=None,
                          help=f"train: rendered gallery frames (default {FRAMES} for the dense network, as the "
                               f"shipped weights; {REFINER_FRAMES} for the refiner)")
    detector.add_argument("--robot-views", type=whole_number_in(0, max(MAX_ROBOT_VIEWS, MAX_REFINER_ROBOT_VIEWS)),
                          default=None,
                          help=f"train: frames from the robot's own camera in its own scenes, training seeds only "
                               f"(default {ROBOT_VIEWS}, at most {MAX_ROBOT_VIEWS}, for the dense network; "
                               f"{REFINER_ROBOT_VIEWS}, at most {MAX_REFINER_ROBOT_VIEWS}, of other scenes for the "
                               "refiner)")
    detector.add_argument("--steps", type=count, default=None,
                          help=f"train: batches (default {STEPS} of 32 random crops for the dense network, as the "
                               f"shipped weights; {REFINER_STEPS} of 256 candidates for the refiner)")
    detector.add_argument("--width", type=whole_number_in(2, 64), default=None,
                          help=f"train: the dense network's width, its first layer's channels (default {WIDTH}, as the "
                               "shipped weights; its deeper layers have 2, 4 and 6 times as many): narrower looks "
                               "faster and sees less")
    detector.add_argument("--scenes", type=count, default=200, help="eval: held-out scenes (default 200)")
    detector.add_argument("--seed", type=seed, action="append", default=None,
                          help=f"seed of the scenes (default: {TRAIN_SEED} to train, {EVAL_SEED} to evaluate: "
                               "never the same); eval takes it more than once, and reports each seed and the mean "
                               "and minimum over them")
    detector.add_argument("--weights", default=None, help="the dense network's weights file (default: the shipped one)")
    detector.add_argument("--refiner", default=None,
                          help="the refiner's weights file: written by train --stage refiner, used by eval "
                               "(default: models/params/handle_refiner.pt, where one is trained)")
    detector.add_argument("--no-refiner", action="store_true",
                          help="eval: the dense network alone, even where a refiner is trained")
    detector.add_argument("--json", action="store_true", help="eval: print the figures as one JSON object")
    detector.add_argument("--init", default=None, metavar="WEIGHTS",
                          help="train (dense): go on training these weights instead of a fresh network (a few "
                               "thousand --steps adapt them to other frames, e.g. another sensor model's)")
    sensors_option(detector)
    detector.set_defaults(handler=detector_command)


def detector_command(args: argparse.Namespace) -> int:
    from handlebt.executive.learning.detector_training import evaluate_seeds, train_detector
    from handlebt.models.detector import REFINER_WEIGHTS, WEIGHTS
    from handlebt.models.refiner import OtherDenseWeightsError, RefinerFileError

    weights = Path(args.weights) if args.weights else WEIGHTS
    if args.width is not None and (args.action != "train" or args.stage != "dense"):
        raise option_error("--width", "sets the width of the dense network that train writes (a weights file "
                                      "knows its own width, and the refiner's is fixed)")
    if args.action == "train":
        if args.seed is not None and len(args.seed) > 1:
            raise option_error("--seed", f"train renders its frames from one seed, got {len(args.seed)}")
        if args.stage == "refiner":
            return _train_refiner(args, weights)
        if args.refiner is not None:
            raise option_error("--refiner", "names the refiner's file, which only train --stage refiner writes")
        if args.no_refiner:
            raise option_error("--no-refiner", "chooses what eval measures; train writes one stage, --stage")
        if weights.is_dir() or not weights.parent.exists():
            raise option_error("--weights", f"cannot write {weights}: expected a file in an existing folder")
        if args.robot_views is not None and args.robot_views > MAX_ROBOT_VIEWS:
            raise option_error("--robot-views", f"must be in [0, {MAX_ROBOT_VIEWS}] for the dense network, "
                                                f"got {args.robot_views}")
        robot_views = ROBOT_VIEWS if args.robot_views is None else args.robot_views
        report = train_detector(args.frames or FRAMES, args.steps or STEPS,
                                TRAIN_SEED if args.seed is None else args.seed[0], weights, robot_views,
                                width=args.width or WIDTH, sensors=args.sensors or "realistic",
                                init=_init_weights(args))
        print(f"trained a network of width {report['width']} on {report['frames']} gallery frames and "
              f"{report['robot_views']} robot views for {report['steps']} steps in {report['seconds']} s; final "
              f"loss {report['loss'][-1]}; wrote {report['weights']}")
        _warn_if_refiner_orphaned(weights)
        return EXIT_OK
    if not weights.is_file():
        raise option_error("--weights", f"no weights at {weights}; train them with `handlebt detector train`")
    if args.no_refiner and args.refiner:
        raise option_error("--no-refiner", "measures the dense network alone; it cannot go with --refiner")
    if args.refiner and not Path(args.refiner).is_file():
        raise option_error("--refiner", f"no refiner at {args.refiner}; train one with "
                                        "`handlebt detector train --stage refiner`")
    seeds = list(dict.fromkeys(args.seed or [EVAL_SEED]))
    try:
        figures = evaluate_seeds(args.scenes, seeds, weights, Path(args.refiner) if args.refiner else None,
                                 dense_only=args.no_refiner, sensors=args.sensors or "realistic")
    except OtherDenseWeightsError as exc:
        if args.refiner:
            raise option_error("--refiner", str(exc)) from None
        raise option_error("--weights", f"the refiner used by default, {REFINER_WEIGHTS}, was trained over other "
                                        f"dense weights than {weights}: add --no-refiner to measure them alone, or "
                                        "train a refiner over them (`handlebt detector train --stage refiner "
                                        f"--weights {weights} --refiner FILE`) and pass --refiner FILE") from None
    except RefinerFileError as exc:
        raise option_error("--refiner", f"{args.refiner or REFINER_WEIGHTS}: {exc}") from None
    except (OSError, ValueError) as exc:
        raise option_error("--weights", f"{weights}: {exc}") from None
    runs = figures["seeds"]
    if args.json:  # one seed: its own figures, as they have always been printed
        print(json.dumps({k: v for k, v in runs[0].items() if k != "seed"} if len(runs) == 1 else figures, indent=2))
        return EXIT_OK
    for run in runs:
        print(f"seed {run['seed']}: {_one_seed(run)}")
    if len(runs) > 1:
        lowest = ", ".join(f"{k} {v}" for k, v in figures["per_class_min"].items())
        print(f"over {len(seeds)} seeds: mAP@0.5 mean {figures['map50_mean']}, minimum {figures['map50_min']}; "
              f"each class's lowest AP: {lowest}")
    return EXIT_OK


def _init_weights(args: argparse.Namespace) -> Path | None:
    if args.init is None:
        return None
    if not Path(args.init).is_file():
        raise option_error("--init", f"no weights at {args.init} to go on training")
    if args.width is not None:
        raise option_error("--width", "the network's width is that of the --init weights")
    from handlebt.models.detector import load_weights

    try:
        load_weights(args.init, folded=False)
    except ValueError as exc:
        raise option_error("--init", f"{args.init}: {exc}") from None
    return Path(args.init)


def _train_refiner(args: argparse.Namespace, weights: Path) -> int:
    from handlebt.executive.learning.detector_training import train_refiner
    from handlebt.models.detector import REFINER_WEIGHTS

    out = Path(args.refiner) if args.refiner else REFINER_WEIGHTS
    if out.is_dir() or not out.parent.exists():
        raise option_error("--refiner", f"cannot write {out}: expected a file in an existing folder")
    if not weights.is_file():
        raise option_error("--weights", f"no dense network at {weights} to train a refiner over; train it with "
                                        "`handlebt detector train`")
    robot_views = REFINER_ROBOT_VIEWS if args.robot_views is None else args.robot_views
    if robot_views > MAX_REFINER_ROBOT_VIEWS:
        raise option_error("--robot-views", f"must be in [0, {MAX_REFINER_ROBOT_VIEWS}] for the refiner, "
                                            f"got {robot_views}")
    try:
        report = train_refiner(weights, out, args.frames or REFINER_FRAMES, robot_views, args.steps or REFINER_STEPS,
                               REFINER_SEED if args.seed is None else args.seed[0], sensors=args.sensors or "realistic")
    except ValueError as exc:
        raise option_error("--weights", f"{weights}: {exc}") from None
    print(f"trained the refiner over {report['weights']} on {report['candidates']} candidates in {report['frames']} "
          f"gallery frames and {report['robot_views']} robot views for {report['steps']} steps in "
          f"{report['seconds']} s; final loss {report['loss'][-1]}; wrote {report['refiner']}")
    return EXIT_OK


def _warn_if_refiner_orphaned(weights: Path) -> None:
    """After the dense network is written where the robot loads it: say so when the shipped refiner was
    trained over other weights (perception refuses the pair until it is retrained)."""
    import sys

    from handlebt.models.detector import REFINER_WEIGHTS, WEIGHTS, file_digest
    from handlebt.models.refiner import RefinerFileError, load_refiner

    if weights.resolve() != WEIGHTS.resolve() or not REFINER_WEIGHTS.is_file():
        return
    try:
        load_refiner(REFINER_WEIGHTS, file_digest(weights))
    except RefinerFileError as exc:
        print(f"note: {REFINER_WEIGHTS}: {exc} (until then the robot's perception refuses the pair)",
              file=sys.stderr)


def _one_seed(figures: dict[str, Any]) -> str:
    per_class = ", ".join(f"{k} {v}" for k, v in figures["per_class"].items())
    missed = ", ".join(f"{name} {tally['handles'] - tally['found']} of {tally['handles']} ("
                       + "/".join(str(tally[kind]) for kind in MISS_KINDS) + ")"
                       for name, tally in figures["misses"].items())
    false = ", ".join(f"{name} {sum(tally[kind] for kind in FALSE_KINDS)} of {tally['detections']} ("
                      + "/".join(str(tally[kind]) for kind in FALSE_KINDS) + ")"
                      for name, tally in figures["false_detections"].items())
    stages = "dense network and refiner" if figures.get("refined") else "dense network"
    return (f"{figures['scenes']} held-out scenes ({stages}): mAP@0.5 {figures['map50']} ({per_class}); "
            f"3D centre error median {figures['center_error_mm_median']} mm, p90 {figures['center_error_mm_p90']} mm; "
            f"{figures['latency_ms_median']} ms per frame on one thread\n"
            f"  handles not found ({_kinds(MISS_KINDS)}): {missed}\n"
            f"  false detections, on ({_kinds(FALSE_KINDS)}): {false}")


def _kinds(kinds: tuple[str, ...]) -> str:
    return "/".join(kind.replace("_", " ") for kind in kinds)
