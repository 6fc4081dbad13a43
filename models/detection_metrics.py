"""How good a detector is: average precision at IoU 0.5, per class and overall (mAP@0.5).

Use ``mean_average_precision`` with, per frame, the true boxes and classes and the detections
(class, score, box). Pure NumPy.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def iou(box: Sequence[float], boxes: np.ndarray) -> np.ndarray:
    """Intersection over union of one box (x0, y0, x1, y1) with each of ``boxes`` (N×4)."""
    if len(boxes) == 0:
        return np.zeros(0)
    x0 = np.maximum(box[0], boxes[:, 0])
    y0 = np.maximum(box[1], boxes[:, 1])
    x1 = np.minimum(box[2], boxes[:, 2])
    y1 = np.minimum(box[3], boxes[:, 3])
    inter = np.clip(x1 - x0, 0, None) * np.clip(y1 - y0, 0, None)
    area = (box[2] - box[0]) * (box[3] - box[1])
    areas = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    return inter / np.maximum(area + areas - inter, 1e-9)


def pairwise_iou(boxes: np.ndarray) -> np.ndarray:
    """Intersection over union of every pair of ``boxes`` (N×4 → N×N), as ``iou`` row by row: for
    suppressing overlaps among a frame's boxes in one computation."""
    first, second = boxes[:, None, :], boxes[None, :, :]
    inter = (np.clip(np.minimum(first[..., 2], second[..., 2]) - np.maximum(first[..., 0], second[..., 0]), 0, None)
             * np.clip(np.minimum(first[..., 3], second[..., 3]) - np.maximum(first[..., 1], second[..., 1]), 0, None))
    areas = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    return inter / np.maximum(areas[:, None] + areas[None, :] - inter, 1e-9)


def average_precision(recall: np.ndarray, precision: np.ndarray) -> float:
    """The area under the precision-recall curve, precision made monotone (all-point interpolation)."""
    r = np.concatenate([[0.0], recall, [1.0]])
    p = np.concatenate([[0.0], precision, [0.0]])
    for i in range(len(p) - 2, -1, -1):
        p[i] = max(p[i], p[i + 1])
    changes = np.nonzero(r[1:] != r[:-1])[0]
    return float(np.sum((r[changes + 1] - r[changes]) * p[changes + 1]))


def _matched(detections: list[dict], mine: np.ndarray, threshold: float) -> list[tuple[dict, float, bool]]:
    """One class's detections in one frame, best score first, each with its best IoU with a true box of
    the class and whether it matches one (IoU ≥ ``threshold``, that box not matched by a better one)."""
    taken = np.zeros(len(mine), dtype=bool)
    out = []
    for detection in sorted(detections, key=lambda d: -d["score"]):
        overlaps = iou(detection["box2d"], mine)
        best = int(np.argmax(overlaps)) if len(overlaps) else -1
        overlap = float(overlaps[best]) if best >= 0 else 0.0
        hit = best >= 0 and overlap >= threshold and not taken[best]
        if hit:
            taken[best] = True
        out.append((detection, overlap, hit))
    return out


def mean_average_precision(truth: Sequence[tuple[np.ndarray, np.ndarray]], found: Sequence[list[dict]],
                           classes: int, threshold: float = 0.5) -> tuple[float, list[float]]:
    """mAP over the classes that occur, and AP per class (NaN for a class with no true box)."""
    per_class = []
    for kind in range(classes):
        scored = []
        positives = 0
        for (boxes, labels), detections in zip(truth, found, strict=True):
            mine = boxes[labels == kind]
            positives += len(mine)
            scored += [(d["score"], hit) for d, _, hit in _matched([d for d in detections if d["class"] == kind],
                                                                    mine, threshold)]
        if positives == 0:
            per_class.append(float("nan"))
            continue
        scored.sort(key=lambda item: -item[0])  # stable: within a frame, the order it was matched in
        hits = np.array([hit for _, hit in scored], dtype=float)
        true_positives = np.cumsum(hits)
        recall = true_positives / positives
        precision = true_positives / np.arange(1, len(scored) + 1) if len(scored) else np.zeros(0)
        per_class.append(average_precision(recall, precision))
    present = [ap for ap in per_class if not np.isnan(ap)]
    return (float(np.mean(present)) if present else 0.0), per_class

LOOSE_IOU = 0.25  # a same-class box overlapping a true one this much, but under the match's 0.5, found it loosely

MISS_KINDS = ("loose_box", "wrong_class", "not_found")  # why a true box was not found, in the order they are tried


def misses(truth: Sequence[tuple[np.ndarray, np.ndarray]], found: Sequence[list[dict]], classes: int,
           threshold: float = 0.5) -> list[dict[str, int]]:
    """Per class, how many true boxes no detection of their class matches (IoU ≥ ``threshold``), and why:
    ``loose_box`` (one of their class overlaps them by ``LOOSE_IOU`` or more: found, its box a few pixels
    off), ``wrong_class`` (one of another class matches them: found, called something else), ``not_found``.
    Use it beside ``mean_average_precision`` to see what a detector loses, not only how much."""
    counts = [{"handles": 0, "found": 0, **dict.fromkeys(MISS_KINDS, 0)} for _ in range(classes)]
    for (boxes, labels), detections in zip(truth, found, strict=True):
        by_class = [np.array([d["box2d"] for d in detections if d["class"] == kind]).reshape(-1, 4)
                    for kind in range(classes)]
        others = [np.concatenate([b for k, b in enumerate(by_class) if k != kind]) for kind in range(classes)]
        for box, kind in zip(boxes, labels, strict=True):
            tally = counts[int(kind)]
            tally["handles"] += 1
            mine = iou(box, by_class[kind]).max(initial=0.0)
            if mine >= threshold:
                tally["found"] += 1
            elif mine >= LOOSE_IOU:
                tally["loose_box"] += 1
            elif iou(box, others[kind]).max(initial=0.0) >= threshold:
                tally["wrong_class"] += 1
            else:
                tally["not_found"] += 1
    return counts


FALSE_KINDS = ("another_handle", "duplicate", "loose_box", "background")  # what a false detection lies on


def false_detections(truth: Sequence[tuple[np.ndarray, np.ndarray]], found: Sequence[list[dict]], classes: int,
                     threshold: float = 0.5) -> list[dict[str, int]]:
    """Per class, its detections that mAP counts false (matched best score first, as
    ``mean_average_precision`` does), and what each lies on: ``another_handle`` (a true box of another
    class, IoU ≥ ``LOOSE_IOU``: a handle called two things), ``duplicate`` (a true box of its class
    that a better-scoring detection already matched), ``loose_box`` (a true box of its class at IoU
    ``LOOSE_IOU``–``threshold``), ``background`` (no handle). Use it beside ``misses``: a
    detector that finds every handle still loses AP to false detections scored above true ones."""
    counts = [{"detections": 0, **dict.fromkeys(FALSE_KINDS, 0)} for _ in range(classes)]
    for (boxes, labels), detections in zip(truth, found, strict=True):
        for kind in range(classes):
            tally, others = counts[kind], boxes[labels != kind]
            for detection, overlap, hit in _matched([d for d in detections if d["class"] == kind],
                                                    boxes[labels == kind], threshold):
                tally["detections"] += 1
                if hit:
                    continue
                if overlap >= threshold:
                    tally["duplicate"] += 1
                elif overlap >= LOOSE_IOU:
                    tally["loose_box"] += 1
                elif iou(detection["box2d"], others).max(initial=0.0) >= LOOSE_IOU:
                    tally["another_handle"] += 1
                else:
                    tally["background"] += 1
    return counts
