"""A small CenterNet-style handle detector (torch): class heat-maps, box sizes and offsets at stride 4.

Use ``detect`` on an RGB-D frame with a ``HandleNet``; ``train`` fits one to labelled
frames (``handlebt.sim.handle_gallery`` renders them). The network sees the colour image and the depth
image's relief (how far each pixel stands in front of its surroundings): a handle stands off its
door, whatever its colour. Small enough to run on one CPU core in milliseconds. No PyBullet here,
and nothing downloaded: the weights come from our own training only.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

import cv2
import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from handlebt.models.detection_metrics import iou
from handlebt.models.refiner import Candidates, Refiner, refine

if TYPE_CHECKING:
    from handlebt.models.onnx_inference import CompiledHandleNet, CompiledRefiner
from handlebt.models.training_steps import run_steps

STRIDE = 4
CLASSES = ("horizontal_bar", "vertical_bar", "lever", "knob")  # the paper's handle classes, in label order
WEIGHTS_FORMAT = "handlebt.handle_detector/3"
WEIGHTS = Path(__file__).resolve().parent / "params" / "handle_detector.pt"  # the shipped, trained weights
CHANNELS = 4  # red, green, blue, depth relief
RELIEF_WINDOW = 15  # pixels: the neighbourhood a pixel's depth is compared with
RELIEF_SCALE = 0.05  # metres of standing out that reads as 1
NO_READING = 5.9  # m: a depth this far is a pixel the camera has no reading for (its far clip, or a hole)
REFINER_WEIGHTS = Path(__file__).resolve().parent / "params" / "handle_refiner.pt"  # the second stage, if trained
DENSE_THRESHOLD = 0.2  # the weakest dense peak detect gives by default
REFINED_THRESHOLD = 0.05  # and the weakest refined score (the geometric mean of its probability and its peak's)
CANDIDATE_THRESHOLD = 0.1  # with a refiner, dense peaks this strong are looked at again
CANDIDATES = 20  # at most this many of them a frame


def frame_input(rgb: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """The network's input for one frame, 4×H×W float32 (contiguous, planar): colour in 0–1 and the depth
    relief in −1–1: how far each pixel stands out of the mean of its neighbours that have a reading (a pixel
    without one, a hole or beyond the far clip, stands out by nothing). Planar because ONNX Runtime's
    convolutions take it so: the compiled network copies nothing before it runs."""
    depth = np.asarray(depth, dtype=np.float32)
    out = np.empty((CHANNELS, *depth.shape), np.float32)
    for channel, plane in enumerate(cv2.split(np.ascontiguousarray(rgb, dtype=np.uint8))):
        np.multiply(plane, np.float32(1 / 255.0), out=out[channel], dtype=np.float32)
    valid = (depth < NO_READING).astype(np.float32)
    window = (RELIEF_WINDOW, RELIEF_WINDOW)
    weight = cv2.blur(valid, window, borderType=cv2.BORDER_REPLICATE)
    relief = cv2.blur(depth * valid, window, borderType=cv2.BORDER_REPLICATE)
    relief /= np.maximum(weight, np.float32(1e-3))
    relief -= depth
    relief *= valid * np.float32(1 / RELIEF_SCALE)
    np.clip(relief, -1.0, 1.0, out=out[3])
    return out


def _strided(cin: int, cout: int) -> list[nn.Module]:
    """Halve the resolution with a strided 3×3 convolution."""
    return [nn.Conv2d(cin, cout, 3, 2, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True)]


def _down(cin: int, cout: int) -> nn.Sequential:
    """Halve the resolution: a strided 3×3 convolution, then a depthwise-separable one."""
    return nn.Sequential(*_strided(cin, cout), *_separable(cout, cout))


def _separable(cin: int, cout: int) -> list[nn.Module]:
    """A pointwise then a depthwise 3×3 convolution: most of a 3×3's reach for a fraction of its cost."""
    return [nn.Conv2d(cin, cout, 1, bias=False), nn.Conv2d(cout, cout, 3, 1, 1, groups=cout, bias=False),
            nn.BatchNorm2d(cout), nn.ReLU(inplace=True)]


class HandleNet(nn.Module):
    """Input (4×H×W, see ``frame_input``) → class heat-maps, log box sizes (2) and centre offsets (2),
    all at H/4 × W/4."""

    def __init__(self, classes: int = len(CLASSES), width: int = 12):
        super().__init__()
        self.classes, self.width = classes, width
        self.stem = nn.Sequential(*_strided(CHANNELS, width))  # /2: a single convolution where pixels are most
        self.down1 = _down(width, width * 2)  # /4
        # wider where the image is small: telling a lever from a short bar takes context, which costs little there
        self.down2 = _down(width * 2, width * 4)  # /8
        self.down3 = _down(width * 4, width * 6)  # /16
        self.up2 = nn.Sequential(*_separable(width * 6 + width * 4, width * 4))
        self.up1 = nn.Sequential(*_separable(width * 4 + width * 2, width * 2), *_separable(width * 2, width * 2))
        self.heat = nn.Conv2d(width * 2, classes, 1)
        self.size = nn.Conv2d(width * 2, 2, 1)
        self.offset = nn.Conv2d(width * 2, 2, 1)
        nn.init.constant_(self.heat.bias, -2.19)  # type: ignore[arg-type]  # start near a 10 % prior: a stable focal loss
        self.folded = False

    def fold_batch_norm(self) -> HandleNet:
        """Merge each batch normalisation into the convolution before it, the three heads into one
        convolution and each decoder block's concatenation away (``_FoldedUp``), in place, and keep the
        weights channels-last (oneDNN's fast layout for depthwise convolutions on a CPU): the same outputs
        (to float rounding) in less time. Use it on a trained network before inference; it cannot train
        or be saved after."""
        for name, block in list(self.named_children()):
            if isinstance(block, nn.Sequential):
                setattr(self, name, nn.Sequential(*_folded(list(block))))
        self.up2 = _FoldedUp(self.up2, coarse_channels=_out_channels(self.down3))  # type: ignore[assignment]
        self.up1 = _FoldedUp(self.up1, coarse_channels=_out_channels(self.up2.rest))  # type: ignore[arg-type,assignment]
        self.heads = nn.Conv2d(self.heat.in_channels, self.classes + 4, 1)  # the three heads in one convolution
        with torch.no_grad():
            self.heads.weight.copy_(torch.cat([self.heat.weight, self.size.weight, self.offset.weight]))
            self.heads.bias.copy_(torch.cat([self.heat.bias, self.size.bias, self.offset.bias]))  # type: ignore[list-item,union-attr]
        del self.heat, self.size, self.offset
        self.folded = True
        return self.to(memory_format=torch.channels_last).eval()  # type: ignore[call-overload]

    def forward(self, image: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        s4 = self.down1(self.stem(image))
        s8 = self.down2(s4)
        s16 = self.down3(s8)
        if self.folded:
            return torch.split(self.heads(self.up1(self.up2(s16, s8), s4)), [self.classes, 2, 2], 1)  # type: ignore[return-value]
        u8 = self.up2(torch.cat([F.interpolate(s16, size=s8.shape[-2:], mode="nearest"), s8], 1))
        u4 = self.up1(torch.cat([F.interpolate(u8, size=s4.shape[-2:], mode="nearest"), s4], 1))
        return self.heat(u4), self.size(u4), self.offset(u4)


class DenseNetwork(Protocol):
    """What ``detect`` looks with: a ``HandleNet``, or one compiled for ONNX Runtime
    (``handlebt.models.onnx_inference.CompiledHandleNet``, what ``load_detector`` gives)."""

    classes: int

    def __call__(self, image: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]: ...


def _out_channels(block: nn.Sequential) -> int:
    return next(layer.out_channels for layer in reversed(block) if isinstance(layer, nn.Conv2d))


class _FoldedUp(nn.Module):
    """A decoder block as inference runs it: its first 1×1 convolution, over the upsampled coarse map and
    the skip concatenated, split in two, the coarse half applied before upsampling (a 1×1 convolution and
    nearest upsampling commute). The same outputs, without the concatenation, and that half's work on a
    quarter of the pixels."""

    def __init__(self, block: nn.Sequential, coarse_channels: int):
        super().__init__()
        first = block[0]
        assert isinstance(first, nn.Conv2d) and first.kernel_size == (1, 1) and first.bias is None
        self.coarse = nn.Conv2d(coarse_channels, first.out_channels, 1, bias=False)
        self.skip = nn.Conv2d(first.in_channels - coarse_channels, first.out_channels, 1, bias=False)
        with torch.no_grad():
            self.coarse.weight.copy_(first.weight[:, :coarse_channels])
            self.skip.weight.copy_(first.weight[:, coarse_channels:])
        self.rest = nn.Sequential(*list(block)[1:])

    def forward(self, coarse: torch.Tensor, skip: torch.Tensor) -> torch.Tensor:
        merged = self.skip(skip)
        merged += F.interpolate(self.coarse(coarse), size=skip.shape[-2:], mode="nearest")
        return self.rest(merged)


def _folded(layers: list[nn.Module]) -> list[nn.Module]:
    out: list[nn.Module] = []
    for layer in layers:
        if isinstance(layer, nn.BatchNorm2d) and out and isinstance(out[-1], nn.Conv2d):
            conv = out.pop()
            scale = layer.weight / torch.sqrt(layer.running_var + layer.eps)  # type: ignore[arg-type,operator]
            merged = nn.Conv2d(conv.in_channels, conv.out_channels, conv.kernel_size, conv.stride, conv.padding,  # type: ignore[arg-type]
                               groups=conv.groups, bias=True)  # type: ignore[arg-type]
            with torch.no_grad():
                merged.weight.copy_(conv.weight * scale.reshape(-1, 1, 1, 1))  # type: ignore[operator]
                bias = conv.bias if conv.bias is not None else torch.zeros_like(layer.running_mean)
                merged.bias.copy_((bias - layer.running_mean) * scale + layer.bias)  # type: ignore[operator,union-attr]
            out.append(merged)
        else:
            out.append(layer)
    return out


def targets(boxes: np.ndarray, classes: np.ndarray, shape: tuple[int, int], count: int) -> dict[str, np.ndarray]:
    """Training targets for one frame: Gaussian heat-maps at box centres, log sizes and offsets there."""
    height, width = shape[0] // STRIDE, shape[1] // STRIDE
    heat = np.zeros((count, height, width), np.float32)
    size = np.zeros((2, height, width), np.float32)
    offset = np.zeros((2, height, width), np.float32)
    mask = np.zeros((height, width), np.float32)
    ys, xs = np.mgrid[0:height, 0:width]
    for (x0, y0, x1, y1), kind in zip(boxes, classes, strict=True):
        cx, cy = (x0 + x1) / 2 / STRIDE, (y0 + y1) / 2 / STRIDE
        w, h = (x1 - x0) / STRIDE, (y1 - y0) / STRIDE
        ix, iy = min(int(cx), width - 1), min(int(cy), height - 1)
        sx, sy = max(w / 6, 0.5), max(h / 6, 0.5)
        heat[kind] = np.maximum(heat[kind], np.exp(-((xs - ix) ** 2 / (2 * sx**2) + (ys - iy) ** 2 / (2 * sy**2))))
        size[:, iy, ix] = (np.log(x1 - x0), np.log(y1 - y0))
        offset[:, iy, ix] = (cx - ix, cy - iy)
        mask[iy, ix] = 1.0
    return {"heat": heat, "size": size, "offset": offset, "mask": mask}


def loss(outputs: tuple[torch.Tensor, ...], batch: dict[str, torch.Tensor]) -> torch.Tensor:
    """Focal loss on the heat-maps plus L1 on log sizes and offsets at the centres, per object."""
    heat_logits, size, offset = outputs
    heat = torch.sigmoid(heat_logits).clamp(1e-4, 1 - 1e-4)
    target = batch["heat"]
    positive = target.eq(1).float()
    focal = -(positive * (1 - heat) ** 2 * torch.log(heat)
              + (1 - positive) * (1 - target) ** 4 * heat**2 * torch.log(1 - heat)).sum()
    centres = batch["mask"].unsqueeze(1)
    regression = ((torch.abs(size - batch["size"]) + torch.abs(offset - batch["offset"])) * centres).sum()
    return (focal + regression) / centres.sum().clamp(min=1)


def to_tensor(inputs: np.ndarray) -> torch.Tensor:
    """C×H×W array (from ``frame_input``) → tensor."""
    return torch.from_numpy(np.ascontiguousarray(inputs))


_NEIGHBOURS = np.ones((3, 3), np.uint8)
SAME_OBJECT_IOU = 0.5  # boxes of different classes overlapping this much are one handle called two things


@torch.inference_mode()
def candidates(net: DenseNetwork, inputs: torch.Tensor, threshold: float, top: int) -> Candidates:
    """The dense network's candidates in one frame's input (1×4×H×W): its class heat-maps' peaks (local
    maxima among their 8 neighbours) above ``threshold``, the ``top`` best, each with its box and every
    class's score there."""
    heat_logits, size, offset = net(inputs)
    heat = np.ascontiguousarray(torch.sigmoid(heat_logits)[0].numpy())
    peaks = (heat > threshold) & (heat == np.stack([cv2.dilate(channel, _NEIGHBOURS) for channel in heat]))
    kinds, ys, xs = np.nonzero(peaks)
    scores = heat[kinds, ys, xs]
    order = np.argsort(-scores, kind="stable")[:top]
    kinds, ys, xs, scores = kinds[order], ys[order], xs[order], scores[order]
    size, offset = size[0].numpy(), offset[0].numpy()  # type: ignore[assignment]
    widths, heights = np.exp(np.clip(size[:, ys, xs], -1.0, 6.0))
    centres_x = (xs + offset[0, ys, xs]) * STRIDE
    centres_y = (ys + offset[1, ys, xs]) * STRIDE
    boxes = np.stack([centres_x - widths / 2, centres_y - heights / 2, centres_x + widths / 2,
                      centres_y + heights / 2], 1).reshape(-1, 4)
    return Candidates(boxes, kinds, scores, heat[:, ys, xs].T.reshape(-1, net.classes))


@torch.inference_mode()
def detect(net: DenseNetwork, rgb: np.ndarray, depth: np.ndarray, threshold: float | None = None, top: int = 20,
           refiner: Refiner | None = None) -> list[dict]:
    """Detections in one RGB-D frame, per class (as mAP scores them): class index, score and box (x0, y0,
    x1, y1 in pixels), the ``top`` best above ``threshold`` (by default ``DENSE_THRESHOLD``, or
    ``REFINED_THRESHOLD`` with a refiner: the two stages' scores are not on one scale). With a
    ``refiner`` (``handlebt.models.refiner``), the dense network's peaks above ``CANDIDATE_THRESHOLD`` are
    its candidates and it classes and boxes them. To act on them, take ``one_per_handle`` of these."""
    if isinstance(net, nn.Module) and net.training:
        net.eval()
    inputs = torch.from_numpy(frame_input(rgb, depth))
    if refiner is not None:
        found = candidates(net, inputs.unsqueeze(0), CANDIDATE_THRESHOLD, CANDIDATES)
        return refine(refiner, inputs, found, REFINED_THRESHOLD if threshold is None else threshold, top)
    found = candidates(net, inputs.unsqueeze(0), DENSE_THRESHOLD if threshold is None else threshold, top)
    return [{"class": kind, "score": score, "box2d": box}
            for kind, score, box in zip(found.classes.tolist(), found.scores.tolist(), found.boxes.tolist(),
                                        strict=True)]


ZOOM_TILES = ((0.0, 0.0), (0.0, 0.5), (0.5, 0.0), (0.5, 0.5), (0.25, 0.25))
"""Where the tiles of a zoomed look start, as shares of the frame (row, column): its four quarters and its centre."""


def detect_zoomed(net: DenseNetwork, rgb: np.ndarray, depth: np.ndarray, threshold: float | None = None,
                  refiner: Refiner | None = None) -> list[dict]:
    """``detect`` on the whole frame and on each quarter of it (and its centre) enlarged twice over, the tiles'
    boxes put back in the frame's pixels: handles too small for the network at a few metres are found in the
    tiles (the network was trained on handles 0.6-1.5 m away). Five times ``detect``'s time; take
    ``one_per_handle`` of the result, which also merges a handle found twice."""
    height, width = depth.shape
    found = detect(net, rgb, depth, threshold, refiner=refiner)
    for row, column in ZOOM_TILES:
        y0, x0 = int(row * height), int(column * width)
        tile = (slice(y0, y0 + height // 2), slice(x0, x0 + width // 2))
        grown_rgb = cv2.resize(rgb[tile], (width, height), interpolation=cv2.INTER_LINEAR)
        grown_depth = cv2.resize(depth[tile], (width, height), interpolation=cv2.INTER_NEAREST)
        for d in detect(net, grown_rgb, grown_depth, threshold, refiner=refiner):
            x_0, y_0, x_1, y_1 = d["box2d"]
            found.append({**d, "box2d": [x0 + x_0 / 2, y0 + y_0 / 2, x0 + x_1 / 2, y0 + y_1 / 2]})
    return found


def one_per_handle(detections: list[dict]) -> list[dict]:
    """The detections with one class per handle: where boxes of different classes overlap by
    ``SAME_OBJECT_IOU`` or more (a lever the network half-believes a short bar too), the best-scoring
    class is kept. Use it before acting on what ``detect`` found (a robot must decide what a handle is)."""
    kept: list[dict] = []
    for detection in sorted(detections, key=lambda d: -d["score"]):
        if not kept or iou(detection["box2d"], np.array([k["box2d"] for k in kept])).max() < SAME_OBJECT_IOU:
            kept.append(detection)
    return kept



def pixel_box(box: list[float], shape: tuple[int, int]) -> list[int] | None:
    """A detector's sub-pixel box as whole pixels within the image (rounded outward); None if none is left."""
    height, width = shape
    x0, y0, x1, y1 = box
    whole = [max(0, int(np.floor(x0))), max(0, int(np.floor(y0))), min(width, int(np.ceil(x1))),
             min(height, int(np.ceil(y1)))]
    return whole if whole[2] > whole[0] and whole[3] > whole[1] else None


@dataclass(frozen=True)
class TrainingFrame:
    """One labelled frame as training keeps it: the network's input (float16, see ``frame_input``),
    boxes (N×4 pixels) and class indices (N). A tenth of a rendered frame's memory."""

    inputs: np.ndarray
    boxes: np.ndarray
    classes: np.ndarray


def training_frame(labelled: Any) -> TrainingFrame:
    """What training needs of a labelled frame (anything with rgb, depth, boxes and classes)."""
    return TrainingFrame(frame_input(labelled.rgb, labelled.depth).astype(np.float16),
                         np.asarray(labelled.boxes, np.float32).reshape(-1, 4), np.asarray(labelled.classes))


class _Crops:
    """Random training crops of labelled frames, flipped and colour-jittered: many views of few renders."""

    def __init__(self, frames: Sequence[TrainingFrame], crop: tuple[int, int], rng: np.random.Generator):
        self.inputs = [f.inputs for f in frames]
        self.labels = [(f.boxes, f.classes) for f in frames]
        self.crop, self.rng = crop, rng

    def batch(self, size: int, classes: int) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
        height, width = self.crop
        images, made = [], []
        for index in self.rng.integers(len(self.inputs), size=size):
            full = self.inputs[index]
            top = int(self.rng.integers(0, (full.shape[1] - height) // STRIDE + 1)) * STRIDE
            left = int(self.rng.integers(0, (full.shape[2] - width) // STRIDE + 1)) * STRIDE
            image = full[:, top:top + height, left:left + width].astype(np.float32)
            boxes, kinds = self.labels[index]
            boxes = boxes - [left, top, left, top]
            boxes = np.clip(boxes, 0, [width, height, width, height])
            keep = ((boxes[:, 2] - boxes[:, 0]) >= 1) & ((boxes[:, 3] - boxes[:, 1]) >= 1)
            boxes, kinds = boxes[keep], kinds[keep]
            if self.rng.random() < 0.5:  # a mirror image shows the same kinds of handle
                image = image[:, :, ::-1]
                boxes = np.column_stack([width - boxes[:, 2], boxes[:, 1], width - boxes[:, 0], boxes[:, 3]])
            image[:3] = np.clip(image[:3] * self.rng.uniform(0.75, 1.25, (3, 1, 1))
                                + self.rng.uniform(-0.1, 0.1), 0, 1)
            images.append(to_tensor(image))
            made.append(targets(boxes, kinds, (height, width), classes))
        return torch.stack(images), {key: torch.from_numpy(np.stack([m[key] for m in made])) for key in made[0]}


def _one_cycle(optimiser: torch.optim.Optimizer, learning_rate: float, steps: int) -> Any:
    """The one-cycle schedule (10 % warm-up, then annealing) for any number of steps: a short run warms up
    for one step (OneCycleLR divides by zero when its warm-up rounds to none); under 4 steps, none."""
    if steps < 4:
        return torch.optim.lr_scheduler.LambdaLR(optimiser, lambda step: 1.0)
    return torch.optim.lr_scheduler.OneCycleLR(optimiser, learning_rate, total_steps=steps,
                                               pct_start=max(0.1, 2.0 / steps))


def train(net: HandleNet, frames: Sequence, steps: int, batch_size: int = 32, learning_rate: float = 4e-3,
          crop: tuple[int, int] = (128, 128), seed: int = 0,
          on_progress: Callable[[int, float], None] | None = None, report_every: int = 100) -> list[float]:
    """Fit ``net`` to labelled frames (``TrainingFrame``, or anything with rgb, depth, boxes and
    classes) in ``steps`` batches of random crops, reproducibly for a seed; the mean loss of each
    ``report_every`` steps."""
    if net.folded:
        raise ValueError("a network whose batch normalisation was folded for inference cannot train")
    torch.manual_seed(seed)
    frames = [f if isinstance(f, TrainingFrame) else training_frame(f) for f in frames]
    crops = _Crops(frames, crop, np.random.default_rng(seed))
    optimiser = torch.optim.AdamW(net.parameters(), lr=learning_rate, weight_decay=1e-4)
    schedule = _one_cycle(optimiser, learning_rate, steps)
    net.train()

    def batch_loss() -> torch.Tensor:
        images, batch = crops.batch(batch_size, net.classes)
        return loss(net(images), batch)

    history = run_steps(optimiser, schedule, steps, batch_loss, on_progress, report_every)
    net.eval()
    return history


def save_weights(net: HandleNet, path, meta: dict | None = None) -> None:
    """Write the network's weights with what is needed to rebuild it (atomically)."""
    if net.folded:
        raise ValueError("a network folded for inference has another layout: save it before folding")
    path = Path(path)
    partial = path.with_name(path.name + ".partial")
    torch.save({"format": WEIGHTS_FORMAT, "width": net.width, "classes": list(CLASSES),
                "state": net.state_dict(), "meta": meta or {}}, partial)
    partial.replace(path)


def load_weights(path, folded: bool = True) -> HandleNet:
    """A trained network from a file written by ``save_weights``, folded for inference (see
    ``HandleNet.fold_batch_norm``; ``folded=False``: as it was trained, to train it further); ValueError when
    the file is not one."""
    try:
        saved = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds for a file that is not its own
        raise ValueError(f"not a handle detector weights file ({type(exc).__name__})") from None
    found = saved.get("format") if isinstance(saved, dict) else None
    if isinstance(found, str) and found.startswith(WEIGHTS_FORMAT.rsplit("/", 1)[0] + "/") and found != WEIGHTS_FORMAT:
        raise ValueError(f"handle detector weights of another version of the network ({found}; this handlebt "
                         f"reads {WEIGHTS_FORMAT}): retrain them with `handlebt detector train`")
    if found != WEIGHTS_FORMAT:
        raise ValueError(f"not a handle detector weights file (expected format {WEIGHTS_FORMAT})")
    net = HandleNet(len(saved["classes"]), int(saved["width"]))
    try:
        net.load_state_dict(saved["state"])
    except RuntimeError:
        raise ValueError(f"weights for another layout of the network (expected format {WEIGHTS_FORMAT})") from None
    return net.fold_batch_norm() if folded else net


def file_digest(path) -> str:
    """The SHA-256 of a weights file's bytes: which dense network a refiner was trained over."""
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def loaded_files(weights=None) -> dict[str, str]:
    """Each file ``load_detector`` loads by default (the dense weights, ``WEIGHTS`` unless
    ``weights``, the refiner where one is trained) by name, with the first 16 hex digits of its SHA-256:
    for a model fitted on what the CNN saw, which networks looked."""
    dense = Path(weights if weights is not None else WEIGHTS)
    files = [dense] + ([REFINER_WEIGHTS] if REFINER_WEIGHTS.is_file() else [])
    return {path.name: file_digest(path)[:16] for path in files}


def load_detector(weights=None, refiner_path=None,
                  dense_only: bool = False) -> tuple[CompiledHandleNet, CompiledRefiner | None]:
    """The dense network in ``weights`` (by default ``WEIGHTS``) and the refiner in ``refiner_path`` (by
    default the shipped one, ``REFINER_WEIGHTS``, where there is one; none if ``dense_only``), compiled
    for ONNX Runtime (``handlebt.models.onnx_inference``): what evaluation and perception detect with. ValueError
    when a file is not one, or the refiner was trained over other dense weights."""
    from handlebt.models.onnx_inference import CompiledHandleNet, CompiledRefiner
    from handlebt.models.refiner import load_refiner

    weights = weights if weights is not None else WEIGHTS
    net = CompiledHandleNet(load_weights(weights))
    path = Path(refiner_path) if refiner_path is not None else REFINER_WEIGHTS
    if dense_only or (refiner_path is None and not path.is_file()):
        return net, None
    return net, CompiledRefiner(load_refiner(path, file_digest(weights)))
