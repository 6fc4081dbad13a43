"""The head RGB-D camera: rendering, intrinsics, and back-projection of depth to 3D points.

Rendering costs ~10 ms at 320×240 with the ground drawn by ``CheckerFloor`` (~30 ms by the renderer): call
``HeadCamera.capture`` only when perceiving.
"""

from __future__ import annotations

from contextlib import nullcontext
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.sim.bullet import p
from handlebt.sim.floor import CheckerFloor

NEAR, FAR = 0.05, 6.0


@dataclass
class Frame:
    """One RGB-D capture: images, the segmentation mask, and the camera's pose and intrinsics."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32, metres along the optical axis
    segmentation: np.ndarray  # (H, W) int32: body + ((link + 1) << 24), -1 for background
    intrinsics: np.ndarray  # 3×3 K
    camera_to_world: np.ndarray  # 4×4; camera frame x right, y down, z forward (OpenCV)
    far: float = FAR  # m: the far clip; a pixel this deep saw nothing
    stamp: float | None = None  # s, the episode's time when it was captured (None: not stamped)

    def valid_depth(self) -> np.ndarray:
        """Pixels with a depth reading (nearer than the far clip)."""
        return self.depth < self.far * 0.99

    def back_project(self, mask: np.ndarray, origin: tuple[int, int] = (0, 0)) -> np.ndarray:
        """World points (N×3) of the pixels where ``mask`` is true, row by row. ``mask`` may cover a window
        of the image whose top-left pixel is ``origin`` (row, column): cheaper than a whole-image mask."""
        v, u = np.nonzero(mask)
        v, u = v + origin[0], u + origin[1]
        z = self.depth[v, u]
        fx, fy, cx, cy = self.intrinsics[0, 0], self.intrinsics[1, 1], self.intrinsics[0, 2], self.intrinsics[1, 2]
        cam = np.stack([(u - cx) * z / fx, (v - cy) * z / fy, z, np.ones_like(z)], axis=1)
        return (self.camera_to_world @ cam.T).T[:, :3]

    def link_mask(self, body: int, link: int) -> np.ndarray:
        return self.segmentation == (body + ((link + 1) << 24))

    def body_mask(self, body: int) -> np.ndarray:
        """Pixels of any of ``body``'s links (its base's too): the robot's own, or a scene's."""
        return (self.segmentation >= 0) & ((self.segmentation & 0xFFFFFF) == body)


class HeadCamera:
    """A pinhole camera on the robot's mast; optical axis along the camera link's x axis."""

    def __init__(self, width: int = 320, height: int = 240, vertical_fov_deg: float = 58.0):
        self.width, self.height = width, height
        self.fov = vertical_fov_deg
        fy = (height / 2) / np.tan(np.radians(vertical_fov_deg) / 2)
        # OpenCV convention (a pixel's centre at integer coordinates). PyBullet's TinyRenderer samples
        # each pixel at its lower-left corner (measured: masks sit half a pixel right of and above where
        # a centre-sampled pinhole puts them), hence the principal point at (W/2, H/2 - 1).
        self.intrinsics = np.array([[fy, 0, width / 2], [0, fy, height / 2 - 1], [0, 0, 1.0]])
        self.projection = p.computeProjectionMatrixFOV(vertical_fov_deg, width / height, NEAR, FAR)

    def may_see(self, position: np.ndarray, orientation: np.ndarray, points: np.ndarray) -> bool:
        """Whether anything inside the convex hull of ``points`` (N×3, world) may lie in the view from this
        pose: not when every point lies beyond one side of the view's pyramid (by a margin of two pixels),
        or nearer than the near clip."""
        rotation = Rotation.from_quat(orientation).as_matrix()
        forward, left, up = ((np.asarray(points) - position) @ rotation).T  # the camera link's axes: x ahead
        margin = 2 / self.intrinsics[1, 1]  # two pixels, as a tangent
        half_v = np.tan(np.radians(self.fov) / 2) + margin
        half_h = np.tan(np.radians(self.fov) / 2) * self.width / self.height + margin
        outside = (np.all(forward < NEAR) or np.all(left > half_h * forward) or np.all(-left > half_h * forward)
                   or np.all(up > half_v * forward) or np.all(-up > half_v * forward))
        return not outside

    def capture(self, client: int, position: np.ndarray, orientation: np.ndarray,
                light_direction: list[float] | None = None, light_ambient: float | None = None,
                light_diffuse: float | None = None, floor: CheckerFloor | None = None) -> Frame:
        """Render from ``position`` looking along the orientation's x axis (light: PyBullet's default); with a
        ``floor``, the renderer leaves the ground out and the floor draws it in (the same image, faster)."""
        rot = Rotation.from_quat(orientation).as_matrix()
        forward, left, up = rot[:, 0], rot[:, 1], rot[:, 2]
        view = p.computeViewMatrix(position.tolist(), (position + forward).tolist(), up.tolist())
        light: dict[str, object] = {}
        if light_direction is not None:
            light["lightDirection"] = light_direction
        if light_ambient is not None:
            light["lightAmbientCoeff"] = light_ambient
        if light_diffuse is not None:
            light["lightDiffuseCoeff"] = light_diffuse
        with floor.hidden(client) if floor is not None else nullcontext():
            _, _, rgba, depth_buffer, seg = p.getCameraImage(
                self.width, self.height, view, self.projection, renderer=p.ER_TINY_RENDERER,
                flags=p.ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX, physicsClientId=client, **light)
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)
        buffer = np.asarray(depth_buffer, dtype=np.float32).reshape(self.height, self.width)
        depth = (FAR * NEAR / (FAR - (FAR - NEAR) * buffer)).astype(np.float32)
        seg = np.asarray(seg, dtype=np.int64).reshape(self.height, self.width)
        seg = np.where(seg < 0, -1, seg).astype(np.int64)
        camera_to_world = np.eye(4)
        # OpenCV camera axes: x right (-left), y down (-up), z forward
        camera_to_world[:3, :3] = np.column_stack([-left, -up, forward])
        camera_to_world[:3, 3] = position
        rgb = rgba[:, :, :3].copy()
        if floor is not None:
            floor.fill(rgb, depth, seg, self.intrinsics, camera_to_world, FAR)
        return Frame(rgb, depth, seg, self.intrinsics.copy(), camera_to_world)
