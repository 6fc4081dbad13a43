"""``handlebt detector train|eval``: train the CNN handle detector on rendered frames, and measure it.

Training renders labelled frames (``handlebt.sim.handle_gallery``) from one seed and fits
``handlebt.models.detector.HandleNet`` reproducibly; evaluation renders held-out scenes from another seed
and reports mAP@0.5 (overall and per class), the 3D centre error of the boxes placed from depth, and
the inference latency on one thread.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import torch

from handlebt.executive.learning.detector_recipe import (
    FRAMES,
    REFINER_FRAMES,
    REFINER_ROBOT_VIEWS,
    REFINER_SEED,
    REFINER_STEPS,
    ROBOT_VIEWS,
    STEPS,
    TRAIN_SEED,
    WIDTH,
    robot_view_seeds,
)
from handlebt.models import detector, refiner
from handlebt.models.detection_metrics import false_detections, iou, mean_average_precision, misses


def train_detector(frames: int = FRAMES, steps: int = STEPS, seed: int = TRAIN_SEED, out: Path = detector.WEIGHTS,
                   robot_views: int = ROBOT_VIEWS, progress: bool = True, width: int = WIDTH,
                   sensors: str = "realistic", init: Path | None = None) -> dict[str, Any]:
    """Render ``frames`` gallery frames from ``seed`` and ``robot_views`` frames of the robot's own scenes
    (training-split seeds), as a camera of the ``sensors`` profile delivers them, fit a fresh network of
    ``width`` in ``steps`` batches (or go on fitting the one in ``init``: a few thousand steps adapt trained
    weights to other frames, a fresh network needs tens of thousands), write it."""
    import sys

    from handlebt.sim.handle_gallery import render_frames
    from handlebt.sim.robot_views import render_robot_views
    from handlebt.sim.sensors import sensor_model

    scenes = robot_view_seeds(robot_views)
    torch.set_num_threads(2)
    start = time.perf_counter()
    total = frames + robot_views
    rendered = []
    model = sensor_model(profile=sensors)
    sources = itertools.chain(render_frames(seed, frames, sensors=model), render_robot_views(scenes, sensors=model))
    for i, frame in enumerate(sources):
        rendered.append(detector.training_frame(frame))  # only what training reads: a tenth of the memory
        if progress and (i + 1) % max(1, total // 10) == 0:
            print(f"detector: rendered {i + 1}/{total} frames ({frames} gallery, {robot_views} robot views), "
                  f"{time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
    torch.manual_seed(seed)  # the initial weights too: the same command writes the same file
    net = detector.HandleNet(width=width) if init is None else detector.load_weights(init, folded=False)

    def report(step: int, value: float) -> None:
        if progress:
            elapsed = time.perf_counter() - start
            print(f"detector: step {step}/{steps}, loss {value:.3f}, {elapsed:.0f} s", file=sys.stderr, flush=True)

    history = detector.train(net, rendered, steps, seed=seed, on_progress=report,
                             report_every=max(1, min(100, steps // 10)))
    detector.save_weights(net, out, {"frames": frames, "robot_views": robot_views, "steps": steps, "seed": seed,
                                     "loss": history, "sensors": sensors,
                                     "init": None if init is None else Path(init).name})
    return {"weights": str(out), "width": width, "frames": frames, "robot_views": robot_views, "steps": steps,
            "loss": [round(v, 4) for v in history], "seconds": round(time.perf_counter() - start, 1)}


def train_refiner(weights: Path = detector.WEIGHTS, out: Path = detector.REFINER_WEIGHTS,
                  frames: int = REFINER_FRAMES, robot_views: int = REFINER_ROBOT_VIEWS, steps: int = REFINER_STEPS,
                  seed: int = REFINER_SEED, progress: bool = True, sensors: str = "realistic") -> dict[str, Any]:
    """Train the second stage over the dense network in ``weights``: render ``frames`` gallery frames of
    ``seed`` and ``robot_views`` robot views of training scenes the dense network never saw, take its
    candidates in them (as inference finds them), fit a fresh refiner in ``steps`` batches, write it."""
    import sys

    from handlebt.sim.handle_gallery import render_frames
    from handlebt.sim.robot_views import render_robot_views
    from handlebt.sim.sensors import sensor_model

    scenes = robot_view_seeds(robot_views, refiner=True)
    dense = detector.load_weights(weights)  # its robot views end where the refiner's begin (the recipe)
    torch.set_num_threads(2)
    start = time.perf_counter()

    def say(message: str) -> None:
        if progress:
            print(f"refiner: {message}, {time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)

    total = frames + robot_views
    model = sensor_model(profile=sensors)
    sources = itertools.chain(render_frames(seed, frames, sensors=model), render_robot_views(scenes, sensors=model))

    def looked_at() -> Iterator[tuple[torch.Tensor, refiner.Candidates, np.ndarray, np.ndarray]]:
        """Each frame with the dense network's candidates in it, as inference finds them (one at a time: a
        frame's input is 1.2 MB, its candidates' crops a few kB)."""
        for i, frame in enumerate(sources):
            inputs = torch.from_numpy(detector.frame_input(frame.rgb, frame.depth))
            yield (inputs, detector.candidates(dense, inputs.unsqueeze(0), detector.CANDIDATE_THRESHOLD,
                                               detector.CANDIDATES),
                   np.asarray(frame.boxes, np.float32).reshape(-1, 4), np.asarray(frame.classes))
            if (i + 1) % max(1, total // 10) == 0:
                say(f"rendered {i + 1}/{total} frames ({frames} gallery, {robot_views} robot views)")

    data = refiner.examples(looked_at(), dense.classes)
    torch.manual_seed(seed)  # the initial weights too: the same command writes the same file
    stage = refiner.HandleRefiner(dense.classes, detector.CHANNELS)
    history = refiner.fit(stage, data, steps, seed=seed, report_every=max(1, min(500, steps // 10)),
                          on_progress=lambda step, value: say(f"step {step}/{steps} on {len(data.classes)} "
                                                              f"candidates, loss {value:.3f}"))
    refiner.save_refiner(stage, out, detector.file_digest(weights), {
        "frames": frames, "robot_views": robot_views, "steps": steps, "seed": seed,
        "candidates": len(data.classes), "loss": history})
    return {"refiner": str(out), "weights": str(weights), "frames": frames, "robot_views": robot_views,
            "steps": steps, "candidates": len(data.classes), "loss": [round(v, 4) for v in history],
            "seconds": round(time.perf_counter() - start, 1)}


def _truncated(box: np.ndarray, shape: tuple[int, int]) -> bool:
    """Whether a 2D box touches the image's edge: part of its handle is out of view."""
    return bool(box[0] <= 0 or box[1] <= 0 or box[2] >= shape[1] or box[3] >= shape[0])


def _evaluate(net: detector.DenseNetwork, second: refiner.Refiner | None, scenes: int,
              seed: int, sensors: str) -> dict[str, Any]:
    from handlebt.behaviours.perception import locate
    from handlebt.sim.handle_gallery import render_frames
    from handlebt.sim.sensors import sensor_model

    torch.set_num_threads(1)
    truth, found, latencies, errors = [], [], [], []
    rng = np.random.default_rng(seed)
    for labelled in render_frames(seed, scenes, sensors=sensor_model(profile=sensors)):
        start = time.perf_counter()
        detections = detector.detect(net, labelled.rgb, labelled.depth, refiner=second)
        latencies.append(1000 * (time.perf_counter() - start))
        truth.append((labelled.boxes, labelled.classes))
        found.append(detections)
        for box, kind, centre in zip(labelled.boxes, labelled.classes, labelled.centres, strict=True):
            mine = [d for d in detections if d["class"] == kind]
            if not mine or _truncated(box, labelled.depth.shape):
                continue
            overlaps = iou(box, np.array([d["box2d"] for d in mine]))
            best = int(np.argmax(overlaps))
            if overlaps[best] < 0.5:
                continue
            box3d = locate(labelled.frame, {"box2d": detector.pixel_box(mine[best]["box2d"], labelled.depth.shape)},
                           np.zeros(labelled.depth.shape, dtype=bool), rng)
            if box3d is not None:
                errors.append(1000 * float(np.linalg.norm(box3d.centre - centre)))
    overall, per_class = mean_average_precision(truth, found, len(detector.CLASSES))
    return {"scenes": scenes, "map50": round(overall, 4),
            "per_class": {name: (None if np.isnan(ap) else round(ap, 4)) for name, ap in zip(detector.CLASSES,
                                                                                             per_class, strict=True)},
            "misses": dict(zip(detector.CLASSES, misses(truth, found, len(detector.CLASSES)), strict=True)),
            "false_detections": dict(zip(detector.CLASSES, false_detections(truth, found, len(detector.CLASSES)),
                                         strict=True)),
            "center_error_mm_median": round(float(np.median(errors)), 2) if errors else None,
            "center_error_mm_p90": round(float(np.percentile(errors, 90)), 2) if errors else None,
            "centres_measured": len(errors),
            "latency_ms_median": round(float(np.median(latencies)), 2)}


def evaluate_seeds(scenes: int, seeds: list[int], weights: Path = detector.WEIGHTS,
                   refiner_path: Path | None = None, dense_only: bool = False,
                   sensors: str = "realistic") -> dict[str, Any]:
    """A detector (the dense network in ``weights``, and the refiner ``handlebt.models.detector.load_detector``
    finds unless ``dense_only``) on held-out scenes of each seed: mAP@0.5 (overall, per class), what each
    class missed and what its false detections lie on (``handlebt.models.detection_metrics.misses`` and
    ``false_detections``, over every detection
    ``handlebt.models.detector.detect`` gives), the 3D centre error and the latency; and what holds over
    all the seeds: the mean and minimum mAP@0.5 and each class's lowest AP (a detector that must hold on any
    seed is judged by its worst). The frames are as a camera of the ``sensors`` profile delivers them.

    The centre error is over the handles found (IoU ≥ 0.5, right class) that lie wholly in view: the
    centre of a handle the image cuts is not seen.
    """
    net, second = detector.load_detector(weights, refiner_path, dense_only)
    runs = [{"seed": seed, "refined": second is not None, "sensors": sensors,
             **_evaluate(net, second, scenes, seed, sensors)} for seed in seeds]
    maps = [run["map50"] for run in runs]
    lowest = {name: min((run["per_class"][name] for run in runs if run["per_class"][name] is not None), default=None)
              for name in detector.CLASSES}
    return {"seeds": runs, "map50_mean": round(float(np.mean(maps)), 4), "map50_min": min(maps),
            "per_class_min": lowest}
