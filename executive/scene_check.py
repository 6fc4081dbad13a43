"""Validate a tree's ``scene:`` block (and ``--scene``) against the simulator's scene parameters."""

from __future__ import annotations

from executive.diagnostics import Diagnostic, InputError
from executive.registry import suggestion
from executive.yaml_source import YNode
from sim.scene_config import DEFAULT_PRESET, PRESETS, check_value, scene_fields


def check_preset(preset: str, where: str) -> None:
    """Raise :class:`InputError` when ``preset`` names no scene."""
    if preset not in PRESETS:
        raise InputError.at(where, f"unknown scene preset {preset!r}{suggestion(preset, PRESETS)}; "
                                   f"expected one of {', '.join(PRESETS)}", line=0)


def validate_scene(scene: YNode) -> list[Diagnostic]:
    """Every problem in a ``scene:`` mapping, located."""
    problems: list[Diagnostic] = []
    preset_node = scene.value.get("preset")
    preset = DEFAULT_PRESET
    if preset_node is not None:
        if not isinstance(preset_node.value, str) or preset_node.value not in PRESETS:
            hint = suggestion(str(preset_node.value), PRESETS)
            problems.append(Diagnostic(preset_node.loc, f"unknown scene preset {preset_node.value!r}{hint}; "
                                                        f"expected one of {', '.join(PRESETS)}"))
            return problems
        preset = preset_node.value
    fields = scene_fields(preset)
    for key, value in scene.value.items():
        if key not in fields:
            problems.append(Diagnostic(scene.key_locs[key], f"unknown parameter {key!r} for scene {preset!r}"
                                                            f"{suggestion(key, fields)}; expected: "
                                                            f"{', '.join(fields)}"))
            continue
        problem = check_value(fields[key], value.plain())
        if problem:
            problems.append(Diagnostic(value.loc, f"scene parameter {key} is {value.plain()!r}: {problem}"))
    return problems
