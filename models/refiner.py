"""The detector's optional second stage: a second look at each candidate the dense network finds.

The dense network (``handlebt.models.detector.HandleNet``) finds nearly every handle, but at stride 4 it
loses what tells a short bar from a lever (most of its false detections are a handle called two
things) and a pixel of a thin bar's width. ``HandleRefiner`` looks again at each of its candidates
in the network's own input at full resolution: a square crop centred on the box (its longer side at
most 24 of the crop's 32 pixels) gives each class's probability, and a crop stretched to the box (each
side 4/3 of the box's, at least 12 pixels: a far vertical bar 4 pixels wide spans 11 of its 32, where
the square crop gives it about one) gives its four edges corrected, on every box (applied to tall ones
alone, as at first, the horizontal bar's AP fell to 0.923 on one of six validation seeds).
Use ``refine`` on the dense network's ``Candidates``; ``fit`` trains it on
``examples`` from frames the dense network never saw.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from handlebt.models.detection_metrics import iou, pairwise_iou
from handlebt.models.training_steps import run_steps

CROP = 32  # pixels of a crop's side
BOX_SPAN = 24  # a box's longer side is at most this many of the square crop's pixels
STRETCH = 4 / 3  # the stretched crop's sides: this times the box's, ...
MIN_STRETCH_SIDE = 12.0  # ... and at least this many image pixels
MATCH_IOU = 0.35  # a candidate overlapping a true box this much is taught that handle's class and edges
NMS_IOU = 0.5  # refined boxes of one class overlapping this much are one handle
FEATURES = 7  # per candidate besides its crops: log width, log height, log crop scale, the dense class scores


@dataclass(frozen=True)
class Candidates:
    """The dense network's candidates in one frame: boxes (N×4 pixels), classes (N), peak scores (N) and
    every class's score at each peak (N×classes)."""

    boxes: np.ndarray
    classes: np.ndarray
    scores: np.ndarray
    class_scores: np.ndarray


def _branch(channels: int, width: int, outputs: int) -> nn.ModuleDict:
    return nn.ModuleDict({
        "convolutions": nn.Sequential(
            nn.Conv2d(channels, width * 2, 3, 2, 1), nn.ReLU(inplace=True),
            nn.Conv2d(width * 2, width * 3, 3, 2, 1), nn.ReLU(inplace=True),
            nn.Conv2d(width * 3, width * 4, 3, 2, 1), nn.ReLU(inplace=True)),
        # flattened, not pooled: where in the crop a feature is tells where the box's edges are
        "head": nn.Sequential(nn.Linear(width * 4 * (CROP // 8) ** 2 + FEATURES, 96), nn.ReLU(inplace=True),
                              nn.Linear(96, outputs))})


def _run(branch: nn.ModuleDict, crops: torch.Tensor, features: torch.Tensor) -> torch.Tensor:
    return branch["head"](torch.cat([branch["convolutions"](crops).flatten(1), features], 1))


class HandleRefiner(nn.Module):
    """Square crops, stretched crops (both N×C×32×32) and features (N×7) → class logits (N×classes) and
    box-edge corrections (N×4: x0, y0, x1, y1, each in units of the box's width or height)."""

    def __init__(self, classes: int, channels: int = 4, width: int = 12):
        super().__init__()
        self.classes, self.width = classes, width
        self.kind = _branch(channels, width, classes)
        self.edges = _branch(channels, width, 4)

    def forward(self, square: torch.Tensor, stretched: torch.Tensor,
                features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return _run(self.kind, square, features), _run(self.edges, stretched, features)


class Refiner(Protocol):
    """What ``refine`` runs: a ``HandleRefiner``, or one compiled for ONNX Runtime
    (``handlebt.models.onnx_inference.CompiledRefiner``)."""

    classes: int

    def __call__(self, square: torch.Tensor, stretched: torch.Tensor,
                 features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]: ...


def _sides(boxes: np.ndarray) -> np.ndarray:
    """Each box's width and height (N×2), at least a pixel."""
    return np.maximum(boxes[:, 2:] - boxes[:, :2], 1.0).astype(np.float32)


def crop_scales(boxes: np.ndarray) -> np.ndarray:
    """Each square crop's side in image pixels: ``CROP`` (full resolution) unless the box's longer side
    would then exceed ``BOX_SPAN`` of it."""
    return np.maximum(CROP, _sides(boxes).max(1) * (CROP / BOX_SPAN)).astype(np.float32)


def crops(inputs: torch.Tensor, boxes: np.ndarray) -> tuple[torch.Tensor, torch.Tensor]:
    """Each box's square and stretched crop (each N×C×32×32) of a frame's network input (C×H×W), in one
    bilinear sampling of the frame."""
    height, width = inputs.shape[-2:]
    count = len(boxes)
    square = np.repeat(crop_scales(boxes)[:, None], 2, 1)
    stretched = np.maximum(_sides(boxes) * STRETCH, MIN_STRETCH_SIDE)
    sides = np.concatenate([square, stretched])  # 2N×2 (x, y)
    centres = np.tile((boxes[:, :2] + boxes[:, 2:]) / 2, (2, 1))
    steps = (np.arange(CROP, dtype=np.float32) + 0.5) / CROP - 0.5  # each crop pixel's centre, in sides
    grid = np.empty((2 * count, CROP, CROP, 2), np.float32)
    grid[..., 0] = ((centres[:, 0:1] + sides[:, 0:1] * steps) * (2 / width) - 1)[:, None, :]
    grid[..., 1] = ((centres[:, 1:2] + sides[:, 1:2] * steps) * (2 / height) - 1)[:, :, None]
    # the frame repeated as a batch (a view: nothing copied), one crop each, so that each crop comes out
    # with its pixels adjacent, the layout the convolutions run fastest on
    both = F.grid_sample(inputs.unsqueeze(0).expand(2 * count, -1, -1, -1), torch.from_numpy(grid),
                         mode="bilinear", padding_mode="zeros", align_corners=False)
    return both[:count], both[count:]


def features(candidates: Candidates) -> torch.Tensor:
    """What the refiner knows of each candidate besides its crops (N×``FEATURES``)."""
    boxes = candidates.boxes
    return torch.from_numpy(np.column_stack([np.log(_sides(boxes) / CROP), np.log(crop_scales(boxes) / CROP),
                                             candidates.class_scores]).astype(np.float32))


def corrected(boxes: np.ndarray, deltas: np.ndarray) -> np.ndarray:
    """The boxes with their edge corrections (in units of each box's width and height) applied."""
    return boxes + deltas * np.tile(_sides(boxes), 2)


@torch.inference_mode()
def refine(refiner: Refiner, inputs: torch.Tensor, candidates: Candidates, threshold: float,
           top: int) -> list[dict]:
    """Detections (class, score, box2d) from one frame's candidates: each candidate is offered as every
    class, scored by the geometric mean of the refiner's probability and the dense peak's score, with its
    corrected box; per class, boxes overlapping by ``NMS_IOU`` keep the best. ``threshold`` and
    ``top`` as ``handlebt.models.detector.detect``'s."""
    if len(candidates.boxes) == 0:
        return []
    square, stretched = crops(inputs, candidates.boxes)
    logits, deltas = refiner(square, stretched, features(candidates))
    scores = np.sqrt(torch.sigmoid(logits).numpy() * candidates.scores[:, None])
    boxes = corrected(candidates.boxes, deltas.numpy())
    overlaps = pairwise_iou(boxes)
    found = []
    for kind in range(refiner.classes):
        kept: list[int] = []
        for index in np.argsort(-scores[:, kind], kind="stable"):
            if scores[index, kind] < threshold:
                break
            if not kept or overlaps[index, kept].max() < NMS_IOU:
                kept.append(int(index))
        found += [{"class": kind, "score": float(scores[i, kind]), "box2d": boxes[i].tolist()} for i in kept]
    found.sort(key=lambda d: -d["score"])
    return found[:top]


@dataclass(frozen=True)
class Examples:
    """Training examples: square and stretched crops (N×C×32×32, float16), features (N×7), class targets
    (N×classes, 0/1, all 0 for a candidate that is no handle), edge targets (N×4, in box widths and
    heights) and which candidates match a handle (N: the ones whose edges are taught)."""

    square: torch.Tensor
    stretched: torch.Tensor
    features: torch.Tensor
    classes: torch.Tensor
    edges: torch.Tensor
    matched: torch.Tensor


def examples(frames: Iterable[tuple[torch.Tensor, Candidates, np.ndarray, np.ndarray]], classes: int) -> Examples:
    """Examples from frames (taken one at a time), each its network input, the dense network's candidates
    in it, and its true boxes and classes: a candidate is taught the class and edges of the true box it
    overlaps most, at ``MATCH_IOU`` or more, and no class otherwise."""
    parts: dict[str, list[torch.Tensor]] = {name: [] for name in Examples.__dataclass_fields__}
    for inputs, candidates, true_boxes, true_classes in frames:
        if len(candidates.boxes) == 0:
            continue
        count = len(candidates.boxes)
        target, edges, matched = np.zeros((count, classes), np.float32), np.zeros((count, 4), np.float32), \
            np.zeros(count, bool)
        sides = np.tile(_sides(candidates.boxes), 2)
        for i, box in enumerate(candidates.boxes):
            overlaps = iou(box, true_boxes)
            if len(overlaps) and overlaps.max() >= MATCH_IOU:
                best = int(np.argmax(overlaps))
                target[i, int(true_classes[best])] = 1.0
                edges[i] = (true_boxes[best] - box) / sides[i]
                matched[i] = True
        square, stretched = crops(inputs, candidates.boxes)
        for name, value in (("square", square.to(torch.float16)), ("stretched", stretched.to(torch.float16)),
                            ("features", features(candidates)), ("classes", torch.from_numpy(target)),
                            ("edges", torch.from_numpy(edges)), ("matched", torch.from_numpy(matched))):
            parts[name].append(value)
    if not parts["classes"]:
        raise ValueError("the dense network proposed no candidate in these frames")
    return Examples(**{name: torch.cat(values) for name, values in parts.items()})


def _mirrored(square: torch.Tensor, stretched: torch.Tensor, edges: torch.Tensor,
              mirror: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """A batch with the chosen examples mirrored left to right: the same kind of handle, its x edges swapped."""
    square[mirror], stretched[mirror] = square[mirror].flip(-1), stretched[mirror].flip(-1)
    flipped = edges[mirror]
    edges[mirror] = torch.stack([-flipped[:, 2], flipped[:, 1], -flipped[:, 0], flipped[:, 3]], 1)
    return square, stretched, edges


def fit(refiner: HandleRefiner, data: Examples, steps: int, batch_size: int = 256, learning_rate: float = 3e-3,
        seed: int = 0, on_progress: Callable[[int, float], None] | None = None,
        report_every: int = 100) -> list[float]:
    """Train the refiner on examples in ``steps`` batches, reproducibly for a seed: binary cross-entropy on
    the classes, L1 on the edges of the candidates that match a handle. The mean loss of each
    ``report_every`` steps."""
    torch.manual_seed(seed)
    generator = torch.Generator().manual_seed(seed)
    optimiser = torch.optim.AdamW(refiner.parameters(), lr=learning_rate, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.LambdaLR(optimiser, lambda step: 0.5 * (1 + np.cos(np.pi * step / steps)))
    refiner.train()

    def batch_loss() -> torch.Tensor:
        pick = torch.randint(len(data.classes), (batch_size,), generator=generator)
        mirror = torch.rand(batch_size, generator=generator) < 0.5
        square, stretched, edges = _mirrored(data.square[pick].float(), data.stretched[pick].float(),
                                             data.edges[pick].clone(), mirror)
        logits, deltas = refiner(square, stretched, data.features[pick])
        matched = data.matched[pick].float().unsqueeze(1)
        return (F.binary_cross_entropy_with_logits(logits, data.classes[pick], reduction="sum")
                + (torch.abs(deltas - edges) * matched).sum() / 4) / batch_size

    history = run_steps(optimiser, schedule, steps, batch_loss, on_progress, report_every)
    refiner.eval()
    return history


REFINER_FORMAT = "handlebt.handle_refiner/1"


class RefinerFileError(ValueError):
    """A refiner weights file that cannot be used: not one, another layout, or over other dense weights."""


class OtherDenseWeightsError(RefinerFileError):
    """A refiner trained over other dense weights than those it is offered: it refines that network alone."""


def save_refiner(refiner: HandleRefiner, path, dense_digest: str, meta: dict | None = None) -> None:
    """Write the refiner's weights (atomically) with the digest of the dense weights file it was trained
    over: it refines that network's candidates and no other's."""
    path = Path(path)
    partial = path.with_name(path.name + ".partial")
    torch.save({"format": REFINER_FORMAT, "classes": refiner.classes, "width": refiner.width,
                "dense_sha256": dense_digest, "state": refiner.state_dict(), "meta": meta or {}}, partial)
    partial.replace(path)


def load_refiner(path, dense_digest: str) -> HandleRefiner:
    """A refiner from a file written by ``save_refiner``, for inference; ValueError when the file is not
    one (``RefinerFileError``), or when it was trained over another dense network than the one whose
    weights digest is given (``OtherDenseWeightsError``)."""
    try:
        saved = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds for a file that is not its own
        raise RefinerFileError(f"not a handle refiner weights file ({type(exc).__name__})") from None
    if not isinstance(saved, dict) or saved.get("format") != REFINER_FORMAT:
        raise RefinerFileError(f"not a handle refiner weights file (expected format {REFINER_FORMAT})")
    if saved.get("dense_sha256") != dense_digest:
        raise OtherDenseWeightsError("a refiner trained over other dense weights than these: train it again "
                                     "with `handlebt detector train --stage refiner`")
    refiner = HandleRefiner(int(saved["classes"]), width=int(saved["width"]))
    try:
        refiner.load_state_dict(saved["state"])
    except RuntimeError:
        raise RefinerFileError(f"weights for another layout of the refiner (expected {REFINER_FORMAT})") from None
    return refiner.eval()
