"""Read YAML safely into a tree of values that remember where they came from.

Use ``load_yaml_file`` for every user-written YAML file (trees, scenes, model parameters):
it only ever builds plain data (no Python object tags), bounds alias expansion, nesting and
size, and turns every failure into an ``InputError`` with
``file:line:col``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from handlebt.executive.core.diagnostics import Diagnostic, InputError, Location

MAX_FILE_BYTES = 2 * 1024 * 1024
MAX_NODES = 100_000
MAX_DEPTH = 64

_PLAIN_TAGS = {
    "tag:yaml.org,2002:str",
    "tag:yaml.org,2002:int",
    "tag:yaml.org,2002:float",
    "tag:yaml.org,2002:bool",
    "tag:yaml.org,2002:null",
}


@dataclass
class YNode:
    """A YAML value with its source location.

    ``value`` is a ``dict[str, YNode]``, a ``list[YNode]`` or a plain scalar. For mappings,
    ``key_locs`` gives where each key was written.
    """

    value: Any
    loc: Location
    key_locs: dict[str, Location] = field(default_factory=dict)

    @property
    def is_map(self) -> bool:
        return isinstance(self.value, dict)

    @property
    def is_list(self) -> bool:
        return isinstance(self.value, list)

    def plain(self) -> Any:
        """The value as plain Python data, locations dropped."""
        if isinstance(self.value, dict):
            return {k: v.plain() for k, v in self.value.items()}
        if isinstance(self.value, list):
            return [v.plain() for v in self.value]
        return self.value


def _loc(file: str, mark: yaml.Mark | None) -> Location:
    if mark is None:
        return Location(file)
    return Location(file, mark.line + 1, mark.column + 1)


class _Converter:
    def __init__(self, file: str, loader: yaml.SafeLoader):
        self.file = file
        self.loader = loader
        self.count = 0
        self.errors: list[Diagnostic] = []

    def convert(self, node: yaml.Node, depth: int = 0) -> YNode:
        loc = _loc(self.file, node.start_mark)
        self.count += 1
        if self.count > MAX_NODES:
            raise InputError(
                Diagnostic(loc, f"document expands to more than {MAX_NODES} values (an alias bomb?)")
            )
        if depth > MAX_DEPTH:
            raise InputError(Diagnostic(loc, f"nesting deeper than {MAX_DEPTH} levels"))
        if isinstance(node, yaml.MappingNode):
            if node.tag != "tag:yaml.org,2002:map":
                raise InputError(Diagnostic(loc, f"unsupported tag {node.tag!r}: only plain YAML data"))
            self.loader.flatten_mapping(node)
            out: dict[str, YNode] = {}
            key_locs: dict[str, Location] = {}
            for key_node, value_node in node.value:
                key_loc = _loc(self.file, key_node.start_mark)
                if not isinstance(key_node, yaml.ScalarNode):
                    self.errors.append(Diagnostic(key_loc, "mapping keys must be plain strings"))
                    continue
                key = self._scalar(key_node)
                if not isinstance(key, str):
                    key = str(key) if key is not None else "null"
                if key in out:
                    self.errors.append(Diagnostic(key_loc, f"duplicate key {key!r}"))
                    continue
                out[key] = self.convert(value_node, depth + 1)
                key_locs[key] = key_loc
            return YNode(out, loc, key_locs)
        if isinstance(node, yaml.SequenceNode):
            if node.tag != "tag:yaml.org,2002:seq":
                raise InputError(Diagnostic(loc, f"unsupported tag {node.tag!r}: only plain YAML data"))
            return YNode([self.convert(child, depth + 1) for child in node.value], loc)
        assert isinstance(node, yaml.ScalarNode)  # composer nodes are mappings, sequences or scalars
        return YNode(self._scalar(node), loc)

    def _scalar(self, node: yaml.ScalarNode) -> Any:
        loc = _loc(self.file, node.start_mark)
        if node.tag not in _PLAIN_TAGS:
            raise InputError(
                Diagnostic(loc, f"unsupported tag {node.tag!r}: only strings, numbers, booleans and null")
            )
        try:
            return self.loader.construct_object(node)
        except (yaml.YAMLError, ValueError) as exc:
            raise InputError(Diagnostic(loc, f"bad scalar {node.value!r}: {exc}")) from None


def load_yaml_text(text: str, file: str) -> YNode | None:
    """Parse one YAML document; ``None`` for an empty document."""
    loader = yaml.SafeLoader(text)
    try:
        try:
            root = loader.get_single_node()
        except yaml.MarkedYAMLError as exc:
            mark = exc.problem_mark or exc.context_mark
            problem = exc.problem or exc.context or "invalid YAML"
            raise InputError(Diagnostic(_loc(file, mark), f"invalid YAML: {problem}")) from None
        except yaml.YAMLError as exc:
            raise InputError.at(file, f"invalid YAML: {exc}") from None
        except RecursionError:
            raise InputError.at(file, f"nesting deeper than {MAX_DEPTH} levels") from None
        if root is None:
            return None
        converter = _Converter(file, loader)
        try:
            result = converter.convert(root)
        except RecursionError:
            raise InputError.at(file, f"nesting deeper than {MAX_DEPTH} levels") from None
        if converter.errors:
            raise InputError(converter.errors)
        return result
    finally:
        loader.dispose()


def load_yaml_file(path: str | Path, display: str | None = None) -> YNode | None:
    """Read and parse a YAML file; errors name ``display`` (default: the path as given)."""
    path = Path(path)
    name = display or str(path)
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise InputError.at(name, "file not found") from None
    except OSError as exc:
        raise InputError.at(name, f"cannot read file: {exc.strerror}") from None
    if path.is_dir():
        raise InputError.at(name, "is a directory, expected a YAML file")
    if size > MAX_FILE_BYTES:
        raise InputError.at(name, f"file is {size} bytes; YAML inputs are limited to {MAX_FILE_BYTES}")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError.at(name, f"cannot read file: {exc.strerror}") from None
    if b"\x00" in data:
        offset = data.index(b"\x00")
        line = data.count(b"\n", 0, offset) + 1
        raise InputError.at(name, "binary data (NUL byte): expected a UTF-8 YAML text file", line)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError.at(name, "not UTF-8 text: expected a YAML text file", line) from None
    return load_yaml_text(text, name)
