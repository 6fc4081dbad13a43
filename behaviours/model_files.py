"""Reading the model files a tree names, checked field by field against what the model declares.

Use :func:`load_grasp_model` for a W-MLE grasp model file: every field is checked against the
declaration beside :class:`models.grasp_model.GraspModel`, and a problem is an
:class:`~executive.core.diagnostics.InputError` at the field's ``file:line:col``.
"""

from __future__ import annotations

import hashlib
from functools import cache
from pathlib import Path

from executive.core.diagnostics import InputError
from executive.core.params import Param, check_block, params_of
from executive.core.yaml_source import load_yaml_file
from models.grasp_model import GraspModel, ModelFileError


@cache
def grasp_model_fields() -> dict[str, Param]:
    """The fields of a grasp model file, by name (the same declarations describe them in the docs)."""
    return {p.name: p for p in params_of(GraspModel)}


def load_grasp_model(path: str | Path, display: str | None = None) -> GraspModel:
    """Read a grasp model file; raise :class:`InputError` (``file:line:col``) when it is malformed."""
    display = display or str(path)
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
    model.model_id = hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]
    return model
