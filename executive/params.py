"""Declared node parameters: one declaration drives validation, ``handlebt nodes`` and the schema.

Use :class:`Param` next to a node's code to say what it takes; the loader calls
:meth:`Param.check` on what the tree wrote, and behaviours call it again at tick time for values
that come from the blackboard (``"{key}"``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

REQUIRED = object()
"""Marks a parameter that has no default and must be written in the tree."""

BLACKBOARD_REF = re.compile(r"^\{([A-Za-z_][A-Za-z0-9_]*(?:[./][A-Za-z0-9_]+)*)\}$")

TYPES = ("float", "int", "bool", "str", "vec3", "mapping", "any")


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

    ``type`` is one of ``float``, ``int``, ``bool``, ``str``, ``vec3`` (three floats),
    ``mapping`` or ``any``. ``minimum``/``maximum`` bound numbers (inclusive), ``choices`` lists
    the allowed values; ``blackboard`` says whether ``"{key}"`` may stand in for the value.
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

    def __post_init__(self) -> None:
        if self.type not in TYPES:
            raise ValueError(f"parameter {self.name!r}: unknown type {self.type!r}")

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
                "mapping": "a mapping",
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

    def check(self, value: Any) -> tuple[Any, str | None]:
        """Return ``(value, None)`` with the value normalised, or ``(None, problem)``."""
        if value is None and self.nullable:
            return None, None
        ref = as_blackboard_ref(value)
        if ref is not None:
            if self.blackboard:
                return ref, None
            return None, f"{self.name} cannot come from the blackboard; expected {self.expected()}"
        problem = self._type_problem(value)
        if problem:
            return None, f"{self.name} {problem}; expected {self.expected()}"
        if self.type == "float":
            value = float(value)
        elif self.type == "vec3":
            value = [float(v) for v in value]
        if self.choices is not None and value not in self.choices:
            return None, f"{self.name} is {value!r}; expected {self.expected()}"
        for number in value if self.type == "vec3" else [value]:
            if _is_number(number):
                if self.minimum is not None and number < self.minimum:
                    return None, f"{self.name} is {number!r}, below the minimum; expected {self.expected()}"
                if self.maximum is not None and number > self.maximum:
                    return None, f"{self.name} is {number!r}, above the maximum; expected {self.expected()}"
        return value, None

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
            return None if isinstance(value, dict) else f"is {_describe(value)}"
        if kind == "vec3":
            if not isinstance(value, list) or len(value) != 3:
                return f"is {_describe(value)}"
            for item in value:
                if not _is_number(item) or not math.isfinite(item):
                    return f"has {_describe(item)} among its items"
            return None
        raise AssertionError(kind)

    def json_schema(self) -> dict[str, Any]:
        """The JSON Schema of this parameter's value (with a blackboard reference allowed)."""
        schema: dict[str, Any]
        if self.type == "float":
            schema = {"type": "number"}
        elif self.type == "int":
            schema = {"type": "integer"}
        elif self.type == "bool":
            schema = {"type": "boolean"}
        elif self.type == "str":
            schema = {"type": "string"}
        elif self.type == "vec3":
            schema = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}
        elif self.type == "mapping":
            schema = {"type": "object"}
        else:
            schema = {}
        if self.minimum is not None:
            schema["minimum"] = self.minimum
        if self.maximum is not None:
            schema["maximum"] = self.maximum
        if self.choices is not None:
            schema["enum"] = list(self.choices)
        description = self.description + (f" [{self.unit}]" if self.unit else "")
        if not self.required:
            schema["default"] = self.default
        alternatives = [schema]
        if self.blackboard and self.type != "any":
            alternatives.append({"type": "string", "pattern": BLACKBOARD_REF.pattern})
        if self.nullable:
            alternatives.append({"type": "null"})
        if len(alternatives) == 1:
            return {**schema, "description": description}
        return {"description": description, "anyOf": alternatives}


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
