"""Load a tree file into a validated ``TreeSpec``, reporting every problem at once.

Use ``load_tree`` before building or running anything: it resolves ``include:``s, substitutes
subtree parameters (``${name}``), checks every node against the registry and raises one
``InputError`` listing every problem as ``file:line:col: message``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from handlebt.executive.core.data_flow import check_data_flow
from handlebt.executive.core.diagnostics import Diagnostic, InputError, Location, suggestion
from handlebt.executive.core.faults import no_faults, validate_faults
from handlebt.executive.core.params import SUBSTITUTION, as_blackboard_ref
from handlebt.executive.core.registry import NodeType, Registry, default_registry
from handlebt.executive.core.yaml_source import YNode, load_yaml_file, load_yaml_text

TREE_KEYS = ("name", "description", "scene", "sensors", "blackboard", "faults", "parameters", "inputs", "root")
SUBTREE_KEYS = ("name", "description", "parameters", "inputs", "root")
MAX_INCLUDE_DEPTH = 16
BLACKBOARD_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
NODE_FORM = "a node is a one-key mapping `type: {parameters}` (or `include: FILE`)"

SceneValidator = Callable[[YNode], list[Diagnostic]]


@dataclass(frozen=True)
class SubtreeUse:
    """Where a node came from when it is the root of an included subtree file: the subtree's name,
    its file and the ``with:`` values it was given (as written, after the includer's own substitutions)."""

    name: str
    file: Path
    given: dict[str, Any]


@dataclass
class NodeSpec:
    """One validated node: its type, display name, parameter values and children.

    ``included`` lists the subtree files whose root this node is, outermost first (empty for a node
    written in place): BehaviorTree.CPP's exports and logs draw each of them as a ``SubTree``.
    """

    type: str
    name: str
    params: dict[str, Any]
    children: list[NodeSpec]
    loc: Location
    included: tuple[SubtreeUse, ...] = ()


@dataclass
class TreeSpec:
    """A validated tree file, ready to build."""

    name: str
    path: Path
    root: NodeSpec
    scene: dict[str, Any] = field(default_factory=dict)
    blackboard: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    faults: dict[str, Any] = field(default_factory=no_faults)
    overrides: dict[str, str] = field(default_factory=dict)
    """The tree's parameters as they were set when it was loaded (``--set name=value``), as written."""
    sensors: dict[str, Any] = field(default_factory=dict)
    """The tree's ``sensors:`` block as written (the world's sensor model; empty: the world's default)."""


@dataclass
class _FileScope:
    path: Path
    substitutions: dict[str, YNode]
    chain: tuple[Path, ...]


def _kind_of(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "null"
    return f"{type(value).__name__} {value!r}"


class _Loader:
    def __init__(self, registry: Registry, scene_validator: SceneValidator | None,
                 sensors_validator: SceneValidator | None = None):
        self.registry = registry
        self.scene_validator = scene_validator
        self.sensors_validator = sensors_validator
        self.errors: list[Diagnostic] = []

    def error(self, loc: Location, message: str) -> None:
        self.errors.append(Diagnostic(loc, message))

    # -- files -------------------------------------------------------------------------------

    def load(self, path: Path, display: str, overrides: dict[str, YNode] | None = None) -> TreeSpec | None:
        doc = load_yaml_file(path, display)
        if doc is None:
            raise InputError.at(display, "empty file: expected a tree with at least `root:`")
        if not doc.is_map:
            raise InputError(Diagnostic(doc.loc, f"a tree file is a mapping with {', '.join(TREE_KEYS)}; "
                                                 f"found {_kind_of(doc.value)}"))
        self._check_keys(doc, TREE_KEYS, "tree file")
        substitutions = self._parameters(doc, overrides or {})
        scope = _FileScope(path.resolve(), substitutions, (path.resolve(),))
        root = self._root(doc, scope)
        name = self._string(doc, "name", path.stem)
        description = self._string(doc, "description", "")
        scene = self._world_block(doc, "scene", "{preset: drawer}", self.scene_validator)
        sensors = self._world_block(doc, "sensors", "{profile: ideal}", self.sensors_validator)
        blackboard = self._blackboard(doc)
        faults = no_faults()
        if "faults" in doc.value:
            faults, problems = validate_faults(doc.value["faults"])
            self.errors.extend(problems)
        inputs = self._inputs(doc)
        if root is not None and not self.errors:
            self.errors.extend(check_data_flow(root, self.registry, [*blackboard, *inputs]))
        if self.errors or root is None:
            return None
        return TreeSpec(name, path, root, scene, blackboard, description, faults, sensors=sensors)

    def _check_keys(self, doc: YNode, allowed: tuple[str, ...], what: str) -> None:
        for key in doc.value:
            if key not in allowed:
                self.error(doc.key_locs[key], f"unknown key {key!r} in a {what}{suggestion(key, allowed)}; "
                                              f"expected one of {', '.join(allowed)}")

    def _inputs(self, doc: YNode) -> list[str]:
        """``inputs:``: blackboard keys a (sub)tree expects someone else to have written before it runs."""
        if "inputs" not in doc.value:
            return []
        node = doc.value["inputs"]
        if not node.is_list or not all(isinstance(item.value, str) for item in node.value):
            self.error(node.loc, "`inputs` must be a list of blackboard keys, e.g. [handle]")
            return []
        return [item.value for item in node.value]

    def _root(self, doc: YNode, scope: _FileScope) -> NodeSpec | None:
        if "root" not in doc.value:
            self.error(doc.loc, "missing `root:` (the tree's top node)")
            return None
        return self.node(doc.value["root"], scope)

    def _string(self, doc: YNode, key: str, default: str) -> str:
        if key not in doc.value:
            return default
        value = doc.value[key]
        if not isinstance(value.value, str):
            self.error(value.loc, f"`{key}` must be a string, found {_kind_of(value.value)}")
            return default
        return value.value

    def _parameters(self, doc: YNode, given: dict[str, YNode]) -> dict[str, YNode]:
        declared: dict[str, YNode] = {}
        if "parameters" in doc.value:
            params = doc.value["parameters"]
            if not params.is_map:
                self.error(params.loc, "`parameters` must map each parameter name to its default value")
            else:
                declared = dict(params.value)
        for key, value in given.items():
            if key not in declared:
                hint = suggestion(key, declared)
                known = ", ".join(declared) or "none"
                what = "parameter" if value.loc.line == 0 else "subtree parameter"
                self.error(value.loc, f"unknown {what} {key!r}{hint}; this tree declares: {known}")
        return {**declared, **{k: v for k, v in given.items() if k in declared}}

    def _world_block(self, doc: YNode, key: str, example: str, validator: SceneValidator | None) -> dict[str, Any]:
        """A block the world reads (``scene:``, ``sensors:``), checked by the world's validator where there is one."""
        if key not in doc.value:
            return {}
        block = doc.value[key]
        if not block.is_map:
            self.error(block.loc, f"`{key}` must be a mapping such as {example}, found {_kind_of(block.value)}")
            return {}
        if validator is not None:
            self.errors.extend(validator(block))
        values: dict[str, Any] = block.plain()
        return values

    def _blackboard(self, doc: YNode) -> dict[str, Any]:
        if "blackboard" not in doc.value:
            return {}
        board = doc.value["blackboard"]
        if not board.is_map:
            self.error(board.loc, f"`blackboard` must map keys to initial values, found {_kind_of(board.value)}")
            return {}
        for key in board.value:
            if not BLACKBOARD_KEY.match(key):
                self.error(board.key_locs[key], f"blackboard key {key!r} must be an identifier "
                                                "(letters, digits, underscores)")
        values: dict[str, Any] = board.plain()
        return values

    # -- nodes -------------------------------------------------------------------------------

    def node(self, ynode: YNode, scope: _FileScope) -> NodeSpec | None:
        if not ynode.is_map:
            self.error(ynode.loc, f"expected a node, found {_kind_of(ynode.value)}: {NODE_FORM}")
            return None
        if len(ynode.value) != 1:
            keys = ", ".join(ynode.value) or "none"
            self.error(ynode.loc, f"a node must have exactly one key, found {len(ynode.value)} ({keys}): "
                                  f"{NODE_FORM}; put parameters inside the type's mapping")
            return None
        ((type_name, body),) = ynode.value.items()
        type_loc = ynode.key_locs[type_name]
        if type_name == "include":
            return self._include(body, type_loc, scope)
        node_type = self.registry.get(type_name)
        if node_type is None:
            self.error(type_loc, f"unknown node type {type_name!r}{suggestion(type_name, self.registry.names())}; "
                                 "`handlebt nodes` lists them all")
            self._check_nested(body, scope)
            return None
        if body.value is None:
            fields: dict[str, YNode] = {}
            key_locs: dict[str, Location] = {}
        elif body.is_list and node_type.kind == "composite":
            fields, key_locs = {"children": body}, {"children": body.loc}
        elif body.is_map:
            fields, key_locs = body.value, body.key_locs
        else:
            self.error(body.loc, f"the parameters of {type_name!r} must be a mapping, found {_kind_of(body.value)}")
            return None

        children = self._children(node_type, fields, key_locs, type_loc, scope)
        params: dict[str, Any] = {}
        ok = True
        for key, value in fields.items():
            if key in ("children", "child"):
                continue
            param = node_type.param(key)
            if param is None:
                names = [p.name for p in node_type.all_params]
                self.error(key_locs[key], f"unknown parameter {key!r} for {type_name!r}{suggestion(key, names)}; "
                                          f"expected: {', '.join(names)}")
                ok = False
                continue
            substituted = self.substitute(value, scope)
            if substituted is None:
                ok = False
                continue
            checked, problem = param.check(substituted.plain())
            if problem:
                self.error(substituted.loc, problem)
                ok = False
            else:
                params[key] = checked
        for param in node_type.all_params:
            if param.name not in params and param.name not in fields:
                if param.required:
                    self.error(type_loc, f"{type_name!r} is missing required parameter {param.name!r} "
                                         f"({param.expected()})")
                    ok = False
                else:  # a default may itself name a blackboard key, e.g. "{handle}"
                    params[param.name] = as_blackboard_ref(param.default) or param.default
        if ok and node_type.check is not None:
            problem = node_type.check(params)
            if problem:
                self.error(type_loc, f"{type_name}: {problem}")
                ok = False
        if ok and children is not None and node_type.check_children is not None:
            problem = node_type.check_children(params, len(children))
            if problem:
                self.error(key_locs.get("children", type_loc), f"{type_name}: {problem}")
                ok = False
        if not ok or children is None:
            return None
        label = params.pop("name") or type_name
        return NodeSpec(type_name, label, params, children, type_loc)

    def _check_nested(self, body: YNode, scope: _FileScope) -> None:
        """Report problems inside the children of a node that could not be checked itself."""
        nested: list[YNode] = []
        if body.is_list:
            nested = body.value
        elif body.is_map:
            if "child" in body.value:
                nested.append(body.value["child"])
            if "children" in body.value and body.value["children"].is_list:
                nested.extend(body.value["children"].value)
        for child in nested:
            self.node(child, scope)

    def _children(self, node_type: NodeType, fields: dict[str, YNode], key_locs: dict[str, Location],
                  type_loc: Location, scope: _FileScope) -> list[NodeSpec] | None:
        kind = node_type.kind
        wrong = {"composite": "child", "decorator": "children", "leaf": None}[kind]
        for key in ("children", "child"):
            if key in fields and (key == wrong or kind == "leaf"):
                correct = {"composite": "`children:` (a list)", "decorator": "`child:` (one node)"}.get(kind)
                fix = f"; use {correct}" if correct else f"; {node_type.name!r} is a leaf and takes no children"
                self.error(key_locs[key], f"{node_type.name!r} does not take `{key}:`{fix}")
                return None
        if kind == "leaf":
            return []
        if kind == "decorator":
            if "child" not in fields:
                self.error(type_loc, f"{node_type.name!r} is a decorator and needs `child:` (one node)")
                return None
            child = self.node(fields["child"], scope)
            return None if child is None else [child]
        if "children" not in fields:
            self.error(type_loc, f"{node_type.name!r} is a composite and needs `children:` (a list of nodes)")
            return None
        listed = fields["children"]
        if not listed.is_list or not listed.value:
            self.error(listed.loc, f"`children` of {node_type.name!r} must be a non-empty list of nodes, "
                                   f"found {_kind_of(listed.value) if not listed.is_list else 'an empty list'}")
            return None
        built = [self.node(child, scope) for child in listed.value]
        kept = [b for b in built if b is not None]
        return kept if len(kept) == len(built) else None

    def substitute(self, value: YNode, scope: _FileScope) -> YNode | None:
        """Replace ``${name}`` with the subtree parameter's value; ``None`` on an unknown name."""
        if value.is_map:
            out = {}
            for key, item in value.value.items():
                new = self.substitute(item, scope)
                if new is None:
                    return None
                out[key] = new
            return YNode(out, value.loc, value.key_locs)
        if value.is_list:
            items = [self.substitute(item, scope) for item in value.value]
            return None if any(i is None for i in items) else YNode(items, value.loc)
        if not isinstance(value.value, str) or "${" not in value.value:
            return value
        names = SUBSTITUTION.findall(value.value)
        for name in names:
            if name not in scope.substitutions:
                known = ", ".join(scope.substitutions) or "none declared"
                self.error(value.loc, f"unknown parameter ${{{name}}}{suggestion(name, scope.substitutions)}; "
                                      f"this file's `parameters:`: {known}")
                return None
        whole = SUBSTITUTION.fullmatch(value.value)
        if whole:
            return scope.substitutions[whole.group(1)]
        text = SUBSTITUTION.sub(lambda m: str(scope.substitutions[m.group(1)].plain()), value.value)
        return YNode(text, value.loc)

    def _include(self, body: YNode, loc: Location, scope: _FileScope) -> NodeSpec | None:
        given: dict[str, YNode] = {}
        if isinstance(body.value, str):
            target = body.value
        elif body.is_map and "file" in body.value:
            for key in body.value:
                if key not in ("file", "with"):
                    hint = suggestion(key, ["file", "with"])
                    self.error(body.key_locs[key], f"unknown key {key!r} in include{hint}; "
                                                   "expected `file:` and optional `with:`")
            target = body.value["file"].value
            if "with" in body.value:
                with_node = body.value["with"]
                if not with_node.is_map:
                    self.error(with_node.loc, "`with:` must map subtree parameters to values")
                    return None
                for key, value in with_node.value.items():
                    substituted = self.substitute(value, scope)
                    if substituted is None:
                        return None
                    given[key] = substituted
            if not isinstance(target, str):
                self.error(body.value["file"].loc, "`file:` must be a path to a YAML subtree")
                return None
        else:
            self.error(body.loc, "include takes a path (`include: subtrees/x.yaml`) or "
                                 "`{file: PATH, with: {parameter: value}}`")
            return None
        path = (scope.path.parent / target).resolve()
        display = str(Path(loc.file).parent / target)
        if path in scope.chain:
            cycle = " → ".join(p.name for p in (*scope.chain, path))
            self.error(loc, f"include cycle: {cycle}")
            return None
        if len(scope.chain) > MAX_INCLUDE_DEPTH:
            self.error(loc, f"includes nested deeper than {MAX_INCLUDE_DEPTH} files")
            return None
        if not path.is_file():
            self.error(body.loc, f"included file not found: {target} (looked for {path})")
            return None
        try:
            doc = load_yaml_file(path, display)
        except InputError as exc:
            self.errors.extend(exc.diagnostics)
            return None
        if doc is None or not doc.is_map:
            self.error(doc.loc if doc else Location(display),
                       "a subtree file is a mapping with `root:` (and optional `name`, `parameters`)")
            return None
        self._check_keys(doc, SUBTREE_KEYS, "subtree file")
        substitutions = self._parameters(doc, given)
        root = self._root(doc, _FileScope(path, substitutions, (*scope.chain, path)))
        if root is not None:
            use = SubtreeUse(self._string(doc, "name", path.stem), path, {k: v.plain() for k, v in given.items()})
            root.included = (use, *root.included)
        return root


def file_safe(name: str) -> str:
    """A tree's (or subtree's) name as a file name: letters, digits, ``-``, ``_`` and ``.``, the rest ``_``."""
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name) or "tree"


def parameter_override(name: str, text: str) -> YNode:
    """A tree parameter set from outside the file (``handlebt.load_tree(set=...)``, ``--set name=value``), its value
    read as YAML; its problems are located at ``set NAME``."""
    where = Location(f"set {name}", 0)
    node = load_yaml_text(text, f"set {name}") if text.strip() else None
    if node is None:
        return YNode(None, where)
    if node.is_map or node.is_list:
        raise InputError(Diagnostic(where, "expected a single value (a number, string or boolean)"))
    return YNode(node.value, where)


def load_tree(
    path: str | Path,
    registry: Registry | None = None,
    scene_validator: SceneValidator | None = None,
    overrides: dict[str, str] | None = None,
    sensors_validator: SceneValidator | None = None,
) -> TreeSpec:
    """Load and validate a tree file; raise ``InputError`` listing every problem.

    ``overrides`` set the tree's own ``parameters:`` (values as written after ``--set name=``); the
    validators check its ``scene:`` and ``sensors:`` blocks (without them any mapping is taken).
    """
    path = Path(path)
    loader = _Loader(registry or default_registry(), scene_validator, sensors_validator)
    given = {name: parameter_override(name, text) for name, text in (overrides or {}).items()}
    spec = loader.load(path, str(path), given)
    if loader.errors or spec is None:
        raise InputError(loader.errors or [Diagnostic(Location(str(path)), "invalid tree")])
    spec.overrides = dict(overrides or {})
    return spec
