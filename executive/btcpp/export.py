"""Write a handlebt tree as BehaviorTree.CPP v4 XML that Groot2 opens (``handlebt export``).

Use ``export_tree`` on a tree file: every tree file and included subtree becomes its own
``<BehaviorTree>`` (Groot2's free edition shows 20 nodes per tree), an ``include:`` a ``<SubTree>``
whose ``with:`` values are its port remappings (``_autoremap``: handlebt subtrees share the
blackboard), a subtree's ``${parameter}`` the blackboard port ``{parameter}``, and a
``<TreeNodesModel>`` declares every handlebt node the tree uses with its ports, from the registry.
The tree's scene, sensors, blackboard and faults, which BT.CPP has no place for, travel in a ``<handlebt>``
element that BT.CPP ignores and ``importer`` reads back.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from handlebt.executive.btcpp.vocabulary import (
    BTCPP_FORMAT,
    TreeInterface,
    btcpp_attributes,
    btcpp_node_for,
    btcpp_switch,
    port_text,
    port_type,
)
from handlebt.executive.core.diagnostics import Diagnostic, InputError
from handlebt.executive.core.params import BLACKBOARD_REF, REQUIRED, SUBSTITUTION, Param
from handlebt.executive.core.registry import NodeType, Registry, default_registry
from handlebt.executive.core.tree_loader import SceneValidator, load_tree
from handlebt.executive.core.yaml_source import YNode, load_yaml_file

MODEL_TAGS = {"leaf": "Action", "composite": "Control", "decorator": "Decorator"}
METADATA_TAG = "handlebt"
TREE_SETTINGS = ("scene", "sensors", "blackboard", "faults")


@dataclass(kw_only=True)
class _TreeFile(TreeInterface):
    """One YAML file on its way to a ``<BehaviorTree>``."""

    path: Path
    doc: YNode
    element: ET.Element | None = None


class _Exporter:
    def __init__(self, registry: Registry):
        self.registry = registry
        self.files: dict[Path, _TreeFile] = {}
        self.used: dict[str, NodeType] = {}
        self.errors: list[Diagnostic] = []

    def tree_file(self, path: Path, display: str) -> _TreeFile:
        path = path.resolve()
        if path in self.files:
            return self.files[path]
        doc = load_yaml_file(path, display)
        if doc is None:  # the tree was validated before it is exported: an empty file is a bug here
            raise InputError.at(display, "an empty file is not a tree")
        name = doc.value["name"].value if "name" in doc.value else path.stem
        taken = {f.id for f in self.files.values()}
        tree_id, n = name, 2
        while tree_id in taken:
            tree_id, n = f"{name}-{n}", n + 1
        parameters = doc.value["parameters"].plain() if "parameters" in doc.value else {}
        inputs = doc.value["inputs"].plain() if "inputs" in doc.value else []
        entry = _TreeFile(id=tree_id, parameters=parameters or {}, inputs=inputs or [], path=path, doc=doc)
        self.files[path] = entry
        entry.element = self.behaviour_tree(entry, display)
        return entry

    def behaviour_tree(self, entry: _TreeFile, display: str) -> ET.Element:
        element = ET.Element("BehaviorTree", {"ID": entry.id})
        if "description" in entry.doc.value:
            element.set("_description", entry.doc.value["description"].value)
        element.append(self.node(entry.doc.value["root"], entry, display))
        return element

    # -- nodes -------------------------------------------------------------------------------------

    def node(self, ynode: YNode, entry: _TreeFile, display: str) -> ET.Element:
        ((type_name, body),) = ynode.value.items()
        if type_name == "include":
            return self.subtree(body, entry, display)
        node_type = self.registry[type_name]
        fields = {"children": body} if body.is_list else (body.value if body.is_map else {})
        written = {k: v for k, v in fields.items() if k not in ("child", "children", "name")}
        values = {p.name: p.default for p in node_type.params if not p.required}
        values.update({k: self.value(v, entry) for k, v in written.items()})
        mapping = btcpp_node_for(type_name, values)
        if type_name == "switch":  # BT.CPP's SwitchN: one port per case
            element = ET.Element(*btcpp_switch(self.value(written["variable"], entry), values["cases"]))
        elif mapping is not None:
            element = ET.Element(mapping.btcpp, btcpp_attributes(mapping, node_type, values))
        else:
            self.used[type_name] = node_type
            element = ET.Element(type_name)
            for key, value in written.items():
                element.set(key, port_text(node_type.declared(key), self.value(value, entry)))
        if "name" in fields and fields["name"].value is not None:
            element.attrib = {"name": str(fields["name"].value), **element.attrib}
        children = [fields["child"]] if "child" in fields else fields["children"].value if "children" in fields else []
        for child in children:
            element.append(self.node(child, entry, display))
        return element

    def value(self, ynode: YNode, entry: _TreeFile) -> Any:
        """A written value with ``${parameter}`` as BT.CPP's ``{parameter}`` (a port of the subtree)."""
        value = ynode.plain()
        if isinstance(value, str) and "${" in value:
            whole = SUBSTITUTION.fullmatch(value)
            if whole is None:
                self.errors.append(Diagnostic(ynode.loc, f"{value!r} builds a string from a parameter; "
                                                         "BehaviorTree.CPP ports cannot: pass the whole value "
                                                         "as the parameter"))
                return value
            return "{" + whole.group(1) + "}"
        if isinstance(value, str) and BLACKBOARD_REF.match(value) and value[1:-1] in entry.parameters:
            self.errors.append(Diagnostic(ynode.loc, f"{value} reads the blackboard key {value[1:-1]!r}, which this "
                                                     "file also declares as a parameter; in BehaviorTree.CPP both "
                                                     "are the same port: rename one"))
        return value

    def subtree(self, body: YNode, entry: _TreeFile, display: str) -> ET.Element:
        target = body.value if isinstance(body.value, str) else body.value["file"].value
        given = body.value["with"].value if body.is_map and "with" in body.value else {}
        included = self.tree_file(entry.path.parent / target, str(Path(display).parent / target))
        element = ET.Element("SubTree", {"ID": included.id, "_autoremap": "true"})
        for key, value in given.items():
            element.set(key, port_text(None, self.value(value, entry)))
        return element

    # -- the model ---------------------------------------------------------------------------------

    def models(self) -> ET.Element:
        model = ET.Element("TreeNodesModel")
        model.extend(entry.model() for entry in self.files.values())
        for name in sorted(self.used):
            node_type = self.used[name]
            declared = ET.SubElement(model, MODEL_TAGS[node_type.kind], {"ID": name})
            for param in node_type.params:
                declared.append(port_model(param))
        return model


def port_model(param: Param) -> ET.Element:
    """A parameter as a ``<input_port>`` / ``<output_port>`` of the node's model, for Groot2's editor."""
    element = ET.Element(f"{'output' if param.direction == 'out' else 'input'}_port",
                         {"name": param.name, "type": "BT::Any" if param.direction == "out" else port_type(param)})
    if param.default is not REQUIRED and param.default is not None:
        element.set("default", port_text(param, param.default))
    element.text = param.description + (f" ({param.unit})" if param.unit else "")
    return element


def export_tree(path: str | Path, registry: Registry | None = None,
                scene_validator: SceneValidator | None = None, sensors_validator: SceneValidator | None = None) -> str:
    """The tree file at ``path`` as BT.CPP v4 XML.

    Raises ``InputError`` if the tree is invalid, or says something BT.CPP's ports cannot.
    """
    registry = registry or default_registry()
    path = Path(path)
    # every problem, located, before anything is written
    load_tree(path, registry, scene_validator, sensors_validator=sensors_validator)
    exporter = _Exporter(registry)
    main = exporter.tree_file(path, str(path))
    if exporter.errors:
        raise InputError(exporter.errors)
    root = ET.Element("root", {"BTCPP_format": BTCPP_FORMAT, "main_tree_to_execute": main.id})
    settings = {key: main.doc.value[key].plain() for key in TREE_SETTINGS if key in main.doc.value}
    if settings:
        metadata = ET.SubElement(root, METADATA_TAG, {"tree": main.id})
        for key, value in settings.items():
            ET.SubElement(metadata, key).text = json.dumps(value)
    for entry in exporter.files.values():
        if entry.element is not None:  # each file's element is made as it is first read
            root.append(entry.element)
    root.append(exporter.models())
    ET.indent(root, space="  ")
    header = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    return header + ET.tostring(root, encoding="unicode") + "\n"
