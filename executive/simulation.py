"""The PyBullet simulation as the programs use it: worlds for episodes, and the scenes' declared parameters.

Use ``simulated_world`` as the runner's world factory, ``validate_scene`` as the tree
loader's scene validator, and ``scene_params`` where the scenes' parameters are listed or put in
the schema. The parameters are declared once, beside the scenes (``sim/scene_config.py``).
"""

from __future__ import annotations

from functools import cache

from handlebt.executive.core.diagnostics import Diagnostic, InputError, suggestion
from handlebt.executive.core.params import Param, check_block, params_of
from handlebt.executive.core.world import World
from handlebt.executive.core.yaml_source import YNode
from handlebt.sim.scene_config import DEFAULT_PRESET, PRESETS


def simulated_world(scene: dict, seed: int, gui: bool = False) -> World:
    """Build the PyBullet world a tree's (validated) ``scene:`` block describes, for one episode."""
    from handlebt.sim.world import build_world

    return build_world(scene, seed, gui=gui)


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
    return problems


@cache
def sensor_params() -> dict[str, Param]:
    """The declared parameters of a ``sensors:`` block, by name."""
    from handlebt.sim.sensors import SensorModel

    return {p.name: p for p in params_of(SensorModel)}


def validate_sensors(block: YNode) -> list[Diagnostic]:
    """Every problem in a ``sensors:`` mapping, located."""
    _, problems = check_block(block, sensor_params(), "sensor parameter", value_prefix="sensor parameter ")
    return problems
