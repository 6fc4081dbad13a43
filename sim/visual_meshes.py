"""The robot's visual meshes as the camera's renderer sees them, for leaving out those it cannot see.

PyBullet's TinyRenderer transforms and rasterises every triangle of every visible shape, in view or not
(~0.2 µs a triangle; the Panda's links have 7 000-22 000 each). Use ``visual_meshes`` once per robot
body to get each mesh link's outline: the vertices of its mesh's convex hull, in the link's frame. Every
triangle lies inside that hull, so a link whose outline lies wholly beyond one side of the camera's
view can colour no pixel, and hiding it changes no pixel of the render.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from handlebt.sim.bullet import p


@dataclass(frozen=True)
class VisualMesh:
    """One link's mesh: its colour (to restore after hiding it) and its outline in the link's frame."""

    link: int
    colour: tuple[float, float, float, float]
    outline: np.ndarray  # (N, 3): the hull's vertices, metres, in the link's (URDF) frame


@cache
def _outline(path: str, scale: tuple[float, ...], position: tuple[float, ...],
             orientation: tuple[float, ...]) -> np.ndarray:
    """The convex hull's vertices of a Wavefront OBJ mesh, scaled and placed by its visual frame (read once
    per process: every world's robot has the same)."""
    with Path(path).open() as mesh:
        vertices = np.array([line.split()[1:4] for line in mesh if line.startswith("v ")], dtype=float)
    hull = vertices[ConvexHull(vertices).vertices] * np.asarray(scale, dtype=float)
    return np.asarray(position) + Rotation.from_quat(orientation).apply(hull)


def visual_meshes(body: int, client: int) -> list[VisualMesh]:
    """The links of ``body`` (not its base) drawn as one OBJ mesh each, each with its outline placed as
    PyBullet places the visual (its local visual frame, relative to the link's URDF frame). A link with
    other shapes, or several, is left out (so always drawn): hiding it would hide them too, and one colour
    could not restore them; so is a mesh in another format."""
    shapes: dict[int, list] = {}
    for data in p.getVisualShapeData(body, physicsClientId=client):
        shapes.setdefault(data[1], []).append(data)
    meshes = []
    for link, (data, *others) in shapes.items():
        geometry, scale, position, orientation, colour = data[2], data[3], data[5], data[6], data[7]
        path = data[4].decode()
        if others or geometry != p.GEOM_MESH or link < 0 or not path.lower().endswith(".obj"):
            continue
        meshes.append(VisualMesh(link, tuple(colour), _outline(path, tuple(scale), tuple(position),
                                                               tuple(orientation))))
    return meshes
