"""Documentation of every node type, generated from the registry (``handlebt nodes``)."""

from __future__ import annotations

from typing import Any

from executive.params import REQUIRED
from executive.registry import Registry, default_registry


def _default(value: Any) -> str:
    return "required" if value is REQUIRED else f"default {value!r}"


def describe_nodes(registry: Registry | None = None) -> str:
    registry = registry or default_registry()
    lines: list[str] = []
    by_category: dict[str, list] = {}
    for node_type in registry:
        by_category.setdefault(node_type.category, []).append(node_type)
    for category in sorted(by_category):
        lines.append(f"== {category} ==")
        for node_type in by_category[category]:
            shape = {"composite": " (children: [...])", "decorator": " (child: ...)", "leaf": ""}[node_type.kind]
            lines.append(f"{node_type.name}{shape}")
            lines.append(f"    {node_type.summary}")
            for p in node_type.params:
                lines.append(f"    {p.name}: {p.expected()}; {_default(p.default)}")
                lines.append(f"        {p.description}")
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
            "params": [
                {"name": p.name, "type": p.type, "required": p.required,
                 "default": None if p.required else p.default, "unit": p.unit, "minimum": p.minimum,
                 "maximum": p.maximum, "choices": list(p.choices) if p.choices else None,
                 "description": p.description}
                for p in t.params
            ],
        }
        for t in registry
    ]
