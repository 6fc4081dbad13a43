"""A reviewer checks that the folders are the layers they claim to be: no import runs back up.

The engine (``executive/core``) knows nothing of the skills, the simulator or the models; the models
and the simulator know nothing of the executive or the skills; the skills never reach into the
simulator; and none of them uses the public API (``handlebt`` itself), which stands on all of them.
Each folder is installed as ``handlebt.FOLDER``, so ``handlebt.sim.world`` is the ``sim`` layer. The
project's own skills reach the engine through the ``handlebt.nodes`` entry point, as anyone's plugin does.
"""

from __future__ import annotations

import ast
from importlib.metadata import entry_points
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
API = "handlebt"
"""The public API's own modules (``handlebt/``), above every layer."""
PROGRAMS = tuple(sorted(f"executive.{entry.stem}" for entry in (ROOT / "executive").iterdir()
                        if entry.stem not in ("core", "__init__", "__pycache__")))
"""The programs beside the engine (``executive/cli``, ``executive/running.py``, ...), which the engine never uses."""
RULES = {
    "executive/core": ("behaviours", "sim", "models", API, *PROGRAMS),
    "models": ("executive", "behaviours", "sim", API),
    "sim": ("executive", "behaviours", API),
    "behaviours": ("sim", API),
}


def layer(name: str) -> str:
    """The layer an imported module belongs to: ``handlebt.sim.world`` is ``sim``, ``handlebt`` the API's."""
    head, _, rest = name.partition(".")
    if head != "handlebt":
        return name
    return rest if rest.split(".")[0] in {"executive", "behaviours", "models", "sim", "trees"} else API


def banned_by(name: str, banned: tuple[str, ...]) -> bool:
    found = layer(name)
    return any(found == rule or found.startswith(rule + ".") for rule in banned)


def imported_packages(path: Path, root: Path) -> list[tuple[int, str]]:
    """Every package a module imports (relative imports resolved), with its line."""
    module_parts = path.relative_to(root).with_suffix("").parts
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = module_parts[:len(module_parts) - node.level]
                found.append((node.lineno, ".".join([*base, node.module or ""]).strip(".")))
            else:
                found.append((node.lineno, node.module or ""))
    return found


def violations(folder: str, banned: tuple[str, ...], root: Path = ROOT) -> list[str]:
    bad = []
    for path in sorted((root / folder).rglob("*.py")):
        for line, name in imported_packages(path, root):
            if banned_by(name, banned):
                bad.append(f"{path.relative_to(root)}:{line}: imports {name}")
    return bad


@pytest.mark.parametrize(("folder", "banned"), RULES.items())
def test_no_layer_imports_from_a_layer_above_it(folder, banned):
    assert (ROOT / folder).is_dir()
    assert violations(folder, banned) == []


def test_the_scan_catches_a_forbidden_import(tmp_path):
    """The rule above can fail: an engine module that imports the simulator is reported, relative or not."""
    core = tmp_path / "executive" / "core"
    core.mkdir(parents=True)
    (core / "leaky.py").write_text("import numpy\nfrom handlebt.sim.world import build_world\n"
                                   "from ...models import task\nimport handlebt\n"
                                   "from handlebt.executive.core import params\n")
    assert violations("executive/core", RULES["executive/core"], tmp_path) == [
        "executive/core/leaky.py:2: imports handlebt.sim.world", "executive/core/leaky.py:3: imports models",
        "executive/core/leaky.py:4: imports handlebt"]


def test_the_engine_registers_only_its_built_ins_and_the_skills_arrive_as_plugins():
    from handlebt.executive.core.registry import BUILTIN_MODULES, default_registry

    assert all(module.startswith("handlebt.executive.core.") for module in BUILTIN_MODULES)
    plugins = {entry.value for entry in entry_points(group="handlebt.nodes")}
    skills = ("perception", "grasping", "articulation", "mobility")
    assert {f"handlebt.behaviours.{family}" for family in skills} <= plugins
    names = default_registry().names()
    assert {"sequence", "retry", "condition", "detect_handle", "sample_grasp", "pull", "move_base"} <= set(names)
