"""The ground as the head camera sees it: PyBullet's checkered plane, drawn into a frame by casting each empty
pixel's ray onto it instead of by the renderer.

Use ``CheckerFloor.probe`` once per physics client (the stage does) and pass the floor to
``HeadCamera.capture``. TinyRenderer shades every pixel of every triangle it draws, and the ground fills about
half of a look's image: measured on drawer scenes, ~20 of the ~30 ms a 320×240 render took went to the
ground, where casting the rays takes ~1 ms. The ground is the plane z = 0 in 1 m squares of two colours,
and its shading does not vary over it (a directional light on a flat face; measured the same from every view),
so a pixel the renderer left empty shows the ground exactly where its ray meets the plane nearer than the far
clip: nothing lies below the ground to hide it. The colours are those TinyRenderer gives this client's plane,
read from two tiny renders, so frames keep the look of the rendered floor (the detector's input) and depth
agrees with the render's to 0.1 mm (its float32 depth buffer).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from handlebt.sim.bullet import p

SQUARE = 1.0  # m: the side of one of the plane's squares as TinyRenderer textures it
_PROBE_AT = (-20.5, -20.5)  # the middle of a square far from where any scene stands (an even one: -21 - 21)
_HIDDEN = (0.0, 0.0, 0.0, 0.0)  # TinyRenderer draws nothing of a shape with no opacity


@dataclass(frozen=True)
class CheckerFloor:
    """The ground body on one client and the two colours of its squares: ``even`` where ⌊x⌋ + ⌊y⌋ is even."""

    body: int
    even: tuple[int, int, int]
    odd: tuple[int, int, int]
    colour: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0)  # the ground's own rgba, restored after each render

    @classmethod
    def probe(cls, client: int, body: int) -> CheckerFloor:
        """Read the colours TinyRenderer draws ``body``'s plane in: a look straight down at an even square and
        at the odd one beside it, with nothing else near."""
        colours = []
        for dx in (0.0, SQUARE):
            x, y = _PROBE_AT[0] + dx, _PROBE_AT[1]
            view = p.computeViewMatrix([x, y, 0.5], [x, y, 0.0], [0.0, 1.0, 0.0])
            projection = p.computeProjectionMatrixFOV(10.0, 1.0, 0.05, 6.0)
            _, _, rgba, _, segmentation = p.getCameraImage(
                4, 4, view, projection, renderer=p.ER_TINY_RENDERER,
                flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX, physicsClientId=client)
            rgb = np.asarray(rgba, dtype=np.uint8).reshape(4, 4, 4)[:, :, :3]
            if not np.all(np.asarray(segmentation) == body) or len(np.unique(rgb.reshape(-1, 3), axis=0)) != 1:
                raise RuntimeError(f"the ground's colour could not be read on client {client}: the probe at "
                                   f"({x}, {y}) saw something other than one square of the ground")
            colours.append(tuple(int(c) for c in rgb[0, 0]))
        shape = p.getVisualShapeData(body, physicsClientId=client)
        colour = tuple(float(c) for c in shape[0][7]) if shape else (1.0, 1.0, 1.0, 1.0)
        return cls(body, colours[0], colours[1], colour)  # type: ignore[arg-type]

    @contextmanager
    def hidden(self, client: int) -> Iterator[None]:
        """Leave the ground out of the renders made inside: ``fill`` draws it after."""
        p.changeVisualShape(self.body, -1, rgbaColor=_HIDDEN, physicsClientId=client)
        try:
            yield
        finally:
            p.changeVisualShape(self.body, -1, rgbaColor=self.colour, physicsClientId=client)

    def fill(self, rgb: np.ndarray, depth: np.ndarray, segmentation: np.ndarray, intrinsics: np.ndarray,
             camera_to_world: np.ndarray, far: float) -> None:
        """Draw the ground, in place, into the pixels a render left empty (``segmentation`` -1) whose rays
        meet it nearer than ``far`` (depth along the optical axis, as the render's; OpenCV camera axes)."""
        height, width = segmentation.shape
        rays = _rays(intrinsics[0, 0], intrinsics[1, 1], intrinsics[0, 2], intrinsics[1, 2], height, width)
        (x0, y0, z0), (along_x, along_y, along_z) = camera_to_world[:3, 3], camera_to_world[:3, :3] @ rays
        pixels = np.flatnonzero((segmentation.ravel() < 0) & (along_z < 0))  # empty, and looking down
        depth_there = -z0 / along_z[pixels]  # the depth at which each ray meets z = 0
        near = depth_there < far
        pixels, depth_there = pixels[near], depth_there[near]
        x, y = x0 + along_x[pixels] * depth_there, y0 + along_y[pixels] * depth_there
        odd = (np.floor(x / SQUARE).astype(np.int64) + np.floor(y / SQUARE).astype(np.int64)) & 1
        colours = np.array([self.even, self.odd], dtype=np.uint8).view(_PIXEL).ravel()
        rgb.reshape(-1, 3).view(_PIXEL).ravel()[pixels] = colours[odd]  # whole pixels at a time (3× faster)
        depth.reshape(-1)[pixels] = depth_there
        segmentation.reshape(-1)[pixels] = self.body


_PIXEL = np.dtype((np.void, 3))  # an RGB pixel as one item


@lru_cache(maxsize=4)
def _rays(fx: float, fy: float, cx: float, cy: float, height: int, width: int) -> np.ndarray:
    """Each pixel's ray in the camera's frame, per unit of depth (3 × H·W, row by row)."""
    v, u = np.mgrid[0:height, 0:width]
    return np.stack([((u - cx) / fx).ravel(), ((v - cy) / fy).ravel(), np.ones(height * width)])
