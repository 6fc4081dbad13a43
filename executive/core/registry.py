"""The node registry: every node type a tree may name, with its declared parameters.

Use ``node`` to declare a node type next to its code. The engine registers only its built-in
nodes (control flow, blackboard, fixed outcomes); every other node type, the project's own skills
included, arrives through a module registered under the ``handlebt.nodes`` entry-point group, as
any plugin does (nothing named in a tree file is ever imported). ``default_registry`` has both.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from functools import cache
from importlib.metadata import entry_points
from typing import Any, Literal

from handlebt.executive.core.params import Param

ENTRY_POINT_GROUP = "handlebt.nodes"

BUILTIN_MODULES = ("handlebt.executive.core.control_nodes", "handlebt.executive.core.leaf_nodes")

Kind = Literal["leaf", "composite", "decorator"]

COMMON_PARAMS = (Param("name", "str", "A label for this node in logs, displays and recordings.", None,
                       blackboard=False, nullable=True),)


@dataclass(frozen=True)
class NodeType:
    """A node type: its name, kind, parameters and how to build it.

    ``build(ctx, name, params, children)`` returns a py_trees behaviour; ``params`` are already
    validated and defaulted (values may be ``BlackboardRef``).
    """

    name: str
    kind: Kind
    params: tuple[Param, ...]
    build: Callable[..., Any]
    summary: str
    category: str
    check: Callable[[dict[str, Any]], str | None] | None = None
    writes: tuple[str, ...] = ()
    """Blackboard keys the node writes whatever its parameters (beside its outputs)."""
    check_children: Callable[[dict[str, Any], int], str | None] | None = None
    """What is wrong with a composite's number of children, given its parameters (None: nothing)."""

    def param(self, name: str) -> Param | None:
        for p in self.all_params:
            if p.name == name:
                return p
        return None

    def declared(self, name: str) -> Param:
        """A parameter of a tree already validated against this type: KeyError (a bug) if it is not declared."""
        found = self.param(name)
        if found is None:
            raise KeyError(f"{self.name!r} declares no parameter {name!r}")
        return found

    @property
    def all_params(self) -> tuple[Param, ...]:
        return COMMON_PARAMS + self.params


_declared: list[NodeType] = []


def node(
    name: str,
    *,
    kind: Kind = "leaf",
    params: tuple[Param, ...] = (),
    category: str = "general",
    summary: str | None = None,
    check: Callable[[dict[str, Any]], str | None] | None = None,
    writes: tuple[str, ...] = (),
    check_children: Callable[[dict[str, Any], int], str | None] | None = None,
) -> Callable[[Any], Any]:
    """Declare a node type. Decorate a behaviour class or a factory function.

    A class is built as ``cls(name=..., params=..., ctx=...)``; a function (for composites and
    decorators) is called as ``fn(ctx, name, params, children)``. ``check(params)`` says what is
    wrong with a combination of parameters (each already valid on its own), or returns None;
    ``check_children(params, count)`` what is wrong with a composite's number of children.
    ``writes`` names blackboard keys the node writes beyond its ``out`` parameters.
    """

    def register(target: Any) -> Any:
        doc = summary or " ".join((target.__doc__ or "").strip().split("\n\n")[0].split())
        if isinstance(target, type):
            setattr(target, "declared_params", {p.name: p for p in params})  # noqa: B010 (any class)
            setattr(target, "node_category", category)  # noqa: B010 (where an episode's time went, by category)

            def build(ctx: Any, label: str, values: dict[str, Any], children: list[Any]) -> Any:
                return target(name=label, params=values, ctx=ctx)

        else:
            build = target
        _declared.append(NodeType(name, kind, tuple(params), build, doc, category, check, tuple(writes),
                                  check_children))
        return target

    return register


class Registry:
    """A set of node types by name."""

    def __init__(self, types: Iterable[NodeType] = ()):
        self._types: dict[str, NodeType] = {}
        for node_type in types:
            self.add(node_type)

    def add(self, node_type: NodeType) -> None:
        if node_type.name in self._types and self._types[node_type.name] is not node_type:
            raise ValueError(f"node type {node_type.name!r} is registered twice")
        if node_type.name in ("include",):
            raise ValueError("'include' is reserved by the tree format")
        self._types[node_type.name] = node_type

    def get(self, name: str) -> NodeType | None:
        return self._types.get(name)

    def __getitem__(self, name: str) -> NodeType:
        """The type of a node in a tree already validated: KeyError (a bug) if none has that name."""
        found = self._types.get(name)
        if found is None:
            raise KeyError(f"no node type {name!r} is registered")
        return found

    def names(self) -> list[str]:
        return sorted(self._types)

    def __iter__(self) -> Iterator[NodeType]:
        return iter(self._types[name] for name in self.names())


class PluginError(Exception):
    """A package installed as a ``handlebt.nodes`` plugin failed to import: its nodes would be missing, and a tree
    using them would fail later as an unknown node type. Fix or uninstall the package."""


@cache
def default_registry() -> Registry:
    """The built-in node types plus every module registered under ``handlebt.nodes`` (the skills too). Raises
    ``PluginError``, naming the plugin and what it raised, when one does not import."""
    for module in BUILTIN_MODULES:
        importlib.import_module(module)
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        try:
            loaded = entry.load()
        except Exception as exc:
            raise PluginError(f"handlebt: node plugin {entry.name!r} ({entry.value}, from the "
                              f"{ENTRY_POINT_GROUP!r} entry points) failed to import: {type(exc).__name__}: {exc}; "
                              f"fix or uninstall its package") from exc
        if callable(loaded) and not isinstance(loaded, type):
            loaded()
    return Registry(_declared)
