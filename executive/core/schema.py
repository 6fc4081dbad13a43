"""The JSON Schema (draft 2020-12) of the tree format, generated from the node registry.

Use ``handlebt schema > handlebt.schema.json`` and point an editor's YAML language server at it for
completion and inline checks (the docs' JSON Schema page gives the modeline).
"""

from __future__ import annotations

from typing import Any

from handlebt.executive.core.faults import FAULTS
from handlebt.executive.core.params import Param
from handlebt.executive.core.registry import NodeType, Registry, default_registry

SCHEMA_ID = "https://handlebt.dev/schema/tree.json"


def _node_schema(node_type: NodeType) -> dict[str, Any]:
    properties = {p.name: p.json_schema() for p in node_type.all_params}
    required = [p.name for p in node_type.params if p.required]
    if node_type.kind == "composite":
        properties["children"] = {"type": "array", "items": {"$ref": "#/$defs/node"}, "minItems": 1}
        required.append("children")
    elif node_type.kind == "decorator":
        properties["child"] = {"$ref": "#/$defs/node"}
        required.append("child")
    body: dict[str, Any] = {"type": "object", "properties": properties, "additionalProperties": False}
    if required:
        body["required"] = required
    alternatives: list[dict[str, Any]] = [body]
    if not required:
        alternatives.append({"type": "null"})
    if node_type.kind == "composite":
        alternatives.append({"type": "array", "items": {"$ref": "#/$defs/node"}, "minItems": 1})
    return {
        "type": "object",
        "description": node_type.summary,
        "properties": {node_type.name: alternatives[0] if len(alternatives) == 1 else {"anyOf": alternatives}},
        "required": [node_type.name],
        "additionalProperties": False,
    }


def _scene_schema(scenes: dict[str, tuple[Param, ...]] | None,
                  nested: dict[str, dict[str, Any]] | None = None) -> dict[str, Any]:
    """One alternative per scene preset, field by field (the first preset is the one a block without
    ``preset`` gets); ``nested`` gives a preset's field a schema of its own (a room's ``fixtures`` list)."""
    described = {"type": "object", "description": "The world to build, e.g. {preset: drawer}."}
    if not scenes:
        return described
    alternatives = []
    for index, (preset, params) in enumerate(scenes.items()):
        body = {"type": "object", "additionalProperties": False,
                "properties": {"preset": {"const": preset},
                               **{p.name: (nested or {}).get(preset, {}).get(p.name) or p.json_schema()
                                  for p in params}}}
        if index:
            body["required"] = ["preset", *(p.name for p in params if p.required)]
        alternatives.append(body)
    return {**described, "anyOf": alternatives}


def fixtures_schema(kinds: dict[str, tuple[Param, ...]]) -> dict[str, Any]:
    """A room's ``fixtures:`` list: each entry one of ``kinds`` (its fields), placed by ``at`` and ``facing``."""
    entries = []
    for kind, params in kinds.items():
        required = ["kind", "at", *(p.name for p in params if p.required)]
        entries.append({"type": "object", "additionalProperties": False, "required": required,
                        "properties": {"kind": {"const": kind},
                                       "name": {"type": "string", "pattern": "^[^/]+$"},
                                       "at": {"type": "array", "items": {"type": "number"}, "minItems": 2,
                                              "maxItems": 2, "description": "[x, y] (m): the middle of its front"},
                                       "facing": {"type": "number", "description": "Which way its front faces "
                                                                                   "(deg; 0: +x, 90: +y)."},
                                       **{p.name: p.json_schema() for p in params}}})
    return {"type": ["array", "null"], "items": {"anyOf": entries}}


def tree_schema(registry: Registry | None = None, scenes: dict[str, tuple[Param, ...]] | None = None,
                sensors: tuple[Param, ...] | None = None,
                nested: dict[str, dict[str, Any]] | None = None) -> dict[str, Any]:
    """The schema of a tree file (subtree files validate against it too).

    ``scenes`` gives each scene preset's parameters, ``sensors`` a ``sensors:`` block's; without them the
    blocks are any mapping. ``nested`` gives a preset's field its own schema (``fixtures_schema``).
    """
    registry = registry or default_registry()
    include = {
        "type": "object",
        "description": "Insert a subtree file (relative to this file), optionally with parameters.",
        "properties": {"include": {"anyOf": [
            {"type": "string"},
            {"type": "object", "properties": {"file": {"type": "string"}, "with": {"type": "object"}},
             "required": ["file"], "additionalProperties": False},
        ]}},
        "required": ["include"],
        "additionalProperties": False,
    }
    nodes = [{"$ref": f"#/$defs/nodes/{t.name}"} for t in registry]
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "handlebt behaviour tree",
        "type": "object",
        "properties": {
            "name": {"type": "string", "description": "The tree's name (default: the file name)."},
            "description": {"type": "string"},
            "scene": _scene_schema(scenes, nested),
            "sensors": ({"type": "object", "description": "The robot's senses (see `handlebt fields sensors`).",
                         "properties": {p.name: p.json_schema() for p in sensors}, "additionalProperties": False}
                        if sensors is not None else {"type": "object"}),
            "blackboard": {"type": "object", "description": "Initial blackboard values."},
            "parameters": {"type": "object", "description": "Parameters (with defaults) used as ${name}."},
            "inputs": {"type": "array", "items": {"type": "string"},
                       "description": "Blackboard keys this (sub)tree reads that its includer writes first."},
            "faults": {"type": "object", "description": "Faults injected on purpose (see `handlebt fields faults`).",
                       "properties": {p.name: p.json_schema() for p in FAULTS}, "additionalProperties": False},
            "root": {"$ref": "#/$defs/node"},
        },
        "required": ["root"],
        "additionalProperties": False,
        "$defs": {
            "node": {"oneOf": [*nodes, {"$ref": "#/$defs/include"}]},
            "include": include,
            "nodes": {t.name: _node_schema(t) for t in registry},
        },
    }


def fields_schema(params: tuple[Param, ...], title: str) -> dict[str, Any]:
    """The schema of a file of declared fields (a grasp model file), from the same declarations that read it."""
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "properties": {p.name: p.json_schema(substitutable=False) for p in params},
        "required": [p.name for p in params if p.required],
        "additionalProperties": False,
    }
