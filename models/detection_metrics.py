"""How good a detector is: average precision at IoU 0.5, per class and overall (mAP@0.5).

Use :func:`mean_average_precision` with, per frame, the true boxes and classes and the detections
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


def average_precision(recall: np.ndarray, precision: np.ndarray) -> float:
    """The area under the precision-recall curve, precision made monotone (all-point interpolation)."""
    r = np.concatenate([[0.0], recall, [1.0]])
    p = np.concatenate([[0.0], precision, [0.0]])
    for i in range(len(p) - 2, -1, -1):
        p[i] = max(p[i], p[i + 1])
    changes = np.nonzero(r[1:] != r[:-1])[0]
    return float(np.sum((r[changes + 1] - r[changes]) * p[changes + 1]))


def mean_average_precision(truth: Sequence[tuple[np.ndarray, np.ndarray]], found: Sequence[list[dict]],
                           classes: int, threshold: float = 0.5) -> tuple[float, list[float]]:
    """mAP over the classes that occur, and AP per class (NaN for a class with no true box)."""
    per_class = []
    for kind in range(classes):
        scored = []
        positives = 0
        matched: list[np.ndarray] = []
        for frame_index, ((boxes, labels), detections) in enumerate(zip(truth, found, strict=True)):
            mine = boxes[labels == kind]
            positives += len(mine)
            matched.append(np.zeros(len(mine), dtype=bool))
            for d in detections:
                if d["class"] == kind:
                    scored.append((d["score"], frame_index, d["box2d"]))
        if positives == 0:
            per_class.append(float("nan"))
            continue
        scored.sort(key=lambda item: -item[0])
        hits = np.zeros(len(scored))
        for i, (_, frame_index, box) in enumerate(scored):
            boxes, labels = truth[frame_index]
            mine = boxes[labels == kind]
            overlaps = iou(box, mine)
            if len(overlaps):
                best = int(np.argmax(overlaps))
                if overlaps[best] >= threshold and not matched[frame_index][best]:
                    matched[frame_index][best] = True
                    hits[i] = 1
        true_positives = np.cumsum(hits)
        recall = true_positives / positives
        precision = true_positives / np.arange(1, len(scored) + 1) if len(scored) else np.zeros(0)
        per_class.append(average_precision(recall, precision))
    present = [ap for ap in per_class if not np.isnan(ap)]
    return (float(np.mean(present)) if present else 0.0), per_class
