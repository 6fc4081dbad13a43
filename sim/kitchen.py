"""A kitchen: several fixtures against the walls of one room, clutter, and a robot that starts anywhere in it.

Use ``build_kitchen`` with a ``KitchenScene`` (``handlebt.sim.scene_config``); ``SimWorld`` does. Each fixture is
one of the single-fixture scenes (``handlebt.sim.scenes``), its fields drawn as that preset draws them, built in its
own frame and placed against a wall, facing into the room. Its articulations are named ``FIXTURE/NAME``
(``fridge/door``, ``counter/drawer0``) for the referee; the robot is told none of it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from handlebt.sim.bullet import p
from handlebt.sim.doors import KNOB_CABINET_TOP
from handlebt.sim.mechanisms import Mechanism
from handlebt.sim.placement import Pose2D, placed
from handlebt.sim.scene_config import (
    CARCASS_DEPTH,
    DEFAULT_FACING,
    FIXTURE_PLACEMENT,
    CabinetScene,
    DrawerScene,
    KitchenScene,
    KnobCabinetScene,
    UrdfScene,
    scene_from_dict,
)
from handlebt.sim.scenes import DRAWER_FACE_HEIGHT, Articulation, Decoy, Scene, build_scene
from handlebt.sim.urdf_cache import cached_urdf
from handlebt.sim.urdf_parts import PANEL, box, inertial, rgba

WALL_THICKNESS, WALL_HEIGHT = 0.10, 2.2  # m
# Room to open a door in: a pulled door's hinge carries the hand round it, and the base follows the hand back and
# out to that side, some 0.8 m past the hinge (measured on the validation kitchens: closer to a wall, the base
# met it mid-pull). A kitchen where a door opens against a wall is outside the envelope.
CORNER_CLEARANCE = 1.10  # m kept between a back-wall fixture and a side wall, and a side fixture and the back wall
NEAR_CLEARANCE = 0.90  # m between a side fixture and the near wall
START_CLEARANCE = 0.55  # m between the robot's start (its base's centre) and any fixture's front or wall
FRONT_KEPT_CLEAR = 1.60  # m in front of each fixture, and ...
BESIDE_KEPT_CLEAR = 0.50  # m beside it, that clutter never stands in: where the robot stands, and backs, to open it
CLUTTER_FROM_START = 0.85  # m between floor clutter and the robot's start


@dataclass(frozen=True)
class PlacedFixture:
    """One fixture of a room: its name, its scene config, where its own frame stands, and its footprint."""

    name: str
    config: object
    pose: Pose2D
    width: float  # m along its front
    depth: float  # m from its front back to the wall

    def front_zone(self, ahead: float, beside: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
        """The rectangle ``ahead`` m deep in front of it (``beside`` m wider each side): its corners' min and max in
        the world (the fixtures stand square to the room's walls)."""
        corners = [placed(self.pose, (x, y, 0.0))[:2] for x in (-ahead, 0.0)
                   for y in (-self.width / 2 - beside, self.width / 2 + beside)]
        return np.min(corners, axis=0), np.max(corners, axis=0)

    def footprint(self) -> tuple[np.ndarray, np.ndarray]:
        corners = [placed(self.pose, (x, y, 0.0))[:2] for x in (0.0, self.depth)
                   for y in (-self.width / 2, self.width / 2)]
        return np.min(corners, axis=0), np.max(corners, axis=0)


def _size(kind: str, cfg) -> tuple[float, float]:
    """A fixture's width along its front and its depth back from its front (m), as its scene builds it."""
    if isinstance(cfg, UrdfScene):
        return cfg.width, cfg.depth  # as its file's author states them
    depth = PANEL + CARCASS_DEPTH[kind]
    if kind in ("cabinet", "drawer"):
        return 0.60, depth
    if kind in ("knob_cabinet", "fridge"):
        return cfg.door_width + 0.02, depth
    return cfg.door_width + 0.08, depth  # a lever door's cupboard


def _fixture_config(kind: str, seed: int, index: int, fields: dict | None = None, drawers: dict | None = None):
    """A fixture's config, drawn as its preset draws it alone (``fields`` as written), its own frame's origin at
    its front."""
    cfg = scene_from_dict({"preset": kind, **(fields or {})}, seed * 16 + index + 1)
    overrides: dict[str, object] = {"distance": 0.0, "start_dx": 0.0, "start_dy": 0.0, "start_yaw": 0.0}
    if kind == "lever_door":
        overrides["swing"] = "pull"  # a cupboard's; a door through a wall needs a doorway in the room's wall
    if kind == "cabinet" and drawers is not None:  # the kitchen's counter: its own declared drawers
        overrides.update(drawers)
    return replace(cfg, **overrides)


def _composed(cfg: KitchenScene, seed: int) -> tuple[list[PlacedFixture], Pose2D]:
    """A room of the user's fixtures (``fixtures:``, validated), and a free spot for the robot to start on."""
    fixtures = []
    for index, entry in enumerate(cfg.fixtures or ()):
        kind = entry["kind"]
        fields = {k: v for k, v in entry.items() if k not in FIXTURE_PLACEMENT}
        config = _fixture_config(kind, seed, index, fields)
        width, depth = _size(kind, config)
        facing = float(np.radians(entry.get("facing", DEFAULT_FACING)))
        x, y = (float(v) for v in entry["at"])
        fixtures.append(PlacedFixture(entry.get("name") or f"{kind}{index}", config, (x, y, facing + np.pi), width,
                                      depth))
    half_w, half_d = cfg.room_width / 2 - START_CLEARANCE, cfg.room_depth / 2 - START_CLEARANCE
    yaw = float(np.radians(cfg.start_yaw))
    zones = [f.front_zone(START_CLEARANCE, 0.0) for f in fixtures] + [f.footprint() for f in fixtures]

    def free(xy: np.ndarray) -> bool:
        return all(np.linalg.norm(np.clip(xy, lo, hi) - xy) >= START_CLEARANCE for lo, hi in zones)

    rng = np.random.default_rng([seed, 6011])
    candidate = np.array([cfg.start_x * half_w, cfg.start_y * half_d])
    for _ in range(500):
        if free(candidate):
            return fixtures, (float(candidate[0]), float(candidate[1]), yaw)
        candidate = rng.uniform((-half_w, -half_d), (half_w, half_d))
    return fixtures, (0.0, 0.0, yaw)  # a room too full to start in anywhere free: its middle


def layout(cfg: KitchenScene, seed: int) -> tuple[list[PlacedFixture], Pose2D]:
    """Where each fixture stands and where the robot starts (the room centred on the origin, its back wall at
    +y, its right wall at +x): the user's own fixtures, or the layout the config's fields draw."""
    if cfg.fixtures is not None:
        return _composed(cfg, seed)
    half_w, half_d = cfg.room_width / 2, cfg.room_depth / 2
    kinds = {"counter": "cabinet", "cupboard": "knob_cabinet", "fridge": "fridge", "pantry": "lever_door"}
    drawers = {"drawers": cfg.counter_drawers, "handle_height": cfg.drawer_height,
               "drawer_spacing": cfg.drawer_spacing}
    configs = {name: _fixture_config(kind, seed, i, drawers=drawers) for i, (name, kind) in enumerate(kinds.items())}
    sizes = {name: _size(kinds[name], configs[name]) for name in kinds}
    fixtures = []
    # the counter and the cupboard side by side against the back wall (local +x into the wall: yaw 90 deg), their
    # fronts in one line (a shallower carcass stands off the wall), as a kitchen's run of units stands
    group = sizes["counter"][0] + sizes["cupboard"][0]
    front_depth = max(sizes["counter"][1], sizes["cupboard"][1])
    front = half_d - front_depth
    slack = max(0.0, half_w - CORNER_CLEARANCE - group / 2)
    centre = cfg.counter_offset * slack
    order = ["counter", "cupboard"] if cfg.cupboard_side == "right" else ["cupboard", "counter"]
    x = centre - group / 2
    for name in order:
        width, depth = sizes[name]
        x += width / 2
        fixtures.append(PlacedFixture(name, configs[name], (x, front, np.pi / 2), width, depth))
        x += width / 2
    for name, wall, offset in (("fridge", cfg.fridge_wall, cfg.fridge_offset),
                               ("pantry", "left" if cfg.fridge_wall == "right" else "right", cfg.door_offset)):
        width, depth = sizes[name]
        # clear of the counter's front too: the base pulling a side door open toward the back meets the counter
        lo, hi = -half_d + NEAR_CLEARANCE + width / 2, half_d - front_depth - CORNER_CLEARANCE - width / 2
        y = (lo + hi) / 2 + offset * max(0.0, hi - lo) / 2
        pose = (half_w - depth, y, 0.0) if wall == "right" else (-half_w + depth, y, np.pi)
        fixtures.append(PlacedFixture(name, configs[name], pose, width, depth))
    side_depth = max(sizes["fridge"][1], sizes["pantry"][1])
    x_free = half_w - side_depth - START_CLEARANCE
    y_lo, y_hi = -half_d + START_CLEARANCE, half_d - sizes["counter"][1] - START_CLEARANCE
    start = (float(cfg.start_x * x_free), (y_lo + y_hi) / 2 + cfg.start_y * (y_hi - y_lo) / 2,
             float(np.radians(cfg.start_yaw)))
    return fixtures, start


def _room_urdf(cfg: KitchenScene, fixtures: list[PlacedFixture], start: Pose2D, seed: int) -> str:
    """The walls, and the clutter on the floor and on the counter's top, as one fixed body."""
    half_w, half_d, t = cfg.room_width / 2, cfg.room_depth / 2, WALL_THICKNESS
    shapes = [
        box((0, half_d + t / 2, WALL_HEIGHT / 2), (cfg.room_width + 2 * t, t, WALL_HEIGHT), "wall"),
        box((0, -half_d - t / 2, WALL_HEIGHT / 2), (cfg.room_width + 2 * t, t, WALL_HEIGHT), "wall"),
        box((half_w + t / 2, 0, WALL_HEIGHT / 2), (t, cfg.room_depth, WALL_HEIGHT), "wall"),
        box((-half_w - t / 2, 0, WALL_HEIGHT / 2), (t, cfg.room_depth, WALL_HEIGHT), "wall"),
    ]
    rng = np.random.default_rng([seed, 6007])
    swing = [getattr(f.config, "door_width", 0.0) for f in fixtures]  # a door's base goes out as far beside it
    kept_clear = [f.front_zone(FRONT_KEPT_CLEAR + s, BESIDE_KEPT_CLEAR + s)
                  for f, s in zip(fixtures, swing, strict=True)]
    kept_clear += [f.footprint() for f in fixtures]
    placed_boxes: list[tuple[np.ndarray, np.ndarray]] = []
    tries = 0
    while len(placed_boxes) < cfg.floor_clutter and tries < 200:
        tries += 1
        size = rng.uniform((0.20, 0.20, 0.15), (0.40, 0.40, 0.60))
        centre = rng.uniform((-half_w + size[0] / 2, -half_d + size[1] / 2), (half_w - size[0] / 2,
                                                                              half_d - size[1] / 2))
        lo, hi = centre - size[:2] / 2, centre + size[:2] / 2
        if any(np.all(hi > zlo) and np.all(lo < zhi) for zlo, zhi in kept_clear + placed_boxes):
            continue
        if np.linalg.norm(np.clip(start[:2], lo, hi) - start[:2]) < CLUTTER_FROM_START:
            continue
        placed_boxes.append((lo - 0.05, hi + 0.05))
        shapes.append(box((centre[0], centre[1], size[2] / 2), size, f"clutter{len(placed_boxes) % 3}"))
    tops = [(f, height) for f in fixtures if (height := _top(f.config)) is not None]
    for _ in range(cfg.counter_clutter if tops else 0):
        top, height = tops[int(rng.integers(len(tops)))]
        size = rng.uniform((0.06, 0.06, 0.08), (0.14, 0.14, 0.30))
        along = rng.uniform(-top.width / 2 + size[1], top.width / 2 - size[1])
        into = rng.uniform(0.10, top.depth - 0.10)
        centre = placed(top.pose, (into, along, height + size[2] / 2))
        shapes.append(box(centre, size, f"clutter{int(rng.integers(3))}"))
    colours = ((0.25, 0.45, 0.70), (0.70, 0.30, 0.25), (0.35, 0.55, 0.30))
    materials = (f'<material name="wall"><color rgba="{rgba(cfg.wall_color)}"/></material>'
                 + "".join(f'<material name="clutter{i}"><color rgba="{rgba(c)}"/></material>'
                           for i, c in enumerate(colours)))
    return (f'<?xml version="1.0"?><robot name="room">{materials}<link name="room">{inertial(0)}'
            + "".join(shapes) + "</link></robot>")


def _top(cfg) -> float | None:
    """The height of a counter-high fixture's top, where clutter stands (as ``handlebt.sim.scenes`` and
    ``handlebt.sim.doors`` build them); None for the tall ones."""
    if isinstance(cfg, CabinetScene):  # a drawer cabinet: its top above its top handle
        return cfg.handle_height + (cfg.drawers - 1) / 2 * cfg.drawer_spacing + DRAWER_FACE_HEIGHT / 2 + 0.04
    if isinstance(cfg, DrawerScene):
        return cfg.handle_height + DRAWER_FACE_HEIGHT / 2 + 0.04
    if isinstance(cfg, KnobCabinetScene):
        return KNOB_CABINET_TOP
    return None


def build_kitchen(cfg: KitchenScene, client: int, seed: int) -> tuple[Scene, Pose2D]:
    """Load the room and its fixtures into ``client``: the scene, and where the robot starts (world frame)."""
    fixtures, start = layout(cfg, seed)
    room = p.loadURDF(cached_urdf(_room_urdf(cfg, fixtures, start, seed), "kitchen"), useFixedBase=True,
                      physicsClientId=client)
    articulations: list[Articulation] = []
    decoys: list[Decoy] = []
    others: list[int] = []
    mechanisms: list[Mechanism] = []
    drawn = [("room", room)]
    for fixture in fixtures:
        scene = build_scene(fixture.config, client, fixture.pose)
        for art in scene.articulations:
            art.name = f"{fixture.name}/{art.name}"
            articulations.append(art)
        decoys += scene.decoys
        others += [scene.body, *scene.fixtures]
        mechanisms += scene.mechanisms
        drawn.append((fixture.name, scene.body))
    return Scene(room, articulations, cfg.preset, decoys, tuple(others), tuple(mechanisms), tuple(drawn)), start
