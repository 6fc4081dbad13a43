"""Read BehaviorTree.CPP v4 XML (as Groot2 saves it) into handlebt tree files (``handlebt import``).

Use ``import_tree`` on an XML file: the main ``<BehaviorTree>`` becomes the tree file, every
other one it reaches through ``<SubTree>`` a subtree file under ``subtrees/`` beside it. BT.CPP's
built-ins become handlebt's (``vocabulary``), any other ID must be a handlebt
node; every problem is reported as ``file:line:col`` like a bad YAML tree, all at once.
"""

from __future__ import annotations

import json
import re
import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from handlebt.executive.btcpp.export import METADATA_TAG, TREE_SETTINGS
from handlebt.executive.btcpp.vocabulary import (
    BTCPP_FORMAT,
    BTCPP_TIME_NODES,
    BUILTINS,
    NOT_EXPRESSIBLE,
    RESERVED_ATTRIBUTES,
    TreeInterface,
    handlebt_node_for,
    port_value,
)
from handlebt.executive.core.diagnostics import Diagnostic, InputError, Location, suggestion
from handlebt.executive.core.params import BLACKBOARD_REF
from handlebt.executive.core.registry import NodeType, Registry, default_registry
from handlebt.executive.core.tree_loader import SceneValidator, file_safe
from handlebt.executive.core.yaml_source import YNode

MAX_XML_BYTES = 2 * 1024 * 1024
GENERIC_TAGS = ("Action", "Condition", "Control", "Decorator")
SWITCH_TAG = re.compile(r"Switch[2-6]")  # BT.CPP's SwitchN, read as `switch`
SUBTREES_FOLDER = "subtrees"


@dataclass
class XmlElement:
    """An XML element with where it starts (expat's positions, 1-based here)."""

    tag: str
    attributes: dict[str, str]
    loc: Location
    children: list[XmlElement] = field(default_factory=list)
    text: str = ""


def parse_xml(text: str, display: str) -> XmlElement:
    """The document's root element, every element located; InputError on malformed XML."""
    parser = xml.parsers.expat.ParserCreate()
    stack: list[XmlElement] = []
    top: list[XmlElement] = []

    def start(tag: str, attributes: dict[str, str]) -> None:
        element = XmlElement(tag, dict(attributes),
                             Location(display, parser.CurrentLineNumber, parser.CurrentColumnNumber + 1))
        (stack[-1].children if stack else top).append(element)
        stack.append(element)

    def end(tag: str) -> None:
        stack.pop()

    def characters(data: str) -> None:
        if stack:
            stack[-1].text += data

    def no_entities(*args: Any) -> None:
        raise InputError.at(display, "XML entity declarations are not allowed in a tree file",
                            parser.CurrentLineNumber, parser.CurrentColumnNumber + 1)

    parser.StartElementHandler, parser.EndElementHandler = start, end
    parser.CharacterDataHandler = characters
    parser.EntityDeclHandler = no_entities
    try:
        parser.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        raise InputError.at(display, f"not well-formed XML: {xml.parsers.expat.ErrorString(exc.code)}",
                            exc.lineno, exc.offset + 1) from None
    return top[0]


@dataclass(kw_only=True)
class _Tree(TreeInterface):
    """One ``<BehaviorTree>`` on its way to a YAML file."""

    element: XmlElement
    file: Path


@dataclass
class ImportedTree:
    """What ``import_tree`` made: the YAML text of each file (the main tree's first), and notes."""

    files: dict[Path, str]
    notes: list[str]

    @property
    def main(self) -> Path:
        return next(iter(self.files))


class _Importer:
    def __init__(self, registry: Registry, display: str, main: str | None,
                 scene_validator: SceneValidator | None = None):
        self.registry = registry
        self.scene_validator = scene_validator
        self.display = display
        self.main = main
        self.errors: list[Diagnostic] = []
        self.notes: list[str] = []

    def error(self, loc: Location, message: str) -> None:
        self.errors.append(Diagnostic(loc, message))

    def document(self, root: XmlElement, output: Path) -> ImportedTree:
        if root.tag != "root":
            raise InputError(Diagnostic(root.loc, f"expected BehaviorTree.CPP's <root> element, found <{root.tag}>"))
        version = root.attributes.get("BTCPP_format", BTCPP_FORMAT)
        if version != BTCPP_FORMAT:
            raise InputError(Diagnostic(root.loc, f"BTCPP_format=\"{version}\": handlebt reads BehaviorTree.CPP "
                                                  f"v4 XML (BTCPP_format=\"4\"); Groot2 converts older files"))
        trees: dict[str, XmlElement] = {}
        models: dict[str, XmlElement] = {}
        settings: dict[str, Any] = {}
        for element in root.children:
            if element.tag == "BehaviorTree":
                tree_id = element.attributes.get("ID")
                if not tree_id:
                    self.error(element.loc, "<BehaviorTree> without an ID; expected ID=\"name\"")
                elif tree_id in trees:
                    self.error(element.loc, f"a second <BehaviorTree ID=\"{tree_id}\"> (the first is at "
                                            f"line {trees[tree_id].loc.line})")
                else:
                    trees[tree_id] = element
            elif element.tag == "TreeNodesModel":
                models.update({m.attributes["ID"]: m for m in element.children
                               if m.tag == "SubTree" and "ID" in m.attributes})
            elif element.tag == METADATA_TAG:
                settings = self.settings(element)
            elif element.tag == "include":
                self.error(element.loc, "<include> of another XML file: handlebt reads one file; save the "
                                        "project as one file (or import each and include the YAML)")
        main_id = self.main or root.attributes.get("main_tree_to_execute") or _only_unused(trees)
        if main_id is None:
            raise InputError(Diagnostic(root.loc, f"{len(trees)} <BehaviorTree>s, no main_tree_to_execute, and "
                                                  "not one of them alone is no other's SubTree; say which is the "
                                                  "main tree (main_tree_to_execute=\"ID\" on <root>, or --main ID)"))
        if main_id not in trees:
            raise InputError(Diagnostic(root.loc, f"main_tree_to_execute=\"{main_id}\" names no <BehaviorTree>"
                                                  f"{suggestion(main_id, trees)}; the file has: "
                                                  f"{', '.join(trees) or 'none'}"))
        self.trees = {tree_id: self.tree(tree_id, element, models.get(tree_id), output, tree_id == main_id)
                      for tree_id, element in trees.items()}
        order = self.reachable(main_id)
        unused = [tree_id for tree_id in trees if tree_id not in order]
        if unused:
            self.notes.append(f"not imported (no SubTree of the main tree uses them): {', '.join(unused)}")
        files = {}
        for tree_id in order:
            tree = self.trees[tree_id]
            doc = self.yaml_document(tree, settings if tree_id == main_id else {})
            files[tree.file] = doc
        if self.errors:
            raise InputError(self.errors)
        return ImportedTree({path: _dump(doc, self.display) for path, doc in files.items()}, self.notes)

    def settings(self, element: XmlElement) -> dict[str, Any]:
        found = {}
        for child in element.children:
            if child.tag not in TREE_SETTINGS:
                self.error(child.loc, f"unknown tree setting <{child.tag}>; expected one of {', '.join(TREE_SETTINGS)}")
                continue
            try:
                found[child.tag] = json.loads(child.text)
            except json.JSONDecodeError as exc:
                self.error(child.loc, f"<{child.tag}> is not JSON: {exc.msg}")
                continue
            if child.tag == "scene" and self.scene_validator is not None:
                if isinstance(found["scene"], dict):
                    self.errors.extend(self.scene_validator(_located(found["scene"], child.loc)))
                else:
                    self.error(child.loc, "<scene> must hold a JSON object such as {\"preset\": \"drawer\"}")
        return found

    def tree(self, tree_id: str, element: XmlElement, model: XmlElement | None, output: Path, main: bool) -> _Tree:
        file = output if main else output.parent / SUBTREES_FOLDER / f"{file_safe(tree_id)}.yaml"
        tree = _Tree(id=tree_id, element=element, file=file)
        for port in model.children if model is not None else []:
            name = port.attributes.get("name")
            if port.tag != "input_port" or not name:
                continue
            try:
                tree.add_port(name, port.attributes.get("default"))
            except ValueError as exc:
                self.error(port.loc, f"default of {name!r}: {exc}")
        return tree

    def reachable(self, main_id: str) -> list[str]:
        order: list[str] = []

        def visit(element: XmlElement, path: tuple[str, ...]) -> None:
            if element.tag == "SubTree":
                target = element.attributes.get("ID")
                if target in path:
                    cycle = " → ".join((*path[path.index(target):], target))
                    self.error(element.loc, f"SubTree cycle: {cycle} (a tree cannot contain itself)")
                    return
                if target in self.trees and target not in order:
                    order.append(target)
                    visit(self.trees[target].element, (*path, target))
            for child in element.children:
                visit(child, path)

        order.append(main_id)
        visit(self.trees[main_id].element, (main_id,))
        return order

    # -- one tree ----------------------------------------------------------------------------------

    def yaml_document(self, tree: _Tree, settings: dict[str, Any]) -> dict[str, Any]:
        doc: dict[str, Any] = {"name": tree.id}
        if "_description" in tree.element.attributes:
            doc["description"] = tree.element.attributes["_description"]
        doc.update(settings)
        if tree.parameters:
            doc["parameters"] = tree.parameters
        if tree.inputs:
            doc["inputs"] = _FlowList(tree.inputs)
        nodes = tree.element.children
        if len(nodes) != 1:
            self.error(tree.element.loc, f"<BehaviorTree ID=\"{tree.id}\"> has {len(nodes)} top nodes; expected one")
            return doc
        doc["root"] = self.node(nodes[0], tree)
        return doc

    def node(self, element: XmlElement, tree: _Tree) -> dict[str, Any]:
        tag = element.tag
        if tag in GENERIC_TAGS and "ID" in element.attributes:
            tag = element.attributes["ID"]
        if tag == "SubTree":
            return self.include(element, tree)
        attributes = {k: v for k, v in element.attributes.items() if k != "ID" or element.tag not in GENERIC_TAGS}
        if SWITCH_TAG.fullmatch(tag):
            return self.switch(element, tree)
        type_name, ports, node_type, implied = self.node_type(tag, attributes, element)
        if node_type is None:
            for child in element.children:  # report what is wrong inside, too
                self.node(child, tree)
            return {}
        params: dict[str, Any] = {}
        if attributes.get("name") not in (None, "", tag):
            params["name"] = attributes["name"]
        params.update(implied)
        for port, text in attributes.items():
            if port in RESERVED_ATTRIBUTES or port in ports.get("__fixed__", ()):
                continue
            if port.startswith("_"):
                self.error(element.loc, f"{port}: handlebt has no pre- or post-condition scripts; "
                                        "express the condition with a `condition` node")
                continue
            name = ports.get(port, port)
            param = node_type.param(name)
            if param is None or name == "name":
                known = [p.name for p in node_type.params]
                self.error(element.loc, f"unknown port {port!r} of {tag}{suggestion(port, known)}; "
                                        f"expected: {', '.join(known) or 'none'}")
                continue
            value = self.port(param, text, ports.get("__scale__", {}).get(port), tree, element)
            if value is not _BAD:
                params[name] = value
        return self.children(type_name, node_type, params, element, tree)

    def switch(self, element: XmlElement, tree: _Tree) -> dict[str, Any]:
        """BT.CPP's SwitchN as handlebt's ``switch``: its ``variable``, its ``case_1`` ... ``case_N``."""
        count = int(element.tag.removeprefix("Switch"))
        node_type = self.registry["switch"]
        attributes = element.attributes
        params: dict[str, Any] = {}
        if attributes.get("name") not in (None, "", element.tag):
            params["name"] = attributes["name"]
        expected = {"variable", *(f"case_{i + 1}" for i in range(count))}
        for port in attributes:
            if port not in expected and port not in RESERVED_ATTRIBUTES:
                self.error(element.loc, f"unknown port {port!r} of {element.tag}; expected: variable, case_1 ... "
                                        f"case_{count}")
        missing = sorted(expected - set(attributes))
        if missing:
            self.error(element.loc, f"{element.tag} needs {', '.join(missing)}")
            return {}
        variable = self.port(node_type.declared("variable"), attributes["variable"], None, tree, element)
        if variable is _BAD:
            return {}
        params["variable"] = variable
        params["cases"] = [yaml.safe_load(attributes[f"case_{i + 1}"]) if attributes[f"case_{i + 1}"].strip() else ""
                           for i in range(count)]
        if len(element.children) != count + 1:
            self.error(element.loc, f"{element.tag} needs {count + 1} children (one per case, then the default), "
                                    f"found {len(element.children)}")
            return {}
        return {"switch": {**params, "children": [self.node(k, tree) for k in element.children]}}

    def node_type(self, tag: str, attributes: dict[str, str], element: XmlElement
                  ) -> tuple[str, dict[str, Any], NodeType | None, dict[str, Any]]:
        """The handlebt type an element is, how its ports are named (``__fixed__``: ports to skip,
        ``__scale__``: a factor for a port's value), and the parameters its BT.CPP type implies."""
        if tag in BTCPP_TIME_NODES:
            type_name, param = BTCPP_TIME_NODES[tag]
            return type_name, {"msec": param, "__scale__": {"msec": 0.001}}, self.registry.get(type_name), {}
        if tag == "SequenceWithMemory":
            self.notes.append(f"{element.loc}: SequenceWithMemory read as `sequence` (memory: true): after a failure "
                              "handlebt's sequence starts again from its first child, BT.CPP's resumes at the "
                              "failed one")
            return "sequence", {}, self.registry.get("sequence"), {}
        if any(m.btcpp == tag for m in BUILTINS):
            mapping = handlebt_node_for(tag, attributes)
            if mapping is None:
                self.error(element.loc, f"{tag} with {_ports_text(attributes)}: handlebt's parallel fails on the first "
                                        "failure and succeeds when all (success_count=\"-1\") or one "
                                        "(success_count=\"1\") child has; expected failure_count=\"1\"")
                return tag, {}, None, {}
            built_in = self.registry[mapping.handlebt]
            ports: dict[str, Any] = {port: param for param, port in mapping.ports}
            ports["__fixed__"] = tuple(port for port, _ in mapping.fixed)
            implied = {name: value for name, value in mapping.when if built_in.declared(name).default != value}
            return mapping.handlebt, ports, built_in, implied
        if tag in NOT_EXPRESSIBLE:
            self.error(element.loc, f"BehaviorTree.CPP's {tag} has no handlebt equivalent: {NOT_EXPRESSIBLE[tag]}")
            return tag, {}, None, {}
        node_type = self.registry.get(tag)
        if node_type is None:
            known = [*self.registry.names(), *(m.btcpp for m in BUILTINS)]
            self.error(element.loc, f"unknown node ID {tag!r}{suggestion(tag, known)}; expected a handlebt node "
                                    "(`handlebt nodes` lists them) or a BehaviorTree.CPP built-in handlebt reads "
                                    "(docs: Groot2 and BehaviorTree.CPP)")
        return tag, {}, node_type, {}

    def port(self, param: Any, text: str, scale: float | None, tree: _Tree, element: XmlElement) -> Any:
        if BLACKBOARD_REF.match(text) and text[1:-1] in tree.parameters:
            return "${" + text[1:-1] + "}"
        try:
            value = port_value(param, text)
            if scale is not None:
                if not isinstance(value, int | float) or isinstance(value, bool):
                    raise ValueError(f"expected a number of milliseconds, got {text!r}")
                value = round(value * scale, 6)
        except ValueError as exc:
            self.error(element.loc, f"{param.name}: {exc}")
            return _BAD
        _, problem = param.check(value)
        if problem:
            self.error(element.loc, problem)
            return _BAD
        return value

    def children(self, type_name: str, node_type: NodeType, params: dict[str, Any], element: XmlElement,
                 tree: _Tree) -> dict[str, Any]:
        kids = element.children
        if node_type.kind == "leaf":
            if kids:
                self.error(kids[0].loc, f"{element.tag} is a leaf and takes no children")
            return {type_name: _Flow(params)}
        if node_type.kind == "decorator":
            if len(kids) != 1:
                self.error(element.loc, f"{element.tag} is a decorator and needs exactly one child, found {len(kids)}")
                return {}
            return {type_name: {**params, "child": self.node(kids[0], tree)}}
        if not kids:
            self.error(element.loc, f"{element.tag} is a control node and needs at least one child")
            return {}
        return {type_name: {**params, "children": [self.node(k, tree) for k in kids]}}

    def include(self, element: XmlElement, tree: _Tree) -> dict[str, Any]:
        target = element.attributes.get("ID")
        if target not in self.trees:
            self.error(element.loc, f"<SubTree ID=\"{target}\"> names no <BehaviorTree> in this file"
                                    f"{suggestion(str(target), self.trees)}")
            return {}
        included = self.trees[target]
        given: dict[str, Any] = {}
        for port, text in element.attributes.items():
            if port in RESERVED_ATTRIBUTES:
                continue
            if port not in included.parameters and port not in included.inputs:
                known = [*included.parameters, *included.inputs]
                self.error(element.loc, f"SubTree {target!r} has no port {port!r}{suggestion(port, known)}; its "
                                        f"<TreeNodesModel> declares: {', '.join(known) or 'none'}")
                continue
            if port in included.inputs:
                if text != "{" + port + "}":
                    self.error(element.loc, f"{port}=\"{text}\": handlebt subtrees share the blackboard, so an "
                                            f"input is read under its own name; expected {port}=\"{{{port}}}\" "
                                            "or no remapping")
                continue
            if BLACKBOARD_REF.match(text) and text[1:-1] in tree.parameters:
                given[port] = "${" + text[1:-1] + "}"
            else:
                try:
                    given[port] = port_value(None, text)
                except ValueError as exc:
                    self.error(element.loc, f"{port}: {exc}")
        relative = (f"{SUBTREES_FOLDER}/" if tree.file.parent != included.file.parent else "") + included.file.name
        return {"include": {"file": relative, "with": _Flow(given)} if given else relative}


_BAD = object()


class _Flow(dict):
    """A mapping written on one line, as the shipped trees write a leaf's parameters."""


class _FlowList(list):
    """A list written on one line (a subtree's ``inputs``)."""


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_Flow, lambda dumper, data: dumper.represent_mapping(
    "tag:yaml.org,2002:map", data.items(), flow_style=True))
_Dumper.add_representer(_FlowList, lambda dumper, data: dumper.represent_sequence(
    "tag:yaml.org,2002:seq", data, flow_style=True))


def _dump(doc: dict[str, Any], source: str) -> str:
    text = yaml.dump(doc, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=110, default_flow_style=False)
    return f"# Imported from {Path(source).name} (BehaviorTree.CPP v4 XML) by `handlebt import`.\n{text}"


def _located(value: Any, loc: Location) -> YNode:
    """A plain value as a YAML node, every part of it located at ``loc`` (for the validators)."""
    if isinstance(value, dict):
        return YNode({k: _located(v, loc) for k, v in value.items()}, loc, dict.fromkeys(value, loc))
    if isinstance(value, list):
        return YNode([_located(v, loc) for v in value], loc)
    return YNode(value, loc)


def _only_unused(trees: dict[str, XmlElement]) -> str | None:
    """The one tree no other includes as a SubTree (the main tree, when a file does not say), or None."""
    used = set()
    stack = list(trees.values())
    while stack:
        element = stack.pop()
        if element.tag == "SubTree":
            used.add(element.attributes.get("ID"))
        stack.extend(element.children)
    roots = [tree_id for tree_id in trees if tree_id not in used]
    return roots[0] if len(roots) == 1 else None


def _ports_text(attributes: dict[str, str]) -> str:
    ports = {k: v for k, v in attributes.items() if k not in RESERVED_ATTRIBUTES}
    return " ".join(f"{k}=\"{v}\"" for k, v in ports.items()) or "no ports"


def import_tree(path: str | Path, output: str | Path | None = None, registry: Registry | None = None,
                main: str | None = None, scene_validator: SceneValidator | None = None) -> ImportedTree:
    """The handlebt tree files an XML file stands for (not yet written); InputError listing every problem.

    ``output``: the main tree's file (default: the XML's name with ``.yaml``); subtrees go to
    ``subtrees/`` beside it. ``main``: the main tree's ID (default: ``main_tree_to_execute``, else the
    one tree no other uses as a SubTree).
    """
    path = Path(path)
    display = str(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError.at(display, f"cannot read: {exc.strerror}", line=0) from None
    if len(data) > MAX_XML_BYTES:
        raise InputError.at(display, f"file is {len(data)} bytes; tree files are at most {MAX_XML_BYTES}")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError.at(display, f"not UTF-8 text (byte {exc.start})") from None
    root = parse_xml(text, display)
    importer = _Importer(registry or default_registry(), display, main, scene_validator)
    return importer.document(root, Path(output) if output is not None else path.with_suffix(".yaml"))
