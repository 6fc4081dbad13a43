"""The PyBullet simulation as the programs use it: worlds for episodes, and the scenes' declared parameters.

Use ``simulated_world`` as the runner's world factory, ``validate_scene`` as the tree
loader's scene validator, and ``scene_params`` where the scenes' parameters are listed or put in
the schema. The parameters are declared once, beside the scenes (``sim/scene_config.py``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

from handlebt.executive.core.diagnostics import Diagnostic, InputError, suggestion
from handlebt.executive.core.params import Param, check_block, params_of
from handlebt.executive.core.world import World
from handlebt.executive.core.yaml_source import YNode, load_yaml_file, load_yaml_text
from handlebt.sim.scene_config import (
    CARCASS_DEPTH,
    DEFAULT_FACING,
    DEFAULT_PRESET,
    FIXTURE_KINDS,
    FIXTURE_PLACEMENT,
    PLACED_AWAY,
    PRESETS,
)
from handlebt.sim.urdf_parts import PANEL

ENGINES = ("pybullet", "mujoco")
"""The physics engines a simulated world runs on; PyBullet unless told (``--engine``, ``engine=``)."""
DEFAULT_ENGINE = "pybullet"


def check_engine(engine: object) -> str:
    """``engine`` when it names an engine this installation can run; InputError (at ``engine``) saying what
    was expected, or what to install, when not."""
    if engine not in ENGINES:
        raise InputError.at("engine", f"unknown engine {engine!r}{suggestion(str(engine), ENGINES)}; expected one of "
                                      f"{', '.join(ENGINES)}", line=0)
    if engine == "mujoco":
        try:
            import handlebt.sim.mujoco_world  # noqa: F401  (it picks MuJoCo's headless OpenGL, then imports it)
        except ImportError:
            raise InputError.at("engine", "the mujoco engine needs MuJoCo's Python package: pip install "
                                          "'handlebt[mujoco]'", line=0) from None
    return str(engine)


def simulated_world(scene: dict, seed: int, gui: bool = False, engine: str = DEFAULT_ENGINE) -> World:
    """Build the world a tree's (validated) ``scene:`` block describes, for one episode, on ``engine``."""
    if engine == "mujoco":
        from handlebt.sim.mujoco_world import build_mujoco_world

        return build_mujoco_world(scene, seed, gui=gui)
    from handlebt.sim.world import build_world

    return build_world(scene, seed, gui=gui)


def engine_world(engine: str = DEFAULT_ENGINE) -> Callable[[dict, int], World]:
    """The world factory of an engine (picklable: a process pool's workers build their worlds with it)."""
    return simulated_world if engine == DEFAULT_ENGINE else functools.partial(simulated_world, engine=engine)


@cache
def scene_params(preset: str) -> dict[str, Param]:
    """The declared parameters of a scene preset, by name (``preset`` itself aside)."""
    return {p.name: p for p in params_of(PRESETS[preset])}


def moved_scene(block: dict, preset: str) -> dict:
    """A tree's ``scene:`` block moved to another preset (``--scene``): what the new preset also declares
    (friction, the start pose, ...) is kept, the rest was the other scene's."""
    declared = scene_params(preset)
    return {"preset": preset, **{name: value for name, value in block.items() if name in declared}}


def _unknown_preset(preset: object) -> str:
    return (f"unknown scene preset {preset!r}{suggestion(str(preset), PRESETS)}; "
            f"expected one of {', '.join(PRESETS)}")


def check_preset(preset: str, where: str) -> None:
    """Raise ``InputError`` when ``preset`` names no scene."""
    if preset not in PRESETS:
        raise InputError.at(where, _unknown_preset(preset), line=0)


def validate_scene(scene: YNode) -> list[Diagnostic]:
    """Every problem in a ``scene:`` mapping, located."""
    preset_node = scene.value.get("preset")
    preset = DEFAULT_PRESET
    if preset_node is not None:
        if not isinstance(preset_node.value, str) or preset_node.value not in PRESETS:
            return [Diagnostic(preset_node.loc, _unknown_preset(preset_node.value))]
        preset = preset_node.value
    _, problems = check_block(scene, scene_params(preset), "parameter", f" for scene {preset!r}",
                              value_prefix="scene parameter ", also=("preset",))
    fixtures = scene.value.get("fixtures")
    if preset == "kitchen" and fixtures is not None and fixtures.value is not None:
        problems += _fixture_problems(fixtures, _room_size(scene))
    if preset == "urdf" and not problems:
        problems += urdf_problems(scene)
    if preset == "mjcf" and not problems:
        problems += mjcf_problems(scene)
    return problems


def check_scene_engine(scene: dict, engine: str) -> None:
    """InputError (at ``engine``) when a scene cannot be built on ``engine``: an MJCF file is MuJoCo's alone."""
    if scene.get("preset") == "mjcf" and engine != "mujoco":
        raise InputError.at("engine", f"scene preset 'mjcf' is MuJoCo's own file; run it with the mujoco engine "
                                      f"(--engine mujoco, engine='mujoco'), not {engine}", line=0)


def mjcf_problems(block: YNode) -> list[Diagnostic]:
    """What is wrong with an ``mjcf`` fixture's file, joint and handle body, each at where it is written: the file
    must be MJCF that MuJoCo compiles, the joint in it a slide or a hinge whose range's upper end is above 0, and
    the handle's body moved by it."""
    file, joint, body = (block.value.get(key) for key in ("file", "joint", "handle_body"))
    read = _fixture_file(file, joint, body, "mujoco", "an MJCF file")
    if isinstance(read, list):
        return read
    path = read[1]
    try:  # MuJoCo as the engine imports it, its headless OpenGL chosen first
        from handlebt.sim.mujoco_world import mujoco
    except ImportError:
        return [Diagnostic(file.loc, "reading an MJCF file needs MuJoCo's Python package: pip install "
                                     "'handlebt[mujoco]'")]
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else "MuJoCo could not read it"
        return [Diagnostic(file.loc, f"{file.value} is not an MJCF file MuJoCo compiles: {first}")]
    joints = [model.joint(j).name for j in range(model.njnt)]
    bodies = [model.body(b).name for b in range(1, model.nbody)]
    problems = []
    opening = None
    if joint.value not in joints:
        problems.append(Diagnostic(joint.loc, f"{file.value} has no joint {joint.value!r}"
                                              f"{suggestion(joint.value, [n for n in joints if n])}; its joints: "
                                              f"{', '.join(n for n in joints if n) or 'none'}"))
    else:
        index = joints.index(joint.value)
        kind = int(model.jnt_type[index])
        if kind not in (int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE)):
            problems.append(Diagnostic(joint.loc, f"joint {joint.value!r} is a {mujoco.mjtJoint(kind).name[6:].lower()}"
                                                  " joint: the joint that opens it must be a slide (a drawer) or a "
                                                  "hinge (a door)"))
        elif not model.jnt_limited[index] or model.jnt_range[index][1] <= 0:
            problems.append(Diagnostic(joint.loc, f"joint {joint.value!r} must open toward the upper end of its range "
                                                  "(range=\"0 UPPER\", UPPER above 0: how far it opens)"))
        else:
            opening = int(model.jnt_bodyid[index])
    if body.value not in bodies:
        problems.append(Diagnostic(body.loc, f"{file.value} has no body {body.value!r}"
                                             f"{suggestion(body.value, [n for n in bodies if n])}"))
    elif opening is not None:
        moved = bodies.index(body.value) + 1
        while moved > 0 and moved != opening:
            moved = int(model.body_parentid[moved])
        if moved != opening:
            problems.append(Diagnostic(body.loc, f"body {body.value!r} does not move with joint {joint.value!r}: the "
                                                 "handle must be on what the joint opens"))
    return problems


def _fixture_file(file: YNode | None, joint: YNode | None, handle: YNode | None, root: str,
                  what: str) -> list[Diagnostic] | tuple[Any, Path]:
    """A fixture file's XML root and path, once its scene names the file, the joint and the handle as text (else
    no problem: check_block says what is missing); the problem, at the file's line, when the file is not there,
    not XML, or its root element is not ``root``."""
    import xml.etree.ElementTree as ET

    if file is None or joint is None or handle is None or not all(isinstance(n.value, str)
                                                                  for n in (file, joint, handle)):
        return []
    path = Path(file.value)
    kind = "URDF" if root == "robot" else "MJCF"
    if not path.is_file():
        return [Diagnostic(file.loc, f"no {kind} file at {file.value} (looked for {path.resolve()})")]
    try:
        element = ET.parse(path).getroot()
    except ET.ParseError as exc:
        return [Diagnostic(file.loc, f"{file.value} is not well-formed XML: {exc}")]
    if element.tag != root:
        other = {"robot": "; a URDF is preset urdf's", "mujoco": "; an MJCF file is preset mjcf's"}.get(element.tag, "")
        return [Diagnostic(file.loc, f"{file.value} is not {what} (its root element is <{element.tag}>, not "
                                     f"<{root}>){other}")]
    return element, path


def urdf_problems(block: YNode) -> list[Diagnostic]:
    """What is wrong with a ``urdf`` fixture's file, joint and handle link, each at where it is written: the
    file must be a URDF, the joint in it prismatic or revolute with an upper limit above 0 (it opens toward it),
    and the handle's link moved by it."""
    file, joint, link = (block.value.get(key) for key in ("file", "joint", "handle_link"))
    read = _fixture_file(file, joint, link, "robot", "a URDF")
    if isinstance(read, list):
        return read
    robot = read[0]
    joints = {j.get("name"): j for j in robot.findall("joint")}
    links = {item.get("name") for item in robot.findall("link")}
    problems = []
    found = joints.get(joint.value)
    if found is None:
        problems.append(Diagnostic(joint.loc, f"{file.value} has no joint {joint.value!r}"
                                              f"{suggestion(joint.value, [n for n in joints if n])}; its joints: "
                                              f"{', '.join(n for n in joints if n) or 'none'}"))
    elif found.get("type") not in ("prismatic", "revolute"):
        problems.append(Diagnostic(joint.loc, f"joint {joint.value!r} is {found.get('type')}: the joint that opens "
                                              "it must be prismatic (a drawer) or revolute (a door), with limits"))
    else:
        limit = found.find("limit")
        try:
            upper = float(limit.get("upper", "0")) if limit is not None else 0.0
        except ValueError:
            upper = 0.0
        if upper <= 0:
            problems.append(Diagnostic(joint.loc, f"joint {joint.value!r} must open toward a positive upper limit "
                                                  "(<limit upper=...> above 0: how far it opens)"))
    if link.value not in links:
        problems.append(Diagnostic(link.loc, f"{file.value} has no link {link.value!r}"
                                             f"{suggestion(link.value, [n for n in links if n])}"))
    elif found is not None:
        children: dict[str | None, list[str | None]] = {}
        for j in joints.values():
            parent, child = j.find("parent"), j.find("child")
            if parent is not None and child is not None:
                children.setdefault(parent.get("link"), []).append(child.get("link"))
        opened = found.find("child")
        moved: set[str | None] = set()
        todo = [opened.get("link")] if opened is not None else []
        while todo:
            name = todo.pop()
            if name not in moved:
                moved.add(name)
                todo += children.get(name, [])
        if link.value not in moved:
            problems.append(Diagnostic(link.loc, f"link {link.value!r} does not move with joint {joint.value!r}: "
                                                 "the handle must be on what the joint opens"))
    return problems


def _room_size(scene: YNode) -> tuple[float, float, bool]:
    """A kitchen block's room width and depth (m) as written, else the smallest a seed draws; and whether both
    were written."""
    declared = scene_params("kitchen")
    sizes, written = [], True
    for name in ("room_width", "room_depth"):
        node = scene.value.get(name)
        if node is not None and _number(node.value):
            sizes.append(float(node.value))
        else:
            drawn = declared[name].drawn
            sizes.append(float(drawn[0]) if drawn else float(declared[name].default))
            written = False
    return sizes[0], sizes[1], written


@cache
def fixture_params(kind: str) -> dict[str, Param]:
    """The fields a room's fixture of ``kind`` takes: its preset's own, less where the robot starts."""
    return {name: p for name, p in scene_params(kind).items() if name not in PLACED_AWAY}


def _fixture_problems(fixtures: YNode, room: tuple[float, float, bool] | None = None) -> list[Diagnostic]:
    """Every problem in a kitchen's ``fixtures:`` list, located (``room``: its width, depth, and whether both were
    written, to check each fixture stands inside it)."""
    if not fixtures.is_list or not fixtures.value:
        return [Diagnostic(fixtures.loc, "`fixtures` must be a list of one or more fixtures, each a mapping with "
                                         "`kind` and `at` (leave it out for the kitchen the seed lays out)")]
    problems: list[Diagnostic] = []
    names: set[str] = set()
    for index, entry in enumerate(fixtures.value):
        if not entry.is_map:
            problems.append(Diagnostic(entry.loc, f"fixture {index + 1} must be a mapping with `kind` and `at`"))
            continue
        kind_node = entry.value.get("kind")
        if kind_node is None or kind_node.value not in FIXTURE_KINDS:
            where = entry.loc if kind_node is None else kind_node.loc
            written = "no `kind`" if kind_node is None else f"kind {kind_node.value!r}"
            hint = suggestion(str(kind_node.value), FIXTURE_KINDS) if kind_node is not None else ""
            problems.append(Diagnostic(where, f"fixture {index + 1} has {written}{hint}; expected one of "
                                              f"{', '.join(FIXTURE_KINDS)}"))
            continue
        kind = kind_node.value
        facing = entry.value.get("facing")
        at = entry.value.get("at")
        if at is None:
            problems.append(Diagnostic(entry.loc, f"fixture {index + 1} ({kind}) needs `at`: [x, y] in metres, the "
                                                  "middle of its front"))
        elif not (at.is_list and len(at.value) == 2 and all(_number(v.value) for v in at.value)):
            problems.append(Diagnostic(at.loc, "`at` must be [x, y]: two numbers, in metres"))
        elif room is not None:
            width, depth, sized = room
            x, y = (float(v.value) for v in at.value)
            facing_deg = float(facing.value) if facing is not None and _number(facing.value) else DEFAULT_FACING
            depth_node = entry.value.get("depth")
            behind = (PANEL + CARCASS_DEPTH[kind] if kind in CARCASS_DEPTH else  # its back, behind its front
                      float(depth_node.value) if depth_node is not None and _number(depth_node.value) else
                      float(fixture_params(kind)["depth"].default))
            back_x = x - behind * math.cos(math.radians(facing_deg))
            back_y = y - behind * math.sin(math.radians(facing_deg))
            size = (f"the room is {width:g} m wide and {depth:g} m deep" if sized else
                    f"the seed may draw a room as small as {width:g} by {depth:g} m: write room_width and "
                    "room_depth")
            if abs(x) >= width / 2 or abs(y) >= depth / 2:
                problems.append(Diagnostic(at.loc, f"fixture {index + 1} ({kind}) stands outside the room at "
                                                   f"[{x:g}, {y:g}]: {size}, centred on the origin"))
            elif max(abs(back_x) - width / 2, abs(back_y) - depth / 2) > WALL_TOLERANCE:
                problems.append(Diagnostic(at.loc, f"fixture {index + 1} ({kind}) at [{x:g}, {y:g}] facing "
                                                   f"{facing_deg:g}° reaches into a wall: its back stands "
                                                   f"{behind:.2f} m behind its front, at [{back_x:.2f}, "
                                                   f"{back_y:.2f}] ({size})"))
        if facing is not None and not _number(facing.value):
            problems.append(Diagnostic(facing.loc, "`facing` must be a number of degrees (0: +x, 90: +y)"))
        name = entry.value.get("name")
        if name is not None:
            if not isinstance(name.value, str) or not name.value or "/" in name.value:
                problems.append(Diagnostic(name.loc, "`name` must be a word (no '/')"))
            elif name.value in names:
                problems.append(Diagnostic(name.loc, f"two fixtures are named {name.value!r}"))
            else:
                names.add(name.value)
        swing = entry.value.get("swing")
        if kind == "lever_door" and swing is not None and swing.value == "push":
            problems.append(Diagnostic(swing.loc, "a kitchen's lever door is a cupboard's (swing: pull): a door that "
                                                  "opens away needs a doorway in the room's wall"))
        _, found = check_block(entry, fixture_params(kind), "field", f" for a {kind} fixture",
                               value_prefix=f"{kind} field ", also=FIXTURE_PLACEMENT)
        problems += found
        if kind == "urdf" and not found:
            problems += urdf_problems(entry)
    return problems


def scene_file(path: str) -> dict:
    """The scene a YAML file describes: its ``scene:`` block (a tree's, say), or the whole file when it has none;
    checked as a tree's block is. InputError, located in the file, when it is not one."""
    doc = load_yaml_file(path)
    if doc is None or not doc.is_map:
        raise InputError.at(path, "a scene file is a mapping: a scene block ({preset: kitchen, ...}), or a tree "
                                  "whose `scene:` is one", line=1)
    block = doc.value.get("scene", doc)
    if not block.is_map:
        raise InputError.at(path, "`scene:` must be a mapping", line=block.loc.line)
    problems = validate_scene(block)
    if problems:
        raise InputError(problems)
    plain = block.plain()
    return {"preset": plain.get("preset", DEFAULT_PRESET), **plain}


def check_nested_assignments(preset: str, assignments: list[tuple[str, str]], option: str) -> None:
    """Check what a ``--scene-set`` (or ``run(scene=...)``) gives a block-valued scene field, as a tree's block is
    checked (a kitchen's ``fixtures``); InputError with every problem, at ``OPTION NAME:line:col``."""
    for name, text in assignments:
        if preset == "kitchen" and name == "fixtures" and text.strip():
            node = load_yaml_text(text, f"{option} {name}")
            if node is not None and node.value is not None:
                problems = _fixture_problems(node)
                if problems:
                    raise InputError(problems)


WALL_TOLERANCE = 0.005  # m a fixture's back may stand past a wall's face (it is the wall's thickness's business)


def _number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@cache
def sensor_params() -> dict[str, Param]:
    """The declared parameters of a ``sensors:`` block, by name."""
    from handlebt.sim.sensors import SensorModel

    return {p.name: p for p in params_of(SensorModel)}


def validate_sensors(block: YNode) -> list[Diagnostic]:
    """Every problem in a ``sensors:`` mapping, located."""
    _, problems = check_block(block, sensor_params(), "sensor parameter", value_prefix="sensor parameter ")
    return problems
