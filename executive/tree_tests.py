"""Tree tests without physics: run a tree with its nodes replaced by scripted leaves, and check what happened.

Use it for a tree's recovery logic (``handlebt test FILE...``). A test file names a tree, and each of
its tests replaces nodes (leaves by name or type, glob patterns allowed; a composite only when named
exactly; the first matching rule wins, as in BehaviorTree.CPP's substitution rules) with leaves that
return a stated sequence of statuses (one a tick, counted across every time the node runs, the last
repeated), may fail with a typed reason, and may write blackboard values; then states the root's
status, the nodes that must and must not have run, and blackboard values at the end::

    tree: ../../trees/subtrees/attempt_grasp.yaml   # relative to this file
    with: {model: null}                              # the tree's parameters (optional)
    blackboard: {handle: {class: horizontal_bar}}   # initial values (optional)
    tests:
      - name: a missed grasp is let go of, and the attempt fails with the reason
        replace:
          verify: {returns: [FAILURE], failure: missed}
          "*": {returns: [SUCCESS]}                  # every other node
        expect:
          status: FAILURE
          ran: [release, retreat]
          blackboard: {failure.reason: missed}

Nothing touches a world: a node left unreplaced that needs the robot fails with ``internal_error``.
"""

from __future__ import annotations

import fnmatch
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from py_trees.common import Status

from handlebt.executive.core.behaviour import Action
from handlebt.executive.core.diagnostics import Diagnostic, InputError
from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.params import Param, check_block
from handlebt.executive.core.registry import NodeType, Registry, default_registry
from handlebt.executive.core.runner import run_episode
from handlebt.executive.core.tree_loader import NodeSpec, TreeSpec, load_tree
from handlebt.executive.core.yaml_source import YNode, load_yaml_file

STATUSES = ("SUCCESS", "FAILURE", "RUNNING")
MAX_SIM_TIME = 60.0

RULE_FIELDS = {p.name: p for p in (
    Param("returns", "any", "Statuses to return, one a tick (SUCCESS, FAILURE, RUNNING); the last repeats.",
          blackboard=False),
    Param("failure", "str", "The typed reason a FAILURE carries.", "scripted", blackboard=False),
    Param("writes", "mapping", "Blackboard values the leaf writes when it starts.", None, blackboard=False,
          nullable=True),
)}
EXPECT_FIELDS = {p.name: p for p in (
    Param("status", "str", "The root's status at the end.", None, choices=("SUCCESS", "FAILURE"),
          blackboard=False, nullable=True),
    Param("ran", "any", "Names or types (glob patterns) of nodes that must have run.", None, blackboard=False,
          nullable=True),
    Param("not_ran", "any", "Names or types (glob patterns) of nodes that must not have run.", None,
          blackboard=False, nullable=True),
    Param("blackboard", "mapping", "Blackboard values at the end (dotted keys read into mappings).", None,
          blackboard=False, nullable=True),
)}


@dataclass
class Rule:
    pattern: str
    returns: list[str]
    failure: str
    writes: dict[str, Any]


@dataclass
class TreeTest:
    name: str
    rules: list[Rule]
    expect: dict[str, Any]


@dataclass
class TreeTestFile:
    path: Path
    tree: TreeSpec
    blackboard: dict[str, Any]
    tests: list[TreeTest]


@dataclass
class TreeTestResult:
    """One test's result: ``problems`` is empty when it passed."""

    file: Path
    name: str
    problems: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def passed(self) -> bool:
        return not self.problems


class ScriptedLeaf(Action):
    """A stand-in for a replaced node: returns its scripted statuses, one a tick, across every time it
    runs (``[FAILURE, SUCCESS]`` fails the first time and succeeds the next)."""

    def __init__(self, name: str, params: dict[str, Any], ctx: Any, replaces: str):
        super().__init__(name, params, ctx)
        self.replaces = replaces
        self.ticks = 0

    def start(self) -> None:
        for key, value in (self.params["writes"] or {}).items():
            self.ctx.blackboard.set(key, value)

    def step(self) -> Status:
        returns = self.params["returns"]
        status = returns[min(self.ticks, len(returns) - 1)]
        self.ticks += 1
        if status == "FAILURE":
            return self.fail(self.params["failure"], "scripted by a tree test")
        return Status.SUCCESS if status == "SUCCESS" else Status.RUNNING


def _scripted_type(replaces: str) -> NodeType:
    def build(ctx: Any, label: str, values: dict[str, Any], children: list[Any]) -> Any:
        return ScriptedLeaf(label, values, ctx, replaces)

    return NodeType(f"scripted:{replaces}", "leaf", tuple(RULE_FIELDS.values()), build, "A scripted leaf.", "testing")


def _matches(spec: NodeSpec, pattern: str) -> bool:
    """A leaf matches a rule by name or type, glob patterns allowed; a composite or decorator only when the
    rule names it exactly (so ``"*"`` stands for every other leaf, not for the whole tree)."""
    if spec.children:
        return pattern in (spec.name, spec.type)
    return fnmatch.fnmatchcase(spec.name, pattern) or fnmatch.fnmatchcase(spec.type, pattern)


def _replaced(spec: NodeSpec, rules: list[Rule], types: dict[str, NodeType]) -> NodeSpec:
    for rule in rules:
        if _matches(spec, rule.pattern):
            scripted = types.setdefault(spec.type, _scripted_type(spec.type))
            return NodeSpec(scripted.name, spec.name, {"returns": rule.returns, "failure": rule.failure,
                                                       "writes": rule.writes}, [], spec.loc, spec.included)
    return NodeSpec(spec.type, spec.name, spec.params, [_replaced(c, rules, types) for c in spec.children], spec.loc,
                    spec.included)


class _TestWorld:
    """No physics: time passes, nothing else."""

    control_dt = 1 / 60

    def step(self) -> None:
        pass

    def close(self) -> None:
        pass


class _Watch(Observer):
    def __init__(self) -> None:
        self.ran: set[str] = set()
        self.blackboard: dict[str, Any] = {}

    def tick(self, info: TickInfo) -> None:
        for node in info.tree.root.iterate():
            if node.status != Status.INVALID:
                self.ran.add(node.name)
                self.ran.add(node.replaces if isinstance(node, ScriptedLeaf) else node.node_type)  # type: ignore[attr-defined]
        self.blackboard = dict(info.ctx.blackboard.items())


def _lookup(values: dict[str, Any], dotted: str) -> Any:
    value: Any = values
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            raise KeyError(dotted)
        value = value[part]
    return value


def run_test(file: TreeTestFile, test: TreeTest) -> TreeTestResult:
    """Run one test of a file; its outcome says what differed from what it expected."""
    started = time.perf_counter()
    types: dict[str, NodeType] = {}
    root = _replaced(file.tree.root, test.rules, types)
    registry = Registry([*default_registry(), *types.values()])
    tree = TreeSpec(file.tree.name, file.tree.path, root, blackboard={**file.tree.blackboard, **file.blackboard})
    watch = _Watch()
    result = run_episode(tree, 0, lambda scene, seed: _TestWorld(), observers=(watch,),
                         max_sim_time=MAX_SIM_TIME, registry=registry)
    problems, expect = [], test.expect
    if expect.get("status") and result.status != expect["status"]:
        reason = f" ({result.failure.get('reason')} at {result.failure.get('node')!r})" if result.failure else ""
        problems.append(f"the root ended {result.status}{reason}, expected {expect['status']}")
    for pattern in expect.get("ran") or []:
        if not fnmatch.filter(watch.ran, pattern):
            problems.append(f"nothing matching {pattern!r} ran")
    for pattern in expect.get("not_ran") or []:
        if fnmatch.filter(watch.ran, pattern):
            problems.append(f"{', '.join(sorted(fnmatch.filter(watch.ran, pattern)))} ran, expected not to")
    for key, wanted in (expect.get("blackboard") or {}).items():
        try:
            actual = _lookup(watch.blackboard, key)
        except KeyError:
            problems.append(f"blackboard {key} is not set, expected {wanted!r}")
            continue
        if actual != wanted:
            problems.append(f"blackboard {key} is {actual!r}, expected {wanted!r}")
    return TreeTestResult(file.path, test.name, problems, round(time.perf_counter() - started, 3))


# -- reading test files ----------------------------------------------------------------------------

FILE_KEYS = ("tree", "with", "blackboard", "tests")


def run_tree_tests(path: str | Path) -> list[TreeTestResult]:
    """Every test of a tree test file, run without physics (``handlebt test FILE`` prints them); InputError,
    with every located problem, when the file or the tree it names is invalid."""
    file = load_test_file(path)
    return [run_test(file, test) for test in file.tests]


def load_test_file(path: str | Path) -> TreeTestFile:
    """Read and check a test file, and load the tree it names; InputError with every problem, located."""
    path = Path(path)
    doc = load_yaml_file(path, str(path))
    if doc is None or not doc.is_map:
        raise InputError.at(str(path), "a tree test file is a mapping with tree: and tests:")
    problems = [Diagnostic(doc.key_locs[k], f"unknown key {k!r}; expected: {', '.join(FILE_KEYS)}")
                for k in doc.value if k not in FILE_KEYS]
    for key in ("tree", "tests"):
        if key not in doc.value:
            problems.append(Diagnostic(doc.loc, f"missing `{key}`"))
    if problems:
        raise InputError(problems)
    tree_node = doc.value["tree"]
    if not isinstance(tree_node.value, str):
        raise InputError(Diagnostic(tree_node.loc, "tree: expected the path of a tree file, relative to this file"))
    given = doc.value.get("with")
    overrides = {}
    if given is not None:
        if not given.is_map:
            raise InputError(Diagnostic(given.loc, "with: expected a mapping of the tree's parameters"))
        overrides = {k: yaml.safe_dump(v.plain()).strip().removesuffix("...").strip() for k, v in given.value.items()}
    tree = load_tree(path.parent / tree_node.value, overrides=overrides)
    board = doc.value.get("blackboard")
    if board is not None and not board.is_map:
        raise InputError(Diagnostic(board.loc, "blackboard: expected a mapping of initial values"))
    tests_node = doc.value["tests"]
    if not tests_node.is_list or not tests_node.value:
        raise InputError(Diagnostic(tests_node.loc, "tests: expected a list of tests"))
    tests = [_test(node, index, problems) for index, node in enumerate(tests_node.value)]
    if problems:
        raise InputError(problems)
    return TreeTestFile(path, tree, board.plain() if board is not None else {}, [t for t in tests if t])


def _test(node: YNode, index: int, problems: list[Diagnostic]) -> TreeTest | None:
    if not node.is_map:
        problems.append(Diagnostic(node.loc, "a test is a mapping with name:, replace: and expect:"))
        return None
    for key in node.value:
        if key not in ("name", "replace", "expect"):
            problems.append(Diagnostic(node.key_locs[key], f"unknown key {key!r}; expected: name, replace, expect"))
    name = node.value["name"].value if "name" in node.value else f"test {index + 1}"
    rules = []
    replace = node.value.get("replace")
    if replace is not None:
        if not replace.is_map:
            problems.append(Diagnostic(replace.loc, "replace: expected a mapping of node names or types to rules"))
        else:
            for pattern, body in replace.value.items():
                rules.extend(_rule(pattern, body, problems))
    expect: dict[str, Any] = {}
    if "expect" in node.value:
        body = node.value["expect"]
        if not body.is_map:
            problems.append(Diagnostic(body.loc, "expect: expected a mapping (status, ran, not_ran, blackboard)"))
        else:
            expect, found = check_block(body, EXPECT_FIELDS, "expectation")
            problems.extend(found)
    return TreeTest(str(name), rules, expect)


def _rule(pattern: str, body: YNode, problems: list[Diagnostic]) -> list[Rule]:
    if not body.is_map:
        problems.append(Diagnostic(body.loc, "a replacement is a mapping such as {returns: [SUCCESS]}"))
        return []
    values, found = check_block(body, RULE_FIELDS, "field")
    problems.extend(found)
    returns = values.get("returns")
    if found or returns is None:
        return []
    statuses = returns if isinstance(returns, list) else [returns]
    bad = [s for s in statuses if s not in STATUSES]
    if not statuses or bad:
        problems.append(Diagnostic(body.value["returns"].loc, f"returns: expected a list of {', '.join(STATUSES)}"))
        return []
    return [Rule(str(pattern), list(statuses), values.get("failure", "scripted"), values.get("writes") or {})]


def junit_xml(outcomes: list[TreeTestResult]) -> str:
    """The outcomes as JUnit XML, one test suite per file (what CI systems read)."""
    suites = ET.Element("testsuites")
    for path in dict.fromkeys(o.file for o in outcomes):
        mine = [o for o in outcomes if o.file == path]
        suite = ET.SubElement(suites, "testsuite", name=str(path), tests=str(len(mine)),
                              failures=str(sum(not o.passed for o in mine)))
        for outcome in mine:
            case = ET.SubElement(suite, "testcase", classname=path.stem, name=outcome.name, time=str(outcome.seconds))
            if not outcome.passed:
                ET.SubElement(case, "failure", message=outcome.problems[0]).text = "\n".join(outcome.problems)
    return ET.tostring(suites, encoding="unicode")
