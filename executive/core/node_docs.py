"""Documentation of declared parameters: every node type's (``handlebt nodes``), and any other set of them.

Use ``describe_params`` and ``params_as_json`` for a declared set outside the registry (the
scenes', the faults', a model file's: ``handlebt fields``).
"""

from __future__ import annotations

from typing import Any

from handlebt.executive.core.params import REQUIRED, Param
from handlebt.executive.core.registry import NodeType, Registry, default_registry


def _default(value: Any) -> str:
    return "required" if value is REQUIRED else f"default {value!r}"


def describe_nodes(registry: Registry | None = None) -> str:
    registry = registry or default_registry()
    lines: list[str] = []
    by_category: dict[str, list[NodeType]] = {}
    for node_type in registry:
        by_category.setdefault(node_type.category, []).append(node_type)
    for category in sorted(by_category):
        lines.append(f"== {category} ==")
        for node_type in by_category[category]:
            shape = {"composite": " (children: [...])", "decorator": " (child: ...)", "leaf": ""}[node_type.kind]
            lines.append(f"{node_type.name}{shape}")
            lines.append(f"    {node_type.summary}")
            lines.extend("    " + line for line in describe_params(node_type.params))
        lines.append("")
    lines.append("Every node also takes `name:` (a label). \"{key}\" reads a parameter from the blackboard.")
    return "\n".join(lines)


def nodes_as_json(registry: Registry | None = None) -> list[dict[str, Any]]:
    registry = registry or default_registry()
    return [
        {
            "type": t.name,
            "kind": t.kind,
            "category": t.category,
            "summary": t.summary,
            "params": params_as_json(t.params),
        }
        for t in registry
    ]


def describe_params(params: tuple[Param, ...]) -> list[str]:
    """Two lines per parameter: what it accepts and its default; its description."""
    lines = []
    for p in params:
        drawn = f"; drawn from [{p.drawn[0]:g}, {p.drawn[1]:g}] when not written" if p.drawn else ""
        port = ""
        if p.direction == "out":
            port = f"  [out: the blackboard key it writes{' (' + p.value_type + ')' if p.value_type else ''}]"
        elif p.value_type:
            port = f"  [in: {p.value_type}]"
        lines.append(f"{p.name}: {p.expected()}; {_default(p.default)}{drawn}{port}")
        lines.append(f"    {p.description}")
    return lines


def params_as_json(params: tuple[Param, ...]) -> list[dict[str, Any]]:
    return [
        {"name": p.name, "type": p.type, "required": p.required,
         "default": None if p.required else p.default, "unit": p.unit, "minimum": p.minimum,
         "maximum": p.maximum, "choices": list(p.choices) if p.choices else None,
         "drawn": list(p.drawn) if p.drawn else None, "direction": p.direction, "value_type": p.value_type,
         "description": p.description}
        for p in params
    ]
