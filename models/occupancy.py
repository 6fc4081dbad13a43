"""What the robot knows of the room's floor: an occupancy grid built from its own depth, and paths across it.

Use ``OccupancyGrid`` to fold depth points (odometry frame) into a map of the floor as the robot looks around
(``update_map`` does), and ``OccupancyGrid.path`` to find a way for the base to a standing pose that keeps its
footprint clear of everything seen (``go_to_handle`` does). Cells never seen count as free: the robot plans
through what it has not looked at, and the base's own guard stops it where it meets something.

The shortest path is scipy's Dijkstra (``scipy.sparse.csgraph``) over the grid's free cells, a well-kept solver
that is deterministic: the same map, start and goal always give the same path (OMPL's sampling planners take
their seed process-wide, once, so two episodes in one process would not plan alike).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

CELL = 0.05  # m: a grid cell's side
OBSTACLE_HEIGHTS = (0.06, 2.0)  # m: a depth point between these heights stands on the floor in the base's way
HITS_TO_OCCUPY = 2  # points in a cell before it counts as occupied (a lone noisy reading does not)
MAP_KEY = "room_map"  # the blackboard key update_map writes the grid to by default (the recorder draws it)
PATH_KEY = "base_path"  # where the navigation skills write the way the base will drive (x, y, odometry frame)
PLAN_CELL = 2  # plan on cells this many grid cells wide (0.1 m): the search stays quick


@dataclass(frozen=True)
class Path:
    """A way across the floor: waypoints (x, y in the odometry frame, m), the first the start, and its length."""

    waypoints: tuple[tuple[float, float], ...]
    length: float


class OccupancyGrid:
    """A square grid of the floor around the odometry frame's origin: which cells something stands in."""

    def __init__(self, half_extent: float = 8.0):
        self.half_extent = half_extent
        size = round(2 * half_extent / CELL)
        self.hits = np.zeros((size, size), dtype=np.int32)  # [ix, iy]: points of things standing on the floor
        self.floor = np.zeros((size, size), dtype=np.int32)  # points of the floor itself: seen, and bare
        self.looks = 0

    # -- building it ------------------------------------------------------------------------------
    def cell_of(self, xy) -> tuple[int, int]:
        ix, iy = np.floor((np.asarray(xy, dtype=float)[:2] + self.half_extent) / CELL).astype(int)
        return int(ix), int(iy)

    def centre_of(self, ix: int, iy: int) -> tuple[float, float]:
        return (ix + 0.5) * CELL - self.half_extent, (iy + 0.5) * CELL - self.half_extent

    def add_points(self, points: np.ndarray) -> int:
        """Fold depth points (N×3, odometry frame, m) into the grid; how many stood in the base's way."""
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        heights = points[:, 2]
        standing = (heights > OBSTACLE_HEIGHTS[0]) & (heights < OBSTACLE_HEIGHTS[1])
        counted = {}
        for name, grid, chosen in (("standing", self.hits, standing),
                                   ("floor", self.floor, np.abs(heights) <= OBSTACLE_HEIGHTS[0])):
            cells = np.floor((points[chosen, :2] + self.half_extent) / CELL).astype(int)
            inside = np.all((cells >= 0) & (cells < grid.shape[0]), axis=1)
            np.add.at(grid, (cells[inside, 0], cells[inside, 1]), 1)
            counted[name] = int(inside.sum())
        self.looks += 1
        return counted["standing"]

    def occupied_centres(self) -> np.ndarray:
        """The occupied cells' centres (N×2, m): what a recording draws of the map."""
        cells = np.argwhere(self.occupied)
        return (cells + 0.5) * CELL - self.half_extent

    @property
    def occupied(self) -> np.ndarray:
        return self.hits >= HITS_TO_OCCUPY

    def blocked(self, half_extents: tuple[float, float], yaw: float) -> np.ndarray:
        """The cells where a rectangle of ``half_extents`` (m: along and across its heading), turned ``yaw``
        (rad), centred there, would overlap something mapped: the occupied cells grown by the footprint."""
        reach = float(np.hypot(*half_extents))
        r = int(np.ceil(reach / CELL))
        offsets = np.arange(-r, r + 1) * CELL
        dx, dy = np.meshgrid(offsets, offsets, indexing="ij")
        c, s = np.cos(yaw), np.sin(yaw)
        along, across = c * dx + s * dy, -s * dx + c * dy
        shape = (np.abs(along) <= half_extents[0] + CELL / 2) & (np.abs(across) <= half_extents[1] + CELL / 2)
        return ndimage.binary_dilation(self.occupied, structure=shape)

    def open_floor(self, half_extents: tuple[float, float], yaw: float, away_from=None,
                   least_move: float = 0.0) -> tuple[float, float] | None:
        """The middle of the bare floor seen: the seen floor cell farthest from everything mapped (where a footprint
        of ``half_extents`` turned ``yaw`` fits), at least ``least_move`` m from ``away_from``; None when none is
        (the place to look from when looking round where it stands found nothing)."""
        seen = (self.floor >= HITS_TO_OCCUPY) & ~self.blocked(half_extents, yaw)
        if away_from is not None and least_move > 0:
            ix, iy = np.indices(seen.shape)
            x, y = (ix + 0.5) * CELL - self.half_extent, (iy + 0.5) * CELL - self.half_extent
            seen &= np.hypot(x - away_from[0], y - away_from[1]) >= least_move
        if not seen.any():
            return None
        occupied = self.occupied
        clearance = (ndimage.distance_transform_edt(~occupied) if occupied.any()
                     else np.zeros(occupied.shape))
        best = np.unravel_index(int(np.argmax(np.where(seen, clearance, -1.0))), seen.shape)
        return self.centre_of(int(best[0]), int(best[1]))

    def turn_clear(self, xy, half_extents: tuple[float, float]) -> bool:
        """Whether the footprint may turn on the spot at ``xy``: nothing mapped within the circle its corners
        sweep."""
        radius = float(np.hypot(*half_extents))
        ix, iy = self.cell_of(xy)
        r = int(np.ceil(radius / CELL))
        n = self.hits.shape[0]
        window = self.occupied[max(0, ix - r): ix + r + 1, max(0, iy - r): iy + r + 1]
        cells = np.argwhere(window) + np.array([max(0, ix - r), max(0, iy - r)])
        if not len(cells) or not (0 <= ix < n and 0 <= iy < n):
            return True
        return bool(np.min(np.hypot(cells[:, 0] - ix, cells[:, 1] - iy)) * CELL > radius)

    def footprint_clear(self, pose, half_extents: tuple[float, float]) -> bool:
        """Whether the footprint at ``pose`` (x, y, yaw) overlaps nothing mapped (off the grid: unknown, clear)."""
        ix, iy = self.cell_of(pose[:2])
        n = self.hits.shape[0]
        return not (0 <= ix < n and 0 <= iy < n) or not bool(self.blocked(half_extents, float(pose[2]))[ix, iy])

    def path(self, start, goal, half_extents: tuple[float, float]) -> Path | None:
        """The shortest way from ``start`` to ``goal`` (x, y, yaw: the heading held along the way) on which a
        rectangular footprint of ``half_extents`` (m) overlaps nothing mapped, or None.

        The start may overlap something (the robot stands where it stands): the way out of it may not."""
        k = PLAN_CELL
        fine_free: np.ndarray = ~self.blocked(half_extents, float(goal[2]))
        n = fine_free.shape[0] // k
        free = np.asarray(fine_free[: n * k, : n * k].reshape(n, k, n, k).all(axis=(1, 3)), dtype=bool)
        s = tuple(v // k for v in self.cell_of(start))
        g = tuple(v // k for v in self.cell_of(goal))
        if not all(0 <= v < n for v in (*s, *g)) or not free[g]:
            return None
        free[s] = True
        index = np.arange(n * n).reshape(n, n)
        rows, cols, weights = [], [], []
        for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
            a = free[max(0, -dx): n - max(0, dx), max(0, -dy): n - max(0, dy)]
            b = free[max(0, dx): n - max(0, -dx) or None, max(0, dy): n - max(0, -dy) or None]
            both = a & b
            ia = index[max(0, -dx): n - max(0, dx), max(0, -dy): n - max(0, dy)][both]
            ib = index[max(0, dx): n - max(0, -dx) or None, max(0, dy): n - max(0, -dy) or None][both]
            rows += [ia, ib]
            cols += [ib, ia]
            weights += [np.full(2 * ia.size, np.hypot(dx, dy) * k * CELL)]
        graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(n * n, n * n)).tocsr()
        distances, previous = dijkstra(graph, indices=int(index[s]), return_predecessors=True)
        target = int(index[g])
        if not np.isfinite(distances[target]):
            return None
        chain = [target]
        while chain[-1] != index[s]:
            chain.append(int(previous[chain[-1]]))
        cells = [divmod(c, n) for c in reversed(chain)]
        points = [np.array(start[:2], dtype=float)]
        points += [np.array(self.centre_of(ix * k + k // 2, iy * k + k // 2)) - CELL / 2 for ix, iy in cells[1:-1]]
        points.append(np.array(goal[:2], dtype=float))
        waypoints = self._shortcut(points, free, k, n)
        length = float(sum(np.linalg.norm(b - a) for a, b in itertools.pairwise(waypoints)))
        return Path(tuple((float(w[0]), float(w[1])) for w in waypoints), length)

    def _shortcut(self, points: list[np.ndarray], free: np.ndarray, k: int, n: int) -> list[np.ndarray]:
        """The path's corners only: from each kept point, the farthest later point in a clear straight line."""
        def clear_line(a: np.ndarray, b: np.ndarray) -> bool:
            steps = max(2, int(np.linalg.norm(b - a) / (CELL * k / 2)) + 1)
            for t in np.linspace(0.0, 1.0, steps)[1:-1]:
                ix, iy = (v // k for v in self.cell_of(a + t * (b - a)))
                if not (0 <= ix < n and 0 <= iy < n) or not free[ix, iy]:
                    return False
            return True

        kept, i = [points[0]], 0
        while i < len(points) - 1:
            j = len(points) - 1
            while j > i + 1 and not clear_line(points[i], points[j]):
                j -= 1
            kept.append(points[j])
            i = j
        return kept
