"""A maintainer ships handlebt as a library: one import namespace, a wheel that carries what it needs, a user's plugin.

The repository keeps its layers as top-level folders; installed, they are ``handlebt.executive``,
``handlebt.behaviours``, ... and nothing else is put in a user's site-packages. The slow tests build the
wheel and the sdist as a release would, install the wheel apart from this checkout and run a shipped tree
from another folder, and install a user's own package of nodes (``tests/plugin_demo``) beside it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

import handlebt

ROOT = Path(__file__).resolve().parent.parent
LAYERS = {"handlebt": "handlebt", "handlebt.executive": "executive", "handlebt.behaviours": "behaviours",
          "handlebt.models": "models", "handlebt.sim": "sim", "handlebt.trees": "trees"}


def _setuptools() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def _folders_with_files() -> set[str]:
    """Every folder of the layers that holds modules or shipped data, as the package it installs as."""
    found = set()
    for package, folder in LAYERS.items():
        for path in (ROOT / folder).rglob("*"):
            if path.is_file() and path.suffix in (".py", ".yaml", ".json", ".pt") and "__pycache__" not in path.parts:
                relative = path.parent.relative_to(ROOT / folder).parts
                found.add(".".join((package, *relative)))
    return found


def test_the_package_list_names_every_folder_of_modules_and_data():
    config = _setuptools()
    assert config["package-dir"] == LAYERS
    assert set(config["packages"]) == _folders_with_files()


def test_the_version_is_written_once_and_the_api_is_what_it_says():
    assert tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dynamic"] == ["version"]
    assert _setuptools()["dynamic"]["version"] == {"attr": "handlebt.__version__"}
    from importlib.metadata import version

    assert version("handlebt") == handlebt.__version__
    assert all(hasattr(handlebt, name) for name in handlebt.__all__)
    assert all(getattr(handlebt, name).__doc__ for name in handlebt.__all__ if name != "__version__")


def test_the_layers_answer_to_one_name_only(tmp_path):
    """Importing a layer by its folder's name (as a checkout's root on sys.path would allow) is refused."""
    for folder in ("executive", "behaviours", "models", "sim"):
        done = subprocess.run([sys.executable, "-c", f"import {folder}"], cwd=ROOT, capture_output=True, text=True,
                              timeout=60)
        assert done.returncode != 0 and f"import handlebt.{folder}, not {folder}" in done.stderr


def _run(command: list[str], **kwargs) -> subprocess.CompletedProcess:
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, **kwargs)
    assert done.returncode == 0, f"{' '.join(command)}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    """The sdist and the wheel, built from a copy of the checkout as a release is (the checkout is left as is)."""
    source, out = tmp_path_factory.mktemp("source"), tmp_path_factory.mktemp("dist")
    tracked = _run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT).stdout.split()
    for name in tracked:
        if name.startswith("tests/") or not (ROOT / name).is_file():
            continue
        (source / name).parent.mkdir(parents=True, exist_ok=True)
        (source / name).write_bytes((ROOT / name).read_bytes())
    _run([sys.executable, "-m", "build", "--no-isolation", "--sdist", "--wheel", "--outdir", str(out), str(source)])
    return out


@pytest.mark.slow
def test_the_wheel_installs_handlebt_alone_with_its_trees_models_and_schema(built):
    (wheel,) = built.glob("*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert {name.split("/")[0] for name in names} == {"handlebt", f"handlebt-{handlebt.__version__}.dist-info"}
    for needed in ("handlebt/py.typed", "handlebt/trees/open_drawer.yaml", "handlebt/trees/subtrees/look.yaml",
                   "handlebt/trees/handlebt.schema.json", "handlebt/models/params/horizontal_bar.yaml",
                   "handlebt/models/params/handle_detector.pt", "handlebt/executive/core/runner.py"):
        assert needed in names
    modules = {str(path.relative_to(ROOT)) if folder == "handlebt" else f"handlebt/{path.relative_to(ROOT)}"
               for folder in LAYERS.values() for path in (ROOT / folder).rglob("*.py")
               if "__pycache__" not in path.parts}
    assert {name for name in names if name.endswith(".py")} == modules  # every module, each under one name
    entry = zipfile.ZipFile(wheel).read(f"handlebt-{handlebt.__version__}.dist-info/entry_points.txt").decode()
    assert "handlebt = handlebt.executive.cli:main" in entry and "handlebt.behaviours.perception" in entry


@pytest.mark.slow
def test_the_release_files_pass_twine_check(built):
    done = _run([sys.executable, "-m", "twine", "check", "--strict", *map(str, sorted(built.iterdir()))])
    assert done.stdout.count("PASSED") == 2


def _installed(wheel_dir: Path, target: Path, *more: Path) -> dict[str, str]:
    """The environment of a process that imports handlebt from ``target`` (the wheel installed there), not
    from this checkout; the dependencies come from this environment."""
    (wheel,) = wheel_dir.glob("*.whl")
    _run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--target",
          str(target), str(wheel), *map(str, more)])
    return {**os.environ, "PYTHONPATH": str(target)}


@pytest.mark.slow
def test_a_plain_install_runs_a_shipped_tree_from_any_folder_in_python_and_from_the_shell(built, tmp_path):
    target, where = tmp_path / "site", tmp_path / "elsewhere"
    where.mkdir()
    env = _installed(built, target)
    script = ("import json, handlebt; r = handlebt.run('open_drawer', episodes=1, seed=3); "
              "print(json.dumps({'file': handlebt.__file__, 'rate': r.success_rate, 'json': r.to_json()}))")
    done = json.loads(_run([sys.executable, "-c", script], cwd=where, env=env).stdout.splitlines()[-1])
    assert Path(done["file"]).parent == target / "handlebt"
    assert done["rate"] == 1.0
    shell = json.loads(_run([sys.executable, "-m", "handlebt", "run", "open_drawer", "--seed", "3", "--json",
                             "--no-record"], cwd=where, env=env).stdout)
    for episode in (shell, done["json"]):
        for row in episode["episodes"]:
            row.pop("wall_time")
    assert shell == done["json"]  # the shell's --json is the API's to_json(), wall times aside
    unknown = subprocess.run([sys.executable, "-m", "handlebt", "run", "open_drawr"], cwd=where, env=env,
                             capture_output=True, text=True, timeout=60)
    assert unknown.returncode == 2 and "open_drawer" in unknown.stderr and "Traceback" not in unknown.stderr


@pytest.mark.slow
def test_a_users_plugin_package_adds_a_node_that_the_cli_and_the_api_run(built, tmp_path):
    target, where = tmp_path / "site", tmp_path / "elsewhere"
    where.mkdir()
    env = _installed(built, target, ROOT / "tests" / "plugin_demo")
    tree = target / "handlebt_plugin_demo" / "count.yaml"
    listed = _run([sys.executable, "-m", "handlebt", "nodes"], cwd=where, env=env).stdout
    assert "handles_seen" in listed
    shell = _run([sys.executable, "-m", "handlebt", "run", str(tree), "--seed", "11", "--json", "--no-record"],
                 cwd=where, env=env)
    assert json.loads(shell.stdout)["success_rate"] == 1.0
    script = (f"import handlebt; r = handlebt.run({str(tree)!r}, seed=11, at_least=99)")
    refused = subprocess.run([sys.executable, "-c", script], cwd=where, env=env, capture_output=True, text=True,
                             timeout=300)
    assert refused.returncode != 0 and "neither a fault nor a parameter" in refused.stderr
    script = (f"import handlebt; r = handlebt.run({str(tree)!r}, seed=11); "
              "print(r.success_rate, r.episodes[0].status)")
    assert _run([sys.executable, "-c", script], cwd=where, env=env).stdout.split()[-2:] == ["1.0", "SUCCESS"]
    invalid = tmp_path / "too_many.yaml"
    invalid.write_text(tree.read_text().replace("at_least: 1", "at_least: 1000"))
    checked = subprocess.run([sys.executable, "-m", "handlebt", "validate", str(invalid)], cwd=where, env=env,
                             capture_output=True, text=True, timeout=120)
    assert checked.returncode == 2 and f"{invalid}:8:" in checked.stderr and "at_least" in checked.stderr
