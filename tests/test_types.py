"""A maintainer runs the type checker over the package as it installs: strict on the API and the engine.

mypy reads ``[tool.mypy]`` in pyproject.toml: strict for ``handlebt`` itself (the public API),
``handlebt.executive.running``, ``handlebt.executive.loading`` and ``handlebt.executive.core``; its defaults
elsewhere. mypy does not follow setuptools' editable finder, so the check runs on a link tree that lays the
repository's folders out as the wheel installs them (``handlebt/executive`` -> ``executive/``, ...). Run it
by hand with ``python tests/test_types.py``.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
LAYERS = ("executive", "behaviours", "models", "sim", "trees")


def link_tree(where: Path) -> Path:
    """``where/handlebt``: the namespace's root with each layer folder linked in, as installed."""
    package = where / "handlebt"
    package.mkdir()
    for entry in (ROOT / "handlebt").iterdir():
        if entry.name != "__pycache__":
            (package / entry.name).symlink_to(entry)
    for folder in LAYERS:
        (package / folder).symlink_to(ROOT / folder, target_is_directory=True)
    return package


def type_check() -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory() as scratch:
        link_tree(Path(scratch))
        return subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
                               "--cache-dir", str(ROOT / ".mypy_cache")], cwd=scratch, capture_output=True,
                              text=True, timeout=900)


@pytest.mark.slow
def test_the_type_checker_passes_strict_on_the_api_and_the_engine_and_at_its_defaults_elsewhere():
    done = type_check()
    assert done.returncode == 0, done.stdout[-6000:] + done.stderr[-2000:]
    assert "Success: no issues found" in done.stdout


def test_the_strict_setting_covers_the_api_and_the_engine():
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mypy"]
    strict = next(o for o in config["overrides"] if o.get("disallow_untyped_defs"))
    assert {"handlebt", "handlebt.executive.running", "handlebt.executive.loading",
            "handlebt.executive.core.*"} <= set(strict["module"])


if __name__ == "__main__":
    result = type_check()
    print(result.stdout + result.stderr, end="")
    sys.exit(result.returncode)
