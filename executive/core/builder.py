"""Turn a validated ``TreeSpec`` into a py_trees tree.

Use ``build_tree`` once per episode, with that episode's context; construction never touches
the world, so a tree can also be built for display with ``ctx.robot = None``.
"""

from __future__ import annotations

from typing import Any

from handlebt.executive.core.context import EpisodeContext
from handlebt.executive.core.registry import Registry, default_registry
from handlebt.executive.core.tree_loader import NodeSpec


def build_tree(spec: NodeSpec, ctx: EpisodeContext, registry: Registry | None = None) -> Any:
    """The root behaviour of the (sub)tree described by ``spec``."""
    registry = registry or default_registry()
    node_type = registry.get(spec.type)
    if node_type is None:  # the loader rejects this; a registry swapped in between is a bug
        raise KeyError(spec.type)
    children = [build_tree(child, ctx, registry) for child in spec.children]
    behaviour = node_type.build(ctx, spec.name, dict(spec.params), children)
    behaviour.node_type = spec.type
    return behaviour
