"""A running tree as BehaviorTree.CPP sees one: every node numbered (``_uid``), and its status.

Use ``TreeInstance`` for what BT.CPP's ``WriteTreeToXML`` would say of a loaded tree (one
``<BehaviorTree>`` per subtree instance, ``_uid`` and ``_fullpath`` as BT.CPP numbers them: depth
first, a ``SubTree`` node before its subtree), and ``StatusTracker`` to follow the py_trees
tree's statuses in BT.CPP's terms as it runs. The replay log and the Groot2 publisher share both.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

from handlebt.executive.btcpp.export import MODEL_TAGS, port_model
from handlebt.executive.btcpp.vocabulary import (
    IDLE_AFTER,
    BtStatus,
    bt_status,
    btcpp_attributes,
    btcpp_node_for,
    btcpp_switch,
    port_text,
)
from handlebt.executive.core.registry import NodeType, Registry, default_registry
from handlebt.executive.core.tree_loader import NodeSpec, TreeSpec


@dataclass(frozen=True)
class InstanceNode:
    """One BT.CPP node: its uid, where its behaviour is (child indices from the root), what it shows."""

    uid: int
    path: tuple[int, ...]
    name: str
    subtree: bool
    """A ``SubTree`` node: handlebt inlines subtrees, so its status is its subtree root's."""


class TreeInstance:
    """The tree's BT.CPP form: ``xml`` (with ``_uid``), ``nodes`` in uid order, ``subtrees`` (fullpaths)."""

    def __init__(self, tree: TreeSpec, registry: Registry | None = None):
        self.registry = registry or default_registry()
        self.main_id = tree.name
        self.nodes: list[InstanceNode] = []
        self.end_order: list[int] = []
        """Uids children first (post-order): the order in which nodes finish within a tick."""
        self.subtrees: list[str] = []
        self._trees: list[ET.Element] = [ET.Element("BehaviorTree", {"ID": tree.name, "_fullpath": ""})]
        self._used: dict[str, NodeType] = {}
        self._place(tree.root, (), self._trees[0], "")
        root = ET.Element("root", {"BTCPP_format": "4"})
        root.extend(self._trees)
        model = ET.SubElement(root, "TreeNodesModel")
        for name in sorted(self._used):
            declared = ET.SubElement(model, MODEL_TAGS[self._used[name].kind], {"ID": name})
            declared.extend(port_model(p) for p in self._used[name].params)
        ET.indent(root, space="    ")
        self.xml = ET.tostring(root, encoding="unicode") + "\n"

    def _place(self, spec: NodeSpec, path: tuple[int, ...], parent: ET.Element, prefix: str) -> None:
        opened: list[int] = []
        for use in spec.included:  # outermost first: each a SubTree node, then its own BehaviorTree
            uid = len(self.nodes) + 1
            fullpath = f"{prefix}{use.name}::{uid}"
            attributes = {"ID": use.name, "_fullpath": fullpath, "_uid": str(uid), "_autoremap": "true"}
            attributes.update({k: port_text(None, v) for k, v in use.given.items()})
            ET.SubElement(parent, "SubTree", attributes)
            self.nodes.append(InstanceNode(uid, path, use.name, True))
            self.subtrees.append(fullpath)
            opened.append(uid)
            parent = ET.Element("BehaviorTree", {"ID": use.name, "_fullpath": fullpath})
            self._trees.append(parent)
            prefix = fullpath + "/"
        uid = len(self.nodes) + 1
        tag, attributes = self._node(spec)
        name = tag if spec.name == spec.type else spec.name  # unnamed: BT.CPP names a node by its ID
        element = ET.SubElement(parent, tag, {"name": name, "_uid": str(uid), **attributes})
        self.nodes.append(InstanceNode(uid, path, spec.name, False))
        for index, child in enumerate(spec.children):
            self._place(child, (*path, index), element, prefix)
        self.end_order.append(uid)
        self.end_order.extend(reversed(opened))

    def _node(self, spec: NodeSpec) -> tuple[str, dict[str, str]]:
        node_type = self.registry[spec.type]
        if spec.type == "switch":
            return btcpp_switch(spec.params["variable"], spec.params["cases"])
        mapping = btcpp_node_for(spec.type, spec.params)
        if mapping is not None:
            return mapping.btcpp, btcpp_attributes(mapping, node_type, spec.params)
        self._used[spec.type] = node_type
        return spec.type, {k: port_text(node_type.declared(k), v) for k, v in spec.params.items() if v is not None}

    def behaviours(self, root: Any) -> list[Any]:
        """Each node's py_trees behaviour, in uid order (the builder makes one behaviour per node, in order)."""
        found = []
        for node in self.nodes:
            behaviour = root
            for index in node.path:
                behaviour = behaviour.children[index]
            found.append(behaviour)
        return found


class StatusTracker:
    """Follows a running tree's statuses in BT.CPP's terms; call ``update`` after every tick."""

    def __init__(self, instance: TreeInstance):
        self.instance = instance
        self.status = [BtStatus.IDLE] * len(instance.nodes)
        self.ended_with = [BtStatus.IDLE] * len(instance.nodes)
        self._root: Any = None
        self._behaviours: list[Any] = []
        self._end_rank = {uid: rank for rank, uid in enumerate(instance.end_order)}

    def update(self, root: Any) -> list[tuple[int, BtStatus]]:
        """The transitions since the last call, ``(uid, new status)``, as BT.CPP would log them: nodes that
        start in tree order, nodes that finish children first, and a finished node that runs again
        passing through IDLE (BT.CPP resets a node before ticking it anew)."""
        if root is not self._root:
            self._root, self._behaviours = root, self.instance.behaviours(root)
        now = [bt_status(b.status) for b in self._behaviours]
        starts: list[tuple[int, BtStatus]] = []
        ends: list[tuple[int, BtStatus]] = []
        for index, (was, new) in enumerate(zip(self.status, now, strict=True)):
            if was == new:
                continue
            uid = index + 1
            if was in (BtStatus.SUCCESS, BtStatus.FAILURE) and new != BtStatus.IDLE:
                ends.append((uid, BtStatus.IDLE))
            (starts if new == BtStatus.RUNNING else ends).append((uid, new))
        ends.sort(key=lambda t: self._end_rank[t[0]])
        for uid, new in (*starts, *ends):
            if new in (BtStatus.SUCCESS, BtStatus.FAILURE):
                self.ended_with[uid - 1] = new
        self.status = now
        return _ordered(starts, ends)

    def groot_buffer(self) -> bytes:
        """Groot2's status buffer: ``uid`` (uint16 LE) and status (uint8) per node; an idle node that has
        run reports ``10 + how it ended``."""
        out = bytearray()
        for index, status in enumerate(self.status):
            code = int(status)
            if status == BtStatus.IDLE and self.ended_with[index] != BtStatus.IDLE:
                code = IDLE_AFTER + int(self.ended_with[index])
            out += (index + 1).to_bytes(2, "little") + bytes((code,))
        return bytes(out)


def _ordered(starts: list[tuple[int, BtStatus]], ends: list[tuple[int, BtStatus]]) -> list[tuple[int, BtStatus]]:
    """Resets (to IDLE) before the starts they precede, then the starts, then what finished."""
    resets = [t for t in ends if t[1] == BtStatus.IDLE and any(s[0] == t[0] for s in starts)]
    rest = [t for t in ends if t not in resets]
    return [*resets, *starts, *rest]
