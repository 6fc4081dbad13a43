"""Reading the model files a tree names, checked field by field against what the model declares.

Use ``load_grasp_model`` for a W-MLE grasp model file: every field is checked against the
declaration beside ``handlebt.models.grasp_model.GraspModel``, and a problem is an
``InputError`` at the field's ``file:line:col``.
"""

from __future__ import annotations

import copy
import hashlib
from functools import cache
from pathlib import Path

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.params import Param, check_block, params_of
from handlebt.executive.core.yaml_source import load_yaml_file
from handlebt.models.grasp_model import GraspModel, ModelFileError


@cache
def grasp_model_fields() -> dict[str, Param]:
    """The fields of a grasp model file, by name (the same declarations describe them in the docs)."""
    return {p.name: p for p in params_of(GraspModel)}


_read: dict[tuple[str, str], GraspModel] = {}  # by file content and name shown: a process reads each once
READ_CACHE_SIZE = 64


def load_grasp_model(path: str | Path, display: str | None = None) -> GraspModel:
    """Read a grasp model file; raise ``InputError`` (``file:line:col``) when it is malformed.

    A file this process read before with the same content is not parsed again (every episode of a run
    builds its tree anew); the caller gets its own copy."""
    display = display or str(path)
    try:
        content = Path(path).read_bytes()
    except OSError:  # not there, a folder, unreadable: the YAML reader says so at the file
        return _parse_grasp_model(path, display, "")
    key = (hashlib.sha256(content).hexdigest(), display)
    if key not in _read:
        if len(_read) >= READ_CACHE_SIZE:
            _read.clear()
        _read[key] = _parse_grasp_model(path, display, key[0][:12])
    return copy.deepcopy(_read[key])


def _parse_grasp_model(path: str | Path, display: str, model_id: str) -> GraspModel:
    doc = load_yaml_file(path, display)
    if doc is None or not doc.is_map:
        raise InputError.at(display, "a grasp model file is a mapping; expected a file written by `handlebt train`")
    values, problems = check_block(doc, grasp_model_fields(), "field")
    if problems:
        raise InputError(problems)
    try:
        model = GraspModel(**values)
    except ModelFileError as exc:
        loc = doc.value[exc.field].loc
        raise InputError.at(loc.file, str(exc), loc.line, loc.column) from None
    model.model_id = model_id
    return model
