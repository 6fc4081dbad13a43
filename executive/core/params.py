"""Declared parameters: one declaration drives validation, listings (``handlebt nodes``) and the schema.

Use ``Param`` next to a node's code to say what it takes; the loader calls
``Param.check`` on what the tree wrote, and behaviours call it again at tick time for values
that come from the blackboard (``"{key}"``).

Layers that may not import the engine (the simulator's scenes, the models' files) declare their
fields as dataclass fields whose ``metadata`` holds the same facts under plain keys (see
``params_of``); the engine reads them into ``Param`` s, so those declarations too drive
validation, listings and the schema.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from handlebt.executive.core.diagnostics import Diagnostic, InputError, Location, suggestion
from handlebt.executive.core.yaml_source import YNode, load_yaml_text

REQUIRED = object()
"""Marks a parameter that has no default and must be written in the tree."""

BLACKBOARD_REF = re.compile(r"^\{([A-Za-z_][A-Za-z0-9_]*(?:[./][A-Za-z0-9_]+)*)\}$")
SUBSTITUTION = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)\}")
"""``${name}``: a tree's or subtree's parameter, replaced when the file is loaded (see the tree format)."""

TYPES = ("float", "int", "bool", "str", "vec3", "matrix3", "mapping", "any")


@dataclass(frozen=True)
class BlackboardRef:
    """A parameter value written as ``"{key}"``: read from the blackboard when the node runs."""

    key: str

    def __str__(self) -> str:
        return "{" + self.key + "}"


def as_blackboard_ref(value: Any) -> BlackboardRef | None:
    if isinstance(value, str):
        match = BLACKBOARD_REF.match(value)
        if match:
            return BlackboardRef(match.group(1))
    return None


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@dataclass(frozen=True)
class Param:
    """One parameter of a node type.

    ``type`` is one of ``float``, ``int``, ``bool``, ``str``, ``vec3`` (three floats), ``matrix3``
    (3×3 floats), ``mapping`` or ``any``. ``minimum``/``maximum`` bound numbers (inclusive; each item
    of a vec3 or matrix3, each value of a mapping with ``values``), ``choices`` lists the allowed
    values; a mapping may restrict its ``keys`` and give its values' type (``values``: ``float`` or
    ``int``). ``blackboard`` says whether ``"{key}"`` may stand in for the value. ``drawn`` is the
    range a seed draws the value from when it is not written (scene parameters), for the docs.
    ``direction`` says whether the node reads the value (``in``; as ``"{key}"`` it reads that blackboard
    key) or writes to the blackboard key the value names (``out``); ``value_type`` names what the
    blackboard value is (``detections``, ``handle``, ``grasp``, ...), for data-flow checks and docs.
    """

    name: str
    type: str
    description: str
    default: Any = REQUIRED
    unit: str | None = None
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[Any, ...] | None = None
    blackboard: bool = True
    nullable: bool = False
    keys: tuple[str, ...] | None = None
    values: str | None = None
    drawn: tuple[float, float] | None = None
    direction: str = "in"
    value_type: str | None = None
    used_when: tuple[str, Any] | None = None
    """(other parameter, value): the node uses this one only when the other has that value."""

    def __post_init__(self) -> None:
        if self.type not in TYPES:
            raise ValueError(f"parameter {self.name!r}: unknown type {self.type!r}")
        if self.direction not in ("in", "out"):
            raise ValueError(f"parameter {self.name!r}: direction must be in or out, not {self.direction!r}")
        if self.direction == "out" and self.type != "str":
            raise ValueError(f"parameter {self.name!r}: an output's value is the blackboard key it writes (a str)")
        if self.values not in (None, "float", "int"):
            raise ValueError(f"parameter {self.name!r}: mapping values must be float or int, not {self.values!r}")

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def expected(self) -> str:
        """Say in words what this parameter accepts."""
        if self.choices is not None:
            text = "one of " + ", ".join(repr(c) for c in self.choices)
        else:
            text = {
                "float": "a number",
                "int": "an integer",
                "bool": "true or false",
                "str": "a string",
                "vec3": "a list of three numbers",
                "matrix3": "a 3×3 list of lists of numbers",
                "mapping": self._mapping_words(),
                "any": "any value",
            }[self.type]
            if self.minimum is not None and self.maximum is not None:
                text += f" in [{self.minimum:g}, {self.maximum:g}]"
            elif self.minimum is not None:
                text += f" ≥ {self.minimum:g}"
            elif self.maximum is not None:
                text += f" ≤ {self.maximum:g}"
        if self.unit:
            text += f" ({self.unit})"
        if self.nullable:
            text += " or null"
        return text

    def _mapping_words(self) -> str:
        if self.keys is None and self.values is None:
            return "a mapping"
        keys = f" from {', '.join(self.keys)}" if self.keys else ""
        values = {"float": " to numbers", "int": " to whole numbers", None: ""}[self.values]
        return f"a mapping{keys}{values}"

    def check(self, value: Any) -> tuple[Any, str | None]:
        """Return ``(value, None)`` with the value normalised, or ``(None, problem)``."""
        if value is None and self.nullable:
            return None, None
        ref = as_blackboard_ref(value)
        if ref is not None:
            if self.blackboard:
                return ref, None
            return None, f"{self.name} cannot come from the blackboard; expected {self.expected()}"
        if self.type == "mapping" and not isinstance(value, dict) and callable(getattr(value, "to_json", None)):
            problem = self._type_problem(value.to_json())  # a typed value (a handle): checked in its JSON form
            return (None, f"{self.name} {problem}; expected {self.expected()}") if problem else (value, None)
        problem = self._type_problem(value)
        if problem:
            return None, f"{self.name} {problem}; expected {self.expected()}"
        if self.type == "float":
            value = float(value)
        elif self.type == "vec3":
            value = [float(v) for v in value]
        elif self.type == "matrix3":
            value = [[float(v) for v in row] for row in value]
        if self.choices is not None and value not in self.choices:
            return None, f"{self.name} is {value!r}; expected {self.expected()}"
        for number in self._numbers(value):
            if _is_number(number):
                if self.minimum is not None and number < self.minimum:
                    return None, f"{self.name} is {number!r}, below the minimum; expected {self.expected()}"
                if self.maximum is not None and number > self.maximum:
                    return None, f"{self.name} is {number!r}, above the maximum; expected {self.expected()}"
        return value, None

    def _numbers(self, value: Any) -> list[Any]:
        """The numbers that ``minimum`` and ``maximum`` bound."""
        if self.type == "vec3":
            return list(value)
        if self.type == "matrix3":
            return [v for row in value for v in row]
        if self.type == "mapping":
            return list(value.values()) if self.values else []
        return [value]

    def _type_problem(self, value: Any) -> str | None:
        kind = self.type
        if kind == "any":
            return None
        if kind in ("float", "int"):
            if not _is_number(value) or (kind == "int" and not isinstance(value, int)):
                return f"is {_describe(value)}"
            if not math.isfinite(value):
                return f"is {value!r}, not a finite number"
            return None
        if kind == "bool":
            return None if isinstance(value, bool) else f"is {_describe(value)}"
        if kind == "str":
            return None if isinstance(value, str) else f"is {_describe(value)}"
        if kind == "mapping":
            if not isinstance(value, dict):
                return f"is {_describe(value)}"
            unknown = [k for k in value if self.keys is not None and k not in self.keys]
            if unknown:
                return f"has the key {unknown[0]!r}"
            for item in value.values() if self.values else ():
                if not _is_number(item) or not math.isfinite(item) or (self.values == "int" and
                                                                        not isinstance(item, int)):
                    return f"has {_describe(item)} among its values"
            return None
        if kind == "vec3":
            return _row_problem(value)
        if kind == "matrix3":
            if not isinstance(value, list) or len(value) != 3:
                return f"is {_describe(value)}"
            return next((f"has a row that {problem[3:] if problem.startswith('is ') else problem}"
                         for problem in map(_row_problem, value) if problem), None)
        raise AssertionError(kind)

    def json_schema(self, substitutable: bool = True) -> dict[str, Any]:
        """The JSON Schema of this parameter's value: a blackboard reference where one is allowed, and a
        ``${name}`` substitution anywhere in a tree file (``substitutable``; not in a model file)."""
        schema: dict[str, Any]
        if self.type == "float":
            schema = {"type": "number"}
        elif self.type == "int":
            schema = {"type": "integer"}
        elif self.type == "bool":
            schema = {"type": "boolean"}
        elif self.type == "str":
            schema = {"type": "string"}
        elif self.type in ("vec3", "matrix3"):
            schema = _array_schema(_bounded({"type": "number"}, self.minimum, self.maximum))
            if self.type == "matrix3":
                schema = _array_schema(schema)
        elif self.type == "mapping":
            schema = {"type": "object"}
            if self.values:
                item = {"type": "number" if self.values == "float" else "integer"}
                schema["additionalProperties"] = _bounded(item, self.minimum, self.maximum)
            if self.keys is not None:
                schema["propertyNames"] = {"enum": list(self.keys)}
        else:
            schema = {}
        if self.type in ("float", "int"):
            schema = _bounded(schema, self.minimum, self.maximum)
        if self.choices is not None:
            schema["enum"] = list(self.choices)
        description = self.description + (f" [{self.unit}]" if self.unit else "")
        if not self.required and _plain(self.default):
            schema["default"] = list(self.default) if isinstance(self.default, tuple) else self.default
        alternatives = [schema]
        if self.blackboard and self.type != "any":
            alternatives.append({"type": "string", "pattern": BLACKBOARD_REF.pattern})
        if self.nullable:
            alternatives.append({"type": "null"})
        if substitutable and self.type != "any" and not (self.type == "str" and self.choices is None):
            alternatives.append({"type": "string", "pattern": f"^{SUBSTITUTION.pattern}$"})
        if len(alternatives) == 1:
            return {**schema, "description": description}
        return {"description": description, "anyOf": alternatives}


def _row_problem(value: Any) -> str | None:
    """What is wrong with a list of three finite numbers, or None."""
    if not isinstance(value, list) or len(value) != 3:
        return f"is {_describe(value)}"
    for item in value:
        if not _is_number(item) or not math.isfinite(item):
            return f"has {_describe(item)} among its items"
    return None


def _bounded(schema: dict[str, Any], minimum: float | None, maximum: float | None) -> dict[str, Any]:
    if minimum is not None:
        schema["minimum"] = minimum
    if maximum is not None:
        schema["maximum"] = maximum
    return schema


def _array_schema(items: dict[str, Any]) -> dict[str, Any]:
    return {"type": "array", "items": items, "minItems": 3, "maxItems": 3}


def _plain(value: Any) -> bool:
    """Whether a default can be written into a JSON Schema as it is."""
    return value is None or isinstance(value, bool | int | float | str | list | tuple | dict)


_ANNOTATIONS = {"float": "float", "int": "int", "bool": "bool", "str": "str",
                "tuple[float, float, float]": "vec3"}


def params_of(declared: type) -> tuple[Param, ...]:
    """The parameters a dataclass declares: each field whose ``metadata`` has a ``doc``.

    The metadata keys are ``doc`` (the description), and optionally ``unit``, ``min``, ``max``,
    ``choices``, ``keys``, ``values``, ``rand`` (the range a seed draws the value from) and ``type``
    (one of ``TYPES``, where the annotation does not say: ``float``, ``int``, ``bool``, ``str``,
    ``tuple[float, float, float]``, each optionally ``| None``). A field without a default is required.
    """
    params = []
    for spec in dataclasses.fields(declared):
        meta = spec.metadata
        if "doc" not in meta:
            continue
        annotation = str(spec.type).replace(" | None", "")
        kind = meta.get("type") or _ANNOTATIONS.get(annotation)
        if kind is None:
            raise ValueError(f"{declared.__name__}.{spec.name}: say its type in metadata['type']")
        default = spec.default
        if default is dataclasses.MISSING:
            default = spec.default_factory() if spec.default_factory is not dataclasses.MISSING else REQUIRED
        choices = meta.get("choices") or None
        params.append(Param(spec.name, kind, meta["doc"], default, unit=meta.get("unit") or None,
                            minimum=meta.get("min"), maximum=meta.get("max"),
                            choices=tuple(choices) if choices is not None else None, blackboard=False,
                            nullable=str(spec.type).endswith("| None"), keys=meta.get("keys"),
                            values=meta.get("values"), drawn=meta.get("rand")))
    return tuple(params)


def _describe(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, int | float):
        return f"a number ({value!r})"
    if isinstance(value, str):
        return f"a string ({value!r})" if len(value) < 40 else "a string"
    if isinstance(value, list):
        return f"a list of {len(value)} items"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def check_block(block: YNode, params: Mapping[str, Param], noun: str, context: str = "",
                value_prefix: str = "", also: tuple[str, ...] = ()) -> tuple[dict[str, Any], list[Diagnostic]]:
    """Check a YAML mapping against declared parameters: the checked values, and every problem located.

    Use it for any block of declared fields (a ``faults:`` block, a ``scene:`` block, a model file).
    A key outside ``params`` is ``unknown {noun} 'key'{context}``, with a "did you mean" and the keys
    expected (``also`` names keys the caller checks itself, which are skipped here); a missing
    required parameter is reported at the block.
    """
    values: dict[str, Any] = {}
    problems: list[Diagnostic] = []
    for key, node in block.value.items():
        if key in also:
            continue
        param = params.get(key)
        if param is None:
            problems.append(Diagnostic(block.key_locs[key], f"unknown {noun} {key!r}{context}"
                                                            f"{suggestion(key, params)}; expected: "
                                                            f"{', '.join((*also, *params))}"))
            continue
        checked, problem = param.check(node.plain())
        if problem:
            problems.append(Diagnostic(node.loc, value_prefix + problem))
        else:
            values[key] = checked
    for name, param in params.items():
        if param.required and name not in block.value:
            problems.append(Diagnostic(block.loc, f"missing `{name}` ({param.expected()})"))
    return values, problems


def check_assignments(assignments: list[tuple[str, str]], declared: Mapping[str, Param], option: str,
                      unknown: str) -> dict[str, Any]:
    """Command-line ``OPTION NAME=VALUE`` assignments (``--inject``, ``--scene-set``) checked against declared
    parameters: the values, parsed as YAML; InputError with every problem, each at ``OPTION NAME``.
    ``unknown`` says what an undeclared name is not ("fault", "parameter of scene 'drawer'")."""
    values, problems = {}, []
    for name, text in assignments:
        where = Location(f"{option} {name}", 0)
        spec = declared.get(name)
        if spec is None:
            problems.append(Diagnostic(where, f"unknown {unknown} {name!r}{suggestion(name, declared)}; "
                                              f"expected: {', '.join(declared)}"))
            continue
        node = load_yaml_text(text, f"{option} {name}") if text.strip() else None
        checked, problem = spec.check(None if node is None else node.plain())
        if problem:
            problems.append(Diagnostic(where, problem))
        else:
            values[name] = checked
    if problems:
        raise InputError(problems)
    return values
