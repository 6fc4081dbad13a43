"""Scene parameters: every scene is built from one of these dataclasses.

Use ``scene_from_dict`` to turn a tree's ``scene:`` block into a config. Each field is declared
once, here: its metadata gives its description (``doc``), unit, allowed range (``min``, ``max``) and
the range a seed randomises it in (``rand``), the keys the executive reads into its declared
parameters (``handlebt.executive.core.params.params_of``) to validate, list and describe scene blocks. Values
written in the block are kept as written, the others are drawn from their randomisation range when
``randomize`` is true. Importing this module does not import PyBullet.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np


def _f(default: Any, doc: str, *, unit: str = "", lo: float | None = None, hi: float | None = None,
       rand: tuple[float, float] | None = None, pick: tuple[str, ...] | None = None,
       choices: tuple[str, ...] | None = None, kind: str | None = None) -> Any:
    """A scene parameter. ``rand`` is the range a seed draws a number from (a draw past the allowed ``lo`` or
    ``hi`` is that bound: a range reaching below 0 puts that share of scenes at 0, "none"); ``pick`` the choices
    a seed picks among (also the only values allowed); ``choices`` the values allowed, none drawn by a seed;
    ``kind`` the declared type where the annotation does not say it (``any``)."""
    metadata = {"doc": doc, "unit": unit, "min": lo, "max": hi, "rand": rand, "choices": pick or choices, "pick": pick}
    if kind is not None:
        metadata["type"] = kind
    return field(default=default, metadata=metadata)


# Parameters several scenes declare alike, written once here. Each call makes a fresh field (a field belongs
# to one dataclass); each scene still lists them among its own fields, in its own order, which fixes the
# order of every seed's draws.

def _randomize() -> Any:
    return _f(True, "Draw the parameters not written here from their ranges, by seed.")


def _distance(front: str) -> Any:
    return _f(0.72, f"Distance from the robot base to {front} at the start.", unit="m", lo=0.5, hi=1.5,
              rand=(0.6, 1.2))


def _travel(drawer: str) -> Any:
    return _f(0.35, f"How far {drawer} slides out.", unit="m", lo=0.1, hi=0.6)


def _drawer_friction(drawer: str) -> Any:
    return _f(6.0, f"Force resisting {drawer}'s motion (runners from ball-bearing slides to worn wooden ones).",
              unit="N", lo=0.0, hi=100.0, rand=(3.0, 15.0))


def _soft_close(drawer: str) -> Any:
    return _f(8.0, f"Force with which {drawer}'s soft-close pulls it shut over its last centimetres (0: none; a "
                   "seed draws about a third without one).", unit="N", lo=0.0, hi=40.0, rand=(-6.0, 14.0))


def _soft_close_range() -> Any:
    return _f(0.04, "Over how much of its last travel the soft-close pulls it in.", unit="m", lo=0.0, hi=0.1,
              rand=(0.02, 0.05))


def _door_mass(default: float, rand: tuple[float, float]) -> Any:
    return _f(default, "Mass of the door.", unit="kg", lo=0.5, hi=40.0, rand=rand)


def _door_damping(rand: tuple[float, float]) -> Any:
    return _f(0.5, "Viscous damping of the door's hinge (its seals, a damped hinge).", unit="N·m·s/rad", lo=0.0,
              hi=20.0, rand=rand)


def _closer(top: float) -> Any:
    return _f(0.0, "Torque of a self-closing hinge's spring, drawing the door shut wherever it is (0: none; a "
                   "seed draws about half the doors without one).", unit="N·m", lo=0.0, hi=10.0, rand=(-top, top))


def _door_friction(default: float = 1.0, hi: float = 30.0, rand: tuple[float, float] = (0.6, 1.4)) -> Any:
    return _f(default, "Torque resisting the door's motion.", unit="N·m", lo=0.0, hi=hi, rand=rand)


def _hinge_side() -> Any:
    return _f("left", "Which side of the door (as the robot faces it) its hinge is on; the robot is never told.",
              pick=("left", "right"))


def _decoys() -> Any:
    return _f(0, "Visual-only round knobs and levers on the carcass (perception's other classes).", lo=0, hi=4)


def _handle_friction(handle: str) -> Any:
    return _f(1.0, f"Lateral friction coefficient of {handle}.", lo=0.05, hi=2.0, rand=(0.8, 1.0))


def _colour(default: tuple[float, float, float], of: str) -> Any:
    return _f(default, f"RGB colour of {of}.", lo=0.0, hi=1.0)


REACH_HEIGHTS = (0.80, 1.20)
"""m: the handle heights the robot's hand reaches level and moves in straight from its pre-grasp, from the standing
distances ``approach`` tries (measured: its IK finds standing poses from 0.80 to 1.35 m, the straight move in
stalls above ~1.25 m): the envelope seeds draw handle heights in. Lower drawers and higher wall cabinets lie
outside it; an episode there fails as ``unreachable`` (tests/test_realistic_world.py)."""


@dataclass
class RobotStart:
    """Where the robot's base starts, relative to its nominal pose in front of the handle."""

    start_dx: float = _f(0.0, "Offset of the base along the approach axis (the scene's `distance` draws how far "
                              "away it starts).", unit="m", lo=-0.3, hi=0.3)
    start_dy: float = _f(0.0, "Sideways offset of the base.", unit="m", lo=-0.3, hi=0.3, rand=(-0.25, 0.25))
    start_yaw: float = _f(0.0, "Yaw offset of the base.", unit="deg", lo=-45.0, hi=45.0, rand=(-30.0, 30.0))


@dataclass
class HandleParams:
    """A fixed bar handle on two standoffs."""

    bar_length: float = _f(0.14, "Length of the bar (kitchens' run from 8 to 45 cm).", unit="m", lo=0.06, hi=0.50,
                           rand=(0.08, 0.45))
    bar_radius: float = _f(0.010, "Radius of the bar (8-16 mm thick).", unit="m", lo=0.004, hi=0.02,
                           rand=(0.004, 0.008))
    standoff: float = _f(0.030, "Clearance between the panel and the bar's near surface (with the bar, it stands "
                                "25-50 mm proud).", unit="m", lo=0.015, hi=0.08, rand=(0.017, 0.034))
    handle_friction: float = _handle_friction("the handle")


@dataclass
class DrawerScene(RobotStart, HandleParams):
    """A cabinet with one drawer on a prismatic joint and a horizontal bar handle."""

    preset: str = "drawer"
    randomize: bool = _randomize()
    distance: float = _distance("the drawer front")
    handle_height: float = _f(0.92, "Height of the handle's centre (a seed draws within the robot's reach, "
                                    "REACH_HEIGHTS; lower or higher ones it cannot reach).", unit="m", lo=0.20,
                              hi=1.80, rand=REACH_HEIGHTS)
    travel: float = _travel("the drawer")
    joint_friction: float = _drawer_friction("the drawer")
    soft_close: float = _soft_close("the drawer")
    soft_close_range: float = _soft_close_range()
    decoys: int = _decoys()
    panel_color: tuple[float, float, float] = _colour((0.76, 0.66, 0.52), "the cabinet")
    handle_color: tuple[float, float, float] = _colour((0.55, 0.57, 0.60), "the handle")


@dataclass
class FridgeScene(RobotStart, HandleParams):
    """A tall body whose door swings on a hinge, with a vertical bar handle near the free edge."""

    preset: str = "fridge"
    randomize: bool = _randomize()
    distance: float = _distance("the door's front")
    handle_height: float = _f(0.95, "Height of the handle's centre, anywhere along the door's free edge within "
                                    "the robot's reach (REACH_HEIGHTS).", unit="m", lo=0.20, hi=1.60,
                              rand=(0.85, REACH_HEIGHTS[1]))
    door_width: float = _f(0.55, "Width of the door (hinge to free edge).", unit="m", lo=0.3, hi=0.9,
                           rand=(0.35, 0.90))
    hinge_side: str = _hinge_side()
    handle_inset: float = _f(0.06, "Distance from the door's free edge to the handle.", unit="m",
                             lo=0.03, hi=0.2, rand=(0.04, 0.10))
    joint_friction: float = _door_friction()
    gasket_force: float = _f(25.0, "Force at the handle at which the door's magnetic gasket lets go (it holds the "
                                   "shut door; a pull must break it away before the door moves).", unit="N",
                             lo=0.0, hi=80.0, rand=(15.0, 40.0))
    closing_torque: float = _f(2.0, "Torque with which the gasket and the hinge's cam draw the door shut over its "
                                    "last `closing_angle`.", unit="N·m", lo=0.0, hi=10.0, rand=(1.0, 3.0))
    closing_angle: float = _f(8.0, "Over how many of its last degrees the door is drawn shut.", unit="deg", lo=0.0,
                              hi=30.0)
    door_mass: float = _door_mass(6.0, (4.0, 10.0))
    door_damping: float = _door_damping((0.3, 1.5))
    panel_color: tuple[float, float, float] = _colour((0.92, 0.92, 0.94), "the fridge")
    handle_color: tuple[float, float, float] = _colour((0.35, 0.36, 0.40), "the handle")
    bar_length: float = _f(0.24, "Length of the bar.", unit="m", lo=0.06, hi=0.50, rand=(0.12, 0.45))


@dataclass
class CabinetScene(RobotStart, HandleParams):
    """A cabinet of two or three drawers, several handles in view (for handle selection)."""

    preset: str = "cabinet"
    randomize: bool = _randomize()
    distance: float = _distance("the drawer fronts")
    drawers: int = _f(3, "Number of drawers, stacked.", lo=2, hi=3)
    handle_height: float = _f(0.97, "Height of the middle drawer's handle (the arm reaches handles from "
                                    "about 0.78 m up).", unit="m", lo=0.80, hi=1.05)
    drawer_spacing: float = _f(0.17, "Vertical distance between the drawers' handles.", unit="m",
                               lo=0.17, hi=0.25)
    travel: float = _travel("each drawer")
    joint_friction: float = _drawer_friction("each drawer")
    soft_close: float = _soft_close("each drawer")
    soft_close_range: float = _soft_close_range()
    decoys: int = _decoys()
    panel_color: tuple[float, float, float] = _colour((0.60, 0.45, 0.35), "the cabinet")
    handle_color: tuple[float, float, float] = _colour((0.80, 0.80, 0.82), "the handles")


@dataclass
class KnobCabinetScene(RobotStart):
    """A wall cabinet whose door swings on a hinge, opened by a round knob on a short stem near its free edge."""

    preset: str = "knob_cabinet"
    randomize: bool = _randomize()
    distance: float = _distance("the door's front")
    knob_height: float = _f(0.90, "Height of the knob's centre (on the wall cabinet's door, 0.45-1.05 m).", unit="m",
                            lo=0.50, hi=1.0, rand=(0.80, 0.98))
    knob_radius: float = _f(0.020, "Radius of the knob.", unit="m", lo=0.012, hi=0.03, rand=(0.017, 0.023))
    stem: float = _f(0.030, "Length of the knob's stem, from the door to the knob.", unit="m", lo=0.015, hi=0.06,
                     rand=(0.025, 0.035))
    door_width: float = _f(0.40, "Width of the door (hinge to free edge).", unit="m", lo=0.25, hi=0.6,
                           rand=(0.35, 0.55))
    hinge_side: str = _hinge_side()
    knob_inset: float = _f(0.05, "Distance from the door's free edge to the knob's centre.", unit="m",
                           lo=0.03, hi=0.15)
    joint_friction: float = _door_friction(0.5, hi=10.0, rand=(0.3, 0.7))
    catch_force: float = _f(5.0, "Force at the knob at which the door's magnetic catch lets go.", unit="N", lo=0.0,
                            hi=40.0, rand=(2.0, 10.0))
    door_mass: float = _door_mass(2.0, (1.5, 4.0))
    door_damping: float = _door_damping((0.05, 0.4))
    closer_torque: float = _closer(0.6)
    handle_friction: float = _handle_friction("the knob")
    panel_color: tuple[float, float, float] = _colour((0.55, 0.40, 0.30), "the cabinet")
    handle_color: tuple[float, float, float] = _colour((0.80, 0.78, 0.70), "the knob")


@dataclass
class LeverDoorScene(RobotStart):
    """A tall cupboard door on a hinge, held shut by a latch until its lever is pressed down.

    The lever turns on its own joint against a return spring; a bolt on the lever's shaft hooks behind
    a keeper in the frame until the lever is turned ``latch_angle`` down (physics: the bolt's contact with
    the keeper, nothing scripted). The door then swings open toward the robot (``swing: pull``: a cupboard
    door) or away from it (``swing: push``: a door in a wall's doorway, the room beyond).
    """

    preset: str = "lever_door"
    randomize: bool = _randomize()
    distance: float = _distance("the door's front")
    lever_height: float = _f(0.95, "Height of the lever's pivot.", unit="m", lo=0.85, hi=1.30, rand=(0.88, 1.10))
    lever_length: float = _f(0.12, "Length of the lever's grip.", unit="m", lo=0.08, hi=0.16, rand=(0.10, 0.13))
    lever_inset: float = _f(0.06, "Distance from the door's free edge to the lever's pivot.", unit="m", lo=0.04,
                            hi=0.10, rand=(0.05, 0.07))
    latch_angle: float = _f(30.0, "How far the lever must be turned down before the bolt clears the keeper.",
                            unit="deg", lo=15.0, hi=45.0, rand=(25.0, 35.0))
    spring_torque: float = _f(0.8, "Torque of the lever's return spring at rest (preloaded: it holds the lever up "
                                   "until pressed harder).", unit="N·m", lo=0.1, hi=3.0, rand=(0.5, 1.0))
    spring_rate: float = _f(0.8, "How much more the lever's spring pushes back per radian it is turned down.",
                            unit="N·m/rad", lo=0.0, hi=5.0, rand=(0.3, 1.2))
    door_width: float = _f(0.55, "Width of the door (hinge to free edge).", unit="m", lo=0.4, hi=0.9,
                           rand=(0.45, 0.90))
    hinge_side: str = _hinge_side()
    swing: str = _f("pull", "Which way the door opens: pull (toward the robot) or push (away, through a doorway); "
                            "the robot is never told.", choices=("pull", "push"))
    joint_friction: float = _door_friction()
    door_mass: float = _door_mass(4.0, (4.0, 12.0))
    door_damping: float = _door_damping((0.3, 2.0))
    closer_torque: float = _closer(3.0)
    handle_friction: float = _handle_friction("the lever")
    panel_color: tuple[float, float, float] = _colour((0.85, 0.83, 0.78), "the cupboard")
    handle_color: tuple[float, float, float] = _colour((0.30, 0.30, 0.33), "the lever")


@dataclass
class KitchenScene:
    """A room with a counter of drawers and a cupboard, a fridge and a tall cupboard door against its walls, and
    clutter on the counter and the floor; the robot starts anywhere free in it, turned any way, and is told
    nothing of where anything is.

    The counter (a ``cabinet`` of ``counter_drawers`` drawers beside a ``knob_cabinet``, their fronts in line)
    stands against the back wall, the
    fridge against one side wall and the ``lever_door`` cupboard against the other, each where its offset puts it
    along its wall; the near wall is bare. Each fixture's own fields are drawn as its preset's are (from the
    scene's seed), the layout and the start from the fields here, the clutter's boxes from the seed.
    """

    preset: str = "kitchen"
    randomize: bool = _randomize()
    room_width: float = _f(4.2, "Width of the room, wall to wall (side to side, as the back wall runs).", unit="m",
                           lo=3.4, hi=6.0, rand=(3.6, 4.8))
    room_depth: float = _f(3.8, "Depth of the room, from the back wall to the near wall.", unit="m", lo=3.2, hi=6.0,
                           rand=(3.4, 4.4))
    counter_offset: float = _f(0.0, "Where the counter stands along the back wall, as a share of the room it "
                                    "could move in (-1: at its left end, 1: its right).", lo=-1.0, hi=1.0,
                               rand=(-1.0, 1.0))
    cupboard_side: str = _f("right", "Which end of the counter the cupboard stands at.", pick=("left", "right"))
    counter_drawers: int = _f(2, "Drawers in the counter, stacked.", lo=1, hi=3)
    drawer_height: float = _f(1.0, "Height of the middle of the counter's drawer handles (each within the "
                                   "robot's reach, REACH_HEIGHTS).", unit="m", lo=0.80, hi=1.20, rand=(0.95, 1.05))
    drawer_spacing: float = _f(0.24, "Vertical distance between the counter's drawer handles (closer than 0.22 m, "
                                     "the hand on a lower bar meets the open drawer above it).", unit="m", lo=0.17,
                               hi=0.25, rand=(0.22, 0.25))
    fridge_wall: str = _f("right", "Which side wall the fridge stands against (the tall cupboard door stands "
                                   "against the other).", pick=("left", "right"))
    fridge_offset: float = _f(0.0, "Where the fridge stands along its wall (-1: by the near wall, 1: by the back "
                                   "wall).", lo=-1.0, hi=1.0, rand=(-1.0, 1.0))
    door_offset: float = _f(0.0, "Where the tall cupboard door stands along its wall (-1: near, 1: back).",
                            lo=-1.0, hi=1.0, rand=(-1.0, 1.0))
    floor_clutter: int = _f(3, "Boxes standing on the floor (a bin, a crate, a stool), placed by the seed where "
                               "they block no fixture's front.", lo=0, hi=8, rand=(0.0, 5.99))
    counter_clutter: int = _f(2, "Objects on the counter's top.", lo=0, hi=6, rand=(0.0, 4.99))
    start_x: float = _f(0.0, "Where the robot starts across the room's free floor (-1: its left edge, 1: its "
                             "right).", lo=-1.0, hi=1.0, rand=(-1.0, 1.0))
    start_y: float = _f(0.0, "Where the robot starts along the room's free floor (-1: by the near wall, 1: by "
                             "the counter).", lo=-1.0, hi=1.0, rand=(-1.0, 1.0))
    start_yaw: float = _f(90.0, "Which way the robot faces at the start (0: the room's right; 90: the back "
                                "wall).", unit="deg", lo=-180.0, hi=180.0, rand=(-180.0, 180.0))
    wall_color: tuple[float, float, float] = _colour((0.88, 0.86, 0.80), "the walls")
    fixtures: list | None = _f(None, "Your own room's fixtures instead of the drawn layout: a list, each a mapping "
                                     "with `kind` (drawer, cabinet, fridge, knob_cabinet or lever_door), `at` "
                                     "([x, y], m: the middle of its front; the room is centred on the origin, its "
                                     "back wall at +y), `facing` (deg: which "
                                     "way its front faces, 0: +x, 90: +y; default -90, out from the back wall), an "
                                     "optional `name`, and any of its preset's own fields (`handlebt fields "
                                     "scenes`), the rest drawn by the seed as that preset draws them. The robot "
                                     "starts where `start_x` and `start_y` put it on the room's floor, or the "
                                     "nearest free spot the seed finds.", kind="any")


HANDLE_CLASSES = ("horizontal_bar", "vertical_bar", "knob", "lever")


@dataclass
class OwnFurniture(RobotStart):
    """What furniture read from a file of your own shares, whatever its format: how it stands before the robot,
    its joint's friction, its handle's, and its size for a room's layout."""

    randomize: bool = _randomize()
    handle_class: str = _f("horizontal_bar", "What kind of handle it is (the oracle detector's label; the CNN "
                                             "sees for itself).", choices=HANDLE_CLASSES)
    distance: float = _distance("its front")
    joint_friction: float = _f(3.0, "Force (prismatic, N) or torque (revolute, N·m) resisting the joint.",
                               lo=0.0, hi=100.0)
    handle_friction: float = _handle_friction("the handle")
    width: float = _f(0.6, "Its width along its front, for a room's layout (clutter and the robot's start keep "
                           "clear of it).", unit="m", lo=0.1, hi=3.0)
    depth: float = _f(0.6, "How far its body reaches behind its front, for a room's layout.", unit="m", lo=0.05,
                      hi=2.0)


@dataclass
class UrdfScene(OwnFurniture):
    """Furniture of your own, read from a URDF file (either engine): the robot is told nothing of it; the joint
    that opens it and its handle's link are named for the referee alone.

    The file's root frame is the middle of the fixture's front at floor level, its front facing -x (toward the
    robot), z up: the robot stands in front of it as it does before the shipped fixtures, and a kitchen's
    ``fixtures:`` entry (``kind: urdf``) places that frame by ``at`` and ``facing``. Its opening joint is
    prismatic (a drawer, opening toward -x) or revolute (a door); the handle's link is what the fingers must hold
    (its box, for the referee, is its collision shapes' extent in its own frame). The joint's own friction and
    limits are the file's; ``joint_friction`` is added at the joint, as the shipped mechanisms add theirs.
    """

    file: str = field(kw_only=True, metadata={"doc": "The URDF file (relative to the working folder, or "
                                                     "absolute)."})
    joint: str = field(kw_only=True, metadata={"doc": "The name of the joint that opens it (prismatic: a drawer; "
                                                      "revolute: a door; either opening toward its upper limit), "
                                                      "for the referee."})
    handle_link: str = field(kw_only=True, metadata={"doc": "The name of the handle's link (moved by the joint), "
                                                            "for the referee and the oracle detector's label."})
    preset: str = "urdf"


@dataclass
class MjcfScene(OwnFurniture):
    """Furniture of your own, read from a MuJoCo file (MJCF; ``--engine mujoco`` alone): as ``urdf``, its joint
    and its handle's body named for the referee alone.

    The file's bodies are placed with its world frame at the middle of the fixture's front at floor level, its
    front facing -x (toward the robot), z up; MuJoCo reads it with its own parser (its geoms, joints, inertias
    and materials as written). The opening joint is a ``slide`` (a drawer) or a ``hinge`` (a door) with a range
    whose upper end is above 0 (it opens toward it); the handle's body is what the fingers must hold. Its geoms
    touch the robot and not each other, as a shipped fixture's parts do.
    """

    file: str = field(kw_only=True, metadata={"doc": "The MJCF file (relative to the working folder, or "
                                                     "absolute)."})
    joint: str = field(kw_only=True, metadata={"doc": "The name of the joint that opens it (slide: a drawer; "
                                                      "hinge: a door; either opening toward the upper end of its "
                                                      "range), for the referee."})
    handle_body: str = field(kw_only=True, metadata={"doc": "The name of the handle's body (moved by the joint), "
                                                            "for the referee and the oracle detector's label."})
    preset: str = "mjcf"


PRESETS: dict[str, type] = {"drawer": DrawerScene, "fridge": FridgeScene, "cabinet": CabinetScene,
                            "knob_cabinet": KnobCabinetScene, "lever_door": LeverDoorScene,
                            "kitchen": KitchenScene, "urdf": UrdfScene, "mjcf": MjcfScene}
DEFAULT_PRESET = "drawer"
FIXTURE_PRESETS = ("drawer", "fridge", "cabinet", "knob_cabinet", "lever_door")
"""The presets that are one fixture with the robot in front of it (``kitchen`` is a room of them)."""
CARCASS_DEPTH = {"drawer": 0.50, "cabinet": 0.50, "knob_cabinet": 0.35, "fridge": 0.60, "lever_door": 0.60}
"""m: how deep each fixture's body stands behind its front (its doors and drawer fronts, ``PANEL`` thick, before
it): the scenes build it so, and a room must leave it behind each fixture. (A lever door that opens away hangs on
a wall instead.)"""
FIXTURE_KINDS = (*FIXTURE_PRESETS, "urdf")
"""What a kitchen's ``fixtures:`` entry may be: any one-fixture preset, or furniture of your own (``urdf``)."""
FIXTURE_PLACEMENT = ("kind", "name", "at", "facing")
DEFAULT_FACING = -90.0
"""deg: the way a ``fixtures:`` entry's front faces unless written: out from the back wall, into the room."""
"""The keys of a ``fixtures:`` entry that place it (the rest are its preset's own fields)."""
PLACED_AWAY = ("randomize", "distance", "start_dx", "start_dy", "start_yaw")
"""A one-fixture preset's fields that a room's fixture does not take: where the robot starts is the room's."""


def scene_fields(preset: str) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(PRESETS[preset])}


def scene_from_dict(block: dict[str, Any], seed: int) -> Any:
    """The scene config a ``scene:`` block and seed describe (the block is assumed validated)."""
    preset = block.get("preset", DEFAULT_PRESET)
    if preset not in PRESETS:
        raise ValueError(f"unknown scene preset {preset!r}; expected one of {', '.join(PRESETS)}")
    cls = PRESETS[preset]
    values = dict(block)
    values["preset"] = preset
    fields = scene_fields(preset)
    unknown = set(values) - set(fields)
    if unknown:
        raise ValueError(f"unknown scene parameters: {', '.join(sorted(unknown))}")
    randomize = values.get("randomize", fields["randomize"].default)
    if randomize:
        rng = np.random.default_rng([seed, 7919])
        for name, spec in fields.items():
            rand = spec.metadata.get("rand") if spec.metadata else None
            draw = float(rng.uniform(*rand)) if rand else None  # always draw: same stream for every block
            if draw is not None and name not in values:
                lo, hi = spec.metadata.get("min"), spec.metadata.get("max")
                values[name] = min(max(draw, lo if lo is not None else draw), hi if hi is not None else draw)
                if isinstance(spec.default, int) and not isinstance(spec.default, bool):
                    values[name] = int(values[name])  # a count: its range's whole numbers alike
        for name, spec in fields.items():  # then the choices (after every number, so those draws stay put)
            pick = spec.metadata.get("pick") if spec.metadata else None
            choice = pick[int(rng.integers(len(pick)))] if pick else None
            if choice is not None and name not in values:
                values[name] = choice
    for name, value in values.items():
        if isinstance(fields[name].default, tuple):
            values[name] = tuple(float(v) for v in value)
    return cls(**values)
