"""A plugin author's bug surfaces as a bug: a node that crashes while starting fails its episode as
``internal_error`` (not ``bad_parameter``), naming the file and line, and a plugin that does not import stops
handlebt with a message naming it (not a warning now and an "unknown node type" later).

Each test installs a plugin the way pip would leave one (a module and its ``dist-info`` with a ``handlebt.nodes``
entry point) in a folder of its own, and runs handlebt in a fresh process that has it on its path.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path


def installed_plugin(folder: Path, name: str, module: str, source: str) -> dict[str, str]:
    """Leave plugin ``name`` (its nodes in ``module``) installed in ``folder``; the environment that sees it."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{module}.py").write_text(textwrap.dedent(source))
    info = folder / f"{name}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[handlebt.nodes]\n{name} = {module}\n")
    path = os.pathsep.join(p for p in (str(folder), os.environ.get("PYTHONPATH", "")) if p)
    return {**os.environ, "PYTHONPATH": path}


def handlebt(*args: str, env: dict[str, str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "handlebt", *args], env=env, cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_a_node_that_crashes_as_it_starts_fails_as_an_internal_error_naming_where(tmp_path):
    env = installed_plugin(tmp_path / "site", "crashy", "crashy_nodes", """
        import handlebt

        @handlebt.node("crash_on_start", category="demo")
        class CrashOnStart(handlebt.Action):
            \"\"\"A node with a bug in its start().\"\"\"

            def start(self):
                self.shares = {}
                self.first = self.shares["first"]  # the bug: line 10
    """)
    tree = tmp_path / "crash.yaml"
    tree.write_text("scene: {preset: drawer}\nroot: {crash_on_start: {}}\n")
    done = handlebt("run", str(tree), "--seed", "1", "--json", "--no-record", env=env, cwd=tmp_path)
    failure = json.loads(done.stdout)["episodes"][0]["failure"]
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert failure["reason"] == "internal_error"  # a bug, not a bad parameter
    assert "KeyError" in failure["message"] and "crashy_nodes.py:10" in failure["message"]


def test_a_plugin_that_does_not_import_stops_handlebt_with_a_message_naming_it(tmp_path):
    env = installed_plugin(tmp_path / "site", "broken", "broken_nodes", """
        import handlebt_helpers_that_were_never_installed
    """)
    for args in (("nodes",), ("run", "open_drawer", "--no-record")):
        done = handlebt(*args, env=env, cwd=tmp_path)
        assert done.returncode == 2, done.stderr
        assert "node plugin 'broken' (broken_nodes" in done.stderr
        assert "ModuleNotFoundError" in done.stderr and "Traceback" not in done.stderr
