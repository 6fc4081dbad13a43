"""Data flow through the blackboard: what each node reads and writes, and whether every read is written first.

Each parameter declares its direction (``direction``): an input whose
value is ``"{key}"`` reads that key; an output's value is the key it writes. A node type may also
write fixed keys (``writes=`` in ``node``). Use ``check_data_flow`` on
a loaded tree (the loader does): a node that reads a key nothing before it writes (no earlier node, no
``blackboard:`` value, no declared ``inputs:``) is an error at that node, naming who could write it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from handlebt.executive.core.diagnostics import Diagnostic
from handlebt.executive.core.params import BlackboardRef
from handlebt.executive.core.registry import Registry

if TYPE_CHECKING:
    from handlebt.executive.core.tree_loader import NodeSpec

ALWAYS_WRITTEN = ("failure",)  # every node writes its typed failure here when it fails


@dataclass(frozen=True)
class Port:
    """One blackboard key a node reads or writes, through which parameter, holding what."""

    param: str
    key: str
    value_type: str | None


def reads(spec: NodeSpec, registry: Registry) -> list[Port]:
    node_type = registry.get(spec.type)
    if node_type is None:
        return []
    found = []
    for param in node_type.params:
        value = spec.params.get(param.name, None if param.required else param.default)
        if param.used_when is not None:
            other, wanted = param.used_when
            if spec.params.get(other) != wanted:
                continue
        if param.direction == "in" and isinstance(value, BlackboardRef):
            found.append(Port(param.name, value.key, param.value_type))
    return found


def writes(spec: NodeSpec, registry: Registry) -> list[Port]:
    node_type = registry.get(spec.type)
    if node_type is None:
        return []
    found = [Port("", key, None) for key in node_type.writes]
    for param in node_type.params:
        value = spec.params.get(param.name, None if param.required else param.default)
        if param.direction == "out" and isinstance(value, str):
            found.append(Port(param.name, value, param.value_type))
    return found


def _root_key(key: str) -> str:
    return key.replace("/", ".").split(".")[0]


def writers_of(key: str, registry: Registry) -> list[str]:
    """The node types whose outputs write ``key`` by default (for a hint)."""
    out = []
    for node_type in registry:
        for param in node_type.params:
            if param.direction == "out" and param.default == key:
                out.append(f"{node_type.name} ({param.name})")
        if key in node_type.writes:
            out.append(node_type.name)
    return out


def check_data_flow(root: NodeSpec, registry: Registry, provided: Iterable[str]) -> list[Diagnostic]:
    """Every read of a key that nothing before it writes, in the order the tree would run its nodes."""
    written = {_root_key(k) for k in provided} | set(ALWAYS_WRITTEN)
    problems: list[Diagnostic] = []

    def visit(spec: NodeSpec) -> None:
        for port in reads(spec, registry):
            if _root_key(port.key) not in written:
                who = writers_of(_root_key(port.key), registry)
                hint = f"; written by {', '.join(who)}" if who else ""
                problems.append(Diagnostic(spec.loc, f"{spec.type} reads {{{port.key}}} ({port.param}) from the "
                                                     f"blackboard, but nothing before it writes it{hint}; write "
                                                     f"it earlier, in `blackboard:`, or list it in `inputs:`"))
        if spec.children:  # a decorator's outputs (for_each's item) are written before its child runs
            written.update(_root_key(port.key) for port in writes(spec, registry))
        for child in spec.children:
            visit(child)
        written.update(_root_key(port.key) for port in writes(spec, registry))

    visit(root)
    return problems


def describe_flow(root: NodeSpec, registry: Registry) -> list[str]:
    """One line per node that reads or writes the blackboard, in running order (``handlebt show --ports``)."""
    lines = []

    def visit(spec: NodeSpec, depth: int) -> None:
        ins = ", ".join(f"{p.key}" + (f": {p.value_type}" if p.value_type else "") for p in reads(spec, registry))
        outs = ", ".join(f"{p.key}" + (f": {p.value_type}" if p.value_type else "") for p in writes(spec, registry))
        flow = "  ".join(part for part in (f"reads {ins}" if ins else "", f"writes {outs}" if outs else "") if part)
        lines.append(f"{'  ' * depth}{spec.name}" + (f"  [{flow}]" if flow else ""))
        for child in spec.children:
            visit(child, depth + 1)

    visit(root, 0)
    return lines
