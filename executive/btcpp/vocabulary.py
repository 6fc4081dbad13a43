"""Which handlebt node is which BehaviorTree.CPP node, how a value is written as a port, what statuses are.

Use ``BUILTINS`` (through ``btcpp_node_for`` and ``handlebt_node_for``) wherever a tree
crosses between the two formats: the exporter, the importer, the replay log and the live publisher
all read this one table. A handlebt node that has no BT.CPP twin with the same semantics is written
under its own name and declared in the XML's ``<TreeNodesModel>``.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

import yaml
from py_trees.common import Status

from handlebt.executive.core.params import BLACKBOARD_REF, BlackboardRef, Param

BTCPP_FORMAT = "4"


class BtStatus(IntEnum):
    """BehaviorTree.CPP's ``NodeStatus``, as its logs and Groot2's protocol number them."""

    IDLE = 0
    RUNNING = 1
    SUCCESS = 2
    FAILURE = 3
    SKIPPED = 4


IDLE_AFTER = 10
"""Groot2's status buffer writes an idle node that has run as ``10 + the status it ended with``."""


def bt_status(status: Status) -> BtStatus:
    """A py_trees status as BT.CPP's (py_trees' INVALID, not yet run or reset, is BT.CPP's IDLE)."""
    return {Status.RUNNING: BtStatus.RUNNING, Status.SUCCESS: BtStatus.SUCCESS,
            Status.FAILURE: BtStatus.FAILURE}.get(status, BtStatus.IDLE)


@dataclass(frozen=True)
class BuiltinMapping:
    """A handlebt built-in written as one of BT.CPP's own nodes.

    ``when``: the handlebt parameter values this mapping stands for (``sequence`` with ``memory:
    true`` is BT.CPP's ``Sequence``); ``ports``: handlebt parameter → BT.CPP port; ``fixed``: BT.CPP
    ports the mapping sets (and, read back, must find).
    """

    handlebt: str
    btcpp: str
    ports: tuple[tuple[str, str], ...] = ()
    when: tuple[tuple[str, Any], ...] = ()
    fixed: tuple[tuple[str, str], ...] = ()
    scalar_values: bool = False
    """Only when every mapped value is a single value or a "{key}" (BT.CPP ports hold text)."""

    def port(self, param: str) -> str | None:
        return dict(self.ports).get(param)

    def param(self, port: str) -> str | None:
        return {p: h for h, p in self.ports}.get(port)


BUILTINS: tuple[BuiltinMapping, ...] = (
    # py_trees' memory sequence resumes a RUNNING child and restarts after a failure: BT.CPP's Sequence.
    # (BT.CPP's SequenceWithMemory does not restart after a failure; see the docs, Groot2 and BehaviorTree.CPP.)
    BuiltinMapping("sequence", "Sequence", when=(("memory", True),)),
    BuiltinMapping("sequence", "ReactiveSequence", when=(("memory", False),)),
    BuiltinMapping("selector", "Fallback", when=(("memory", True),)),
    BuiltinMapping("selector", "ReactiveFallback", when=(("memory", False),)),
    BuiltinMapping("parallel", "Parallel", when=(("policy", "success_on_all"), ("synchronise", True)),
                   fixed=(("success_count", "-1"), ("failure_count", "1"))),
    BuiltinMapping("parallel", "Parallel", when=(("policy", "success_on_one"),),
                   fixed=(("success_count", "1"), ("failure_count", "1"))),
    BuiltinMapping("retry", "RetryUntilSuccessful", ports=(("attempts", "num_attempts"),)),
    BuiltinMapping("repeat", "Repeat", ports=(("times", "num_cycles"),)),
    BuiltinMapping("inverter", "Inverter"),
    BuiltinMapping("failure_is_success", "ForceSuccess"),
    BuiltinMapping("success_is_failure", "ForceFailure"),
    BuiltinMapping("success", "AlwaysSuccess"),
    BuiltinMapping("failure", "AlwaysFailure"),
    BuiltinMapping("set_blackboard", "SetBlackboard", ports=(("key", "output_key"), ("value", "value")),
                   scalar_values=True),
)

BTCPP_DEFAULTS: dict[tuple[str, str], str] = {
    ("Parallel", "success_count"): "-1",
    ("Parallel", "failure_count"): "1",
    ("RetryUntilSuccessful", "num_attempts"): "1",
    ("Repeat", "num_cycles"): "1",
}
"""What BT.CPP assumes for a built-in's port left out of the XML."""

BTCPP_TIME_NODES = {"Timeout": ("timeout", "duration"), "Sleep": ("wait", "duration")}
"""BT.CPP nodes counting wall-clock milliseconds, read as handlebt's nodes counting (simulation) seconds."""

NOT_EXPRESSIBLE = {
    "Delay": "handlebt has no delayed start; put a `wait` before the child in a `sequence`",
    "KeepRunningUntilFailure": "use `repeat` with times: -1",
    "RunOnce": "handlebt has no run-once decorator",
    "Precondition": "use a `selector` over a `condition`",
    "IfThenElse": "use a `selector` over a `sequence` [condition, then] and the else branch",
    "WhileDoElse": "use a `selector` over a `sequence` [condition, do] and the else branch",
    "Script": "handlebt has no scripting language; use `set_blackboard`",
    "ScriptCondition": "handlebt has no scripting language; use `condition` (key, op, value)",
    "ParallelAll": "use `parallel` (any failure fails it)",
    "AsyncSequence": "use `sequence`",
    "AsyncFallback": "use `selector`",
    "ReactiveRepeat": "use `repeat`",
    "LoopInt": "use `for_each` over a blackboard list",
    "LoopDouble": "use `for_each` over a blackboard list",
    "LoopString": "use `for_each` over a blackboard list",
    "LoopBool": "use `for_each` over a blackboard list",
    "UnsetBlackboard": "handlebt has no node that erases a key; write null with `set_blackboard`",
    "WasEntryUpdated": "handlebt has no entry-update check",
    "SkipUnlessUpdated": "handlebt has no entry-update check",
    "WaitValueUpdate": "handlebt has no entry-update check",
    "EntryUpdated": "handlebt has no entry-update check",
    "AlwaysRunning": "use `running`",
    "PopFromQueue": "use `for_each` over a blackboard list",
    "QueueSize": "use `condition` on the list",
    "ManualSelector": "handlebt has no manual selector",
    "SubTreePlus": "use SubTree with _autoremap (handlebt subtrees share the blackboard)",
}
"""BT.CPP built-ins handlebt cannot read, each with how the same thing is said in handlebt."""

RESERVED_ATTRIBUTES = ("name", "ID", "_uid", "_fullpath", "_autoremap", "_description")
"""Attributes of a BT.CPP element that are not ports (and that handlebt understands)."""


def btcpp_node_for(type_name: str, values: dict[str, Any]) -> BuiltinMapping | None:
    """The BT.CPP built-in that means this handlebt node with these parameter values, or None.

    ``values``: the node's parameters, defaults included; a value still to be substituted
    (``${name}``) matches nothing, since what it will be is not known yet.
    """
    for mapping in BUILTINS:
        if mapping.handlebt != type_name:
            continue
        if any(values.get(key) != wanted for key, wanted in mapping.when):
            continue
        if mapping.scalar_values and not all(_single(values.get(param)) for param, _ in mapping.ports):
            continue
        if type_name == "set_blackboard" and "." in str(values.get("key", "")):
            continue  # a dotted key writes into a mapping; BT.CPP's keys are flat
        return mapping
    return None


def btcpp_attributes(mapping: BuiltinMapping, node_type: Any, values: dict[str, Any]) -> dict[str, str]:
    """The BT.CPP ports of a mapped built-in, every one written (BT.CPP's defaults differ from handlebt's)."""
    attributes = dict(mapping.fixed)
    for param, port in mapping.ports:
        attributes[port] = port_text(node_type.param(param), values[param])
    if mapping.handlebt == "set_blackboard":  # BT.CPP names the key plainly, not as "{key}"
        attributes["output_key"] = str(values["key"])
    return attributes


def handlebt_node_for(tag: str, attributes: dict[str, str]) -> BuiltinMapping | None:
    """The handlebt built-in a BT.CPP built-in element stands for (its fixed ports decide), or None."""
    for mapping in BUILTINS:
        if mapping.btcpp != tag:
            continue
        if all(attributes.get(port, BTCPP_DEFAULTS.get((tag, port))) == value for port, value in mapping.fixed):
            return mapping
    return None


def is_btcpp_builtin(tag: str) -> bool:
    return (any(m.btcpp == tag for m in BUILTINS) or tag in BTCPP_TIME_NODES or tag in NOT_EXPRESSIBLE
            or tag in SWITCH_TAGS)


SWITCH_TAGS = tuple(f"Switch{n}" for n in range(2, 7))
"""BT.CPP's switches, handlebt's ``switch`` with two to six cases."""


def btcpp_switch(variable: Any, cases: list[Any]) -> tuple[str, dict[str, str]]:
    """A ``switch`` as BT.CPP's SwitchN: its tag and ports (``variable``, ``case_1`` ... ``case_N``)."""
    ports = {"variable": port_text(None, variable)}
    ports.update({f"case_{i + 1}": port_text(None, case) for i, case in enumerate(cases)})
    return f"Switch{len(cases)}", ports


def _single(value: Any) -> bool:
    return value is None or isinstance(value, str | int | float | bool | BlackboardRef)


@dataclass
class TreeInterface:
    """What a tree file declares to whoever includes it, as BT.CPP's ``<SubTree>`` model says it: each
    parameter is a port with a default, each of its ``inputs`` (blackboard keys it reads) a port without.

    Use ``model`` when writing XML and ``add_port`` when reading it, so both directions say it alike.
    """

    id: str
    parameters: dict[str, Any] = field(default_factory=dict)
    inputs: list[str] = field(default_factory=list)

    def model(self) -> ET.Element:
        element = ET.Element("SubTree", {"ID": self.id})
        for name, default in self.parameters.items():
            ET.SubElement(element, "input_port", {"name": name, "default": port_text(None, default)}).text = "parameter"
        for name in self.inputs:
            ET.SubElement(element, "input_port", {"name": name}).text = INPUT_PORT
        return element

    def add_port(self, name: str, default: str | None) -> None:
        """Read one ``<input_port>`` of the model back (ValueError if its default cannot be read)."""
        if default is None:
            self.inputs.append(name)
        else:
            self.parameters[name] = port_value(None, default)


INPUT_PORT = "blackboard input, written before this subtree runs"


# -- values as port text ---------------------------------------------------------------------------

PORT_TYPES = {"float": "double", "int": "int", "bool": "bool", "str": "std::string", "vec3": "std::vector<double>"}
"""handlebt parameter types as the C++ types Groot2 shows; the others are ``BT::Any``."""


def port_type(param: Param) -> str:
    return PORT_TYPES.get(param.type, "BT::Any")


def port_text(param: Param | None, value: Any) -> str:
    """A parameter's value as a BT.CPP port's text (``param`` None: a subtree parameter, type unknown).

    A blackboard reference stays ``{key}``; an output names its key, so it is written ``{key}``; a
    number, a boolean or null as YAML writes it; a list or mapping as JSON; a string as itself, quoted
    only where it would read back as something else.
    """
    if isinstance(value, BlackboardRef) or (isinstance(value, str) and BLACKBOARD_REF.match(value)):
        return str(value)
    if param is not None and param.direction == "out" and isinstance(value, str):
        return "{" + value + "}"
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else json.dumps(value)
    if isinstance(value, str):
        if param is not None and param.type == "str":
            return value
        return value if _reads_back_as(value) == value else json.dumps(value)
    return json.dumps(value)


def port_value(param: Param | None, text: str) -> Any:
    """The value a port's text stands for (the inverse of ``port_text``); ValueError if it cannot be read."""
    if BLACKBOARD_REF.match(text):
        return text[1:-1] if param is not None and param.direction == "out" else text
    kind = "any" if param is None else param.type
    if kind == "float":
        return float(text)
    if kind == "int":
        return int(text)
    if kind == "bool":
        lowered = text.strip().lower()
        if lowered in ("true", "1"):
            return True
        if lowered in ("false", "0"):
            return False
        raise ValueError(f"expected true or false, got {text!r}")
    if kind == "str":
        return None if text == "null" and param is not None and param.nullable else text
    return _reads_back_as(text)


def _reads_back_as(text: str) -> Any:
    try:
        return yaml.safe_load(text) if text.strip() else text
    except yaml.YAMLError as exc:
        raise ValueError(f"cannot read {text!r} as a value: {exc.problem or exc}") from None  # type: ignore[attr-defined]
