"""``handlebt detector``: train the CNN handle detector from rendered frames, or evaluate a weights file."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from executive.cli.arguments import EXIT_OK, count, option_error, seed, whole_number_in
from executive.learning.detector_recipe import EVAL_SEED, FRAMES, MAX_ROBOT_VIEWS, ROBOT_VIEWS, STEPS, TRAIN_SEED
from models.detection_metrics import FALSE_KINDS, MISS_KINDS


def register(sub: Any) -> None:
    detector = sub.add_parser("detector", help="train or evaluate the CNN handle detector")
    detector.add_argument("action", choices=("train", "eval"))
    detector.add_argument("--frames", type=count, default=None,
                          help=f"train: rendered gallery frames (default {FRAMES}, as the shipped weights)")
    detector.add_argument("--robot-views", type=whole_number_in(0, MAX_ROBOT_VIEWS), default=None,
                          help=f"train: frames from the robot's own camera in its own scenes, training seeds only "
                               f"(default {ROBOT_VIEWS}, as the shipped weights; at most {MAX_ROBOT_VIEWS})")
    detector.add_argument("--steps", type=count, default=None,
                          help=f"train: batches of 32 random crops (default {STEPS}, as the shipped weights)")
    detector.add_argument("--scenes", type=count, default=200, help="eval: held-out scenes (default 200)")
    detector.add_argument("--seed", type=seed, action="append", default=None,
                          help=f"seed of the scenes (default: {TRAIN_SEED} to train, {EVAL_SEED} to evaluate: "
                               "never the same); eval takes it more than once, and reports each seed and the mean "
                               "and minimum over them")
    detector.add_argument("--weights", default=None, help="the weights file (default: the shipped one)")
    detector.add_argument("--json", action="store_true", help="eval: print the figures as one JSON object")
    detector.set_defaults(handler=detector_command)


def detector_command(args: argparse.Namespace) -> int:
    from executive.learning.detector_training import evaluate_seeds, train_detector
    from models.detector import WEIGHTS

    weights = Path(args.weights) if args.weights else WEIGHTS
    if args.action == "train":
        if weights.is_dir() or not weights.parent.exists():
            raise option_error("--weights", f"cannot write {weights}: expected a file in an existing folder")
        if args.seed is not None and len(args.seed) > 1:
            raise option_error("--seed", f"train renders its frames from one seed, got {len(args.seed)}")
        robot_views = ROBOT_VIEWS if args.robot_views is None else args.robot_views
        report = train_detector(args.frames or FRAMES, args.steps or STEPS,
                                TRAIN_SEED if args.seed is None else args.seed[0], weights, robot_views)
        print(f"trained on {report['frames']} gallery frames and {report['robot_views']} robot views for "
              f"{report['steps']} steps in {report['seconds']} s; final loss {report['loss'][-1]}; "
              f"wrote {report['weights']}")
        return EXIT_OK
    if not weights.is_file():
        raise option_error("--weights", f"no weights at {weights}; train them with `handlebt detector train`")
    seeds = list(dict.fromkeys(args.seed or [EVAL_SEED]))
    try:
        figures = evaluate_seeds(args.scenes, seeds, weights)
    except ValueError as exc:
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


def _one_seed(figures: dict[str, Any]) -> str:
    per_class = ", ".join(f"{k} {v}" for k, v in figures["per_class"].items())
    missed = ", ".join(f"{name} {tally['handles'] - tally['found']} of {tally['handles']} ("
                       + "/".join(str(tally[kind]) for kind in MISS_KINDS) + ")"
                       for name, tally in figures["misses"].items())
    false = ", ".join(f"{name} {sum(tally[kind] for kind in FALSE_KINDS)} of {tally['detections']} ("
                      + "/".join(str(tally[kind]) for kind in FALSE_KINDS) + ")"
                      for name, tally in figures["false_detections"].items())
    return (f"{figures['scenes']} held-out scenes: mAP@0.5 {figures['map50']} ({per_class}); 3D centre error "
            f"median {figures['center_error_mm_median']} mm, p90 {figures['center_error_mm_p90']} mm; "
            f"{figures['latency_ms_median']} ms per frame on one thread\n"
            f"  handles not found ({_kinds(MISS_KINDS)}): {missed}\n"
            f"  false detections, on ({_kinds(FALSE_KINDS)}): {false}")


def _kinds(kinds: tuple[str, ...]) -> str:
    return "/".join(kind.replace("_", " ") for kind in kinds)
