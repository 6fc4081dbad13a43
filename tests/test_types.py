"""A maintainer runs the type checker over the package: strict on the API and the engine.

mypy reads ``[tool.mypy]`` in pyproject.toml: strict for ``handlebt`` itself (the public API),
``handlebt.executive.running``, ``handlebt.executive.loading`` and ``handlebt.executive.core``; its defaults
elsewhere. It checks ``handlebt/`` in the checkout, whose links to the layer folders lay the package out as
the wheel installs it. Run it by hand with ``python tests/test_types.py`` (or ``mypy`` in the checkout).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def type_check() -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml")], cwd=ROOT,
                          capture_output=True, text=True, timeout=900)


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
