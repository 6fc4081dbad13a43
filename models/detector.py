"""A small CenterNet-style handle detector (torch): class heat-maps, box sizes and offsets at stride 4.

Use :func:`detect` on an RGB frame with a :class:`HandleNet`; :func:`train` fits one to labelled
frames (``sim.handle_gallery`` renders them). Small enough to run on one CPU core in milliseconds.
No PyBullet here, and nothing downloaded: the weights come from our own training only.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

STRIDE = 4
CLASSES = ("horizontal_bar", "vertical_bar", "lever", "knob")  # the paper's handle classes, in label order
WEIGHTS_FORMAT = "handlebt.handle_detector/1"


def _block(cin: int, cout: int, stride: int) -> nn.Sequential:
    """A strided 3×3 convolution, then a depthwise-separable one: cheap on a CPU."""
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
                         nn.Conv2d(cout, cout, 3, 1, 1, groups=cout, bias=False), nn.Conv2d(cout, cout, 1, bias=False),
                         nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class HandleNet(nn.Module):
    """Image (3×H×W, values 0–1) → heat-maps (classes), sizes (2) and offsets (2), all at H/4 × W/4."""

    def __init__(self, classes: int = 4, width: int = 12):
        super().__init__()
        self.classes, self.width = classes, width
        self.stem = _block(3, width, 2)  # /2
        self.down1 = _block(width, width * 2, 2)  # /4
        self.down2 = _block(width * 2, width * 3, 2)  # /8
        self.down3 = _block(width * 3, width * 4, 2)  # /16
        self.up2 = _block(width * 4 + width * 3, width * 3, 1)
        self.up1 = _block(width * 3 + width * 2, width * 2, 1)
        self.heat = nn.Conv2d(width * 2, classes, 1)
        self.size = nn.Conv2d(width * 2, 2, 1)
        self.offset = nn.Conv2d(width * 2, 2, 1)
        nn.init.constant_(self.heat.bias, -2.19)  # start near a 10 % prior: a stable focal loss

    def forward(self, image: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        s4 = self.down1(self.stem(image))
        s8 = self.down2(s4)
        s16 = self.down3(s8)
        u8 = self.up2(torch.cat([F.interpolate(s16, size=s8.shape[-2:], mode="nearest"), s8], 1))
        u4 = self.up1(torch.cat([F.interpolate(u8, size=s4.shape[-2:], mode="nearest"), s4], 1))
        return self.heat(u4), self.size(u4), self.offset(u4)


def targets(boxes: np.ndarray, classes: np.ndarray, shape: tuple[int, int], count: int) -> dict[str, np.ndarray]:
    """Training targets for one frame: Gaussian heat-maps at box centres, sizes and offsets there."""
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
        size[:, iy, ix] = (w, h)
        offset[:, iy, ix] = (cx - ix, cy - iy)
        mask[iy, ix] = 1.0
    return {"heat": heat, "size": size, "offset": offset, "mask": mask}


def loss(outputs: tuple[torch.Tensor, ...], batch: dict[str, torch.Tensor]) -> torch.Tensor:
    """Focal loss on the heat-maps plus L1 on sizes and offsets at the centres, per object."""
    heat_logits, size, offset = outputs
    heat = torch.sigmoid(heat_logits).clamp(1e-4, 1 - 1e-4)
    target = batch["heat"]
    positive = target.eq(1).float()
    focal = -(positive * (1 - heat) ** 2 * torch.log(heat)
              + (1 - positive) * (1 - target) ** 4 * heat**2 * torch.log(1 - heat)).sum()
    centres = batch["mask"].unsqueeze(1)
    regression = 0.1 * (torch.abs(size - batch["size"]) * centres).sum() + (
        torch.abs(offset - batch["offset"]) * centres).sum()
    return (focal + regression) / centres.sum().clamp(min=1)


def to_tensor(rgb: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.ascontiguousarray(rgb)).permute(2, 0, 1).float().div(255.0)


@torch.no_grad()
def detect(net: HandleNet, rgb: np.ndarray, threshold: float = 0.3, top: int = 20) -> list[dict]:
    """Detections in one RGB frame: class index, score and box (x0, y0, x1, y1 in pixels)."""
    net.eval()
    heat_logits, size, offset = net(to_tensor(rgb).unsqueeze(0))
    heat = torch.sigmoid(heat_logits)[0]
    peaks = (heat == F.max_pool2d(heat.unsqueeze(0), 3, 1, 1)[0]) & (heat > threshold)
    scores = heat[peaks]
    kinds, ys, xs = torch.nonzero(peaks, as_tuple=True)
    found = []
    for i in torch.argsort(scores, descending=True)[:top].tolist():
        y, x = int(ys[i]), int(xs[i])
        w, h = size[0, :, y, x].tolist()
        dx, dy = offset[0, :, y, x].tolist()
        cx, cy = (x + dx) * STRIDE, (y + dy) * STRIDE
        half_w, half_h = max(w, 0.25) * STRIDE / 2, max(h, 0.25) * STRIDE / 2
        found.append({"class": int(kinds[i]), "score": float(scores[i]),
                      "box2d": [cx - half_w, cy - half_h, cx + half_w, cy + half_h]})
    return found


def train(net: HandleNet, frames: Sequence, epochs: int, batch_size: int = 16, learning_rate: float = 3e-3,
          seed: int = 0, on_epoch: Callable[[int, float], None] | None = None) -> list[float]:
    """Fit ``net`` to labelled frames (rgb, boxes, classes), reproducibly for a seed; the mean loss per epoch."""
    torch.manual_seed(seed)
    order_rng = np.random.default_rng(seed)
    shape = frames[0].rgb.shape[:2]
    images = torch.stack([to_tensor(f.rgb) for f in frames])
    made = [targets(f.boxes, f.classes, shape, net.classes) for f in frames]
    stacked = {key: torch.from_numpy(np.stack([m[key] for m in made])) for key in made[0]}
    steps = epochs * ((len(frames) + batch_size - 1) // batch_size)
    optimiser = torch.optim.AdamW(net.parameters(), lr=learning_rate, weight_decay=1e-4)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, learning_rate, total_steps=max(1, steps))
    history = []
    for epoch in range(epochs):
        net.train()
        order = order_rng.permutation(len(frames))
        total = 0.0
        for start in range(0, len(frames), batch_size):
            index = torch.from_numpy(order[start:start + batch_size])
            value = loss(net(images[index]), {key: v[index] for key, v in stacked.items()})
            optimiser.zero_grad()
            value.backward()
            optimiser.step()
            schedule.step()
            total += value.item() * len(index)
        history.append(total / len(frames))
        if on_epoch:
            on_epoch(epoch, history[-1])
    return history


def save_weights(net: HandleNet, path, meta: dict | None = None) -> None:
    """Write the network's weights with what is needed to rebuild it (atomically)."""
    from pathlib import Path

    path = Path(path)
    partial = path.with_name(path.name + ".partial")
    torch.save({"format": WEIGHTS_FORMAT, "width": net.width, "classes": list(CLASSES),
                "state": net.state_dict(), "meta": meta or {}}, partial)
    partial.replace(path)


def load_weights(path) -> HandleNet:
    """A trained network from a file written by :func:`save_weights`; ValueError when it is not one."""
    try:
        saved = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many kinds for a file that is not its own
        raise ValueError(f"not a handle detector weights file ({type(exc).__name__})") from None
    if not isinstance(saved, dict) or saved.get("format") != WEIGHTS_FORMAT:
        raise ValueError(f"not a handle detector weights file (expected format {WEIGHTS_FORMAT})")
    net = HandleNet(len(saved["classes"]), int(saved["width"]))
    net.load_state_dict(saved["state"])
    net.eval()
    return net
