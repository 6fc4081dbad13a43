"""A user installs handlebt without a checkout (``pip install .``) and runs a shipped tree by its name."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_a_plain_install_carries_the_trees_and_runs_one_by_name(tmp_path):
    source, target = tmp_path / "source", tmp_path / "site"
    for name in ("executive", "behaviours", "models", "sim", "trees"):  # a copy: the build leaves nothing here
        shutil.copytree(ROOT / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, source / name)
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                    "--target", str(target), str(source)], check=True, capture_output=True, timeout=300)
    assert (target / "trees" / "open_drawer.yaml").is_file()
    assert (target / "trees" / "subtrees" / "attempt_grasp.yaml").is_file()
    assert (target / "models" / "params" / "horizontal_bar.yaml").is_file()
    env = {**os.environ, "PYTHONPATH": str(target)}
    where = tmp_path / "elsewhere"
    where.mkdir()
    found = subprocess.run([sys.executable, "-c", "from executive.shipped import SHIPPED_TREES; print(SHIPPED_TREES)"],
                           cwd=where, env=env, capture_output=True, text=True, timeout=60)
    assert Path(found.stdout.strip()) == target / "trees"
    done = subprocess.run([sys.executable, "-m", "executive.cli", "run", "open_drawer", "--seed", "11", "--no-record"],
                          cwd=where, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "open-drawer: 1/1 episodes succeeded" in done.stdout
    unknown = subprocess.run([sys.executable, "-m", "executive.cli", "run", "open_drawr"], cwd=where, env=env,
                             capture_output=True, text=True, timeout=60)
    assert unknown.returncode == 2 and "open_drawer" in unknown.stderr and "Traceback" not in unknown.stderr
