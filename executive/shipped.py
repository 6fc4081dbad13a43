"""The trees that come with handlebt, found wherever it is installed (a checkout, an editable or a plain install).

Use ``shipped_tree`` to turn a name a user types (``open_drawer``) into the shipped file.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path


def _trees_folder() -> Path:
    spec = importlib.util.find_spec("handlebt.trees")
    if spec is not None and spec.submodule_search_locations:
        return Path(next(iter(spec.submodule_search_locations)))
    return Path(__file__).resolve().parents[1] / "trees"


SHIPPED_TREES = _trees_folder()
"""The folder of the shipped trees (``trees/`` in a checkout; installed beside the packages otherwise)."""


def shipped_names() -> list[str]:
    """The names of the shipped trees (``open_drawer``, ...): what ``handlebt run NAME`` and ``handlebt.run(NAME)``
    take."""
    return sorted(path.stem for path in SHIPPED_TREES.glob("*.yaml"))


def shipped_tree(written: str) -> Path | None:
    """The shipped tree a bare name (``open_drawer`` or ``open_drawer.yaml``) means, or None."""
    if "/" in written or "\\" in written:
        return None
    candidate = SHIPPED_TREES / (written if written.endswith(".yaml") else f"{written}.yaml")
    return candidate if candidate.is_file() else None
