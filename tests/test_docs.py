"""A newcomer learns from the docs site: every tree in it is valid, every tutorial's commands run, the site builds.

The tutorials are checked the way a reader walks them: the files they show (a code block whose first line
is ``# file: NAME``) are written into a fresh folder beside a copy of the shipped trees, then each
``handlebt`` command of their ``bash`` blocks runs there in order, with small episode counts. A command
whose comment says "not in the smoke test" (a long benchmark, a live Groot2 server) is left out.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.loading import load_tree
from handlebt.executive.reference import reference_pages
from handlebt.executive.results import TABLES, render

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.rglob("*.md"))
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```", re.M | re.S)
SMALL = {"--episodes": "2", "--batch": "2", "--rounds": "1"}


def blocks(page: Path, language: str) -> list[str]:
    return [body for lang, body in BLOCK.findall(page.read_text(encoding="utf-8")) if lang == language]


def trees_in_docs() -> list[tuple[str, str]]:
    return [(str(page.relative_to(DOCS)), body) for page in PAGES for body in blocks(page, "yaml")
            if re.search(r"^root:", body, re.M) and "--8<--" not in body]


def workspace(where: Path) -> Path:
    """A reader's folder: a copy of the shipped trees (``trees/``) and the models they name (``models/``)."""
    shutil.copytree(ROOT / "trees", where / "trees")
    (where / "models").symlink_to(ROOT / "models", target_is_directory=True)
    return where


@pytest.mark.parametrize(("page", "tree"), trees_in_docs(), ids=lambda value: value if "\n" not in value else "")
def test_every_tree_in_the_docs_is_valid(page, tree, tmp_path):
    path = workspace(tmp_path) / "trees" / "from_the_docs.yaml"  # where a shipped tree's relative paths hold
    path.write_text(tree, encoding="utf-8")
    try:
        load_tree(path)
    except InputError as exc:
        pytest.fail(f"docs/{page}: a tree that does not validate:\n{exc}")


def test_there_are_trees_in_the_docs_to_check():
    assert len(trees_in_docs()) >= 3


def test_the_reference_and_results_pages_are_written_from_the_code():
    pages = reference_pages()
    from handlebt.executive.core.registry import default_registry

    assert all(f"### `{name}`" in pages["reference/nodes.md"] for name in default_registry().names())
    assert "## `handlebt run`" in pages["reference/cli.md"] and "`--inject`" in pages["reference/cli.md"]
    assert "`detector_miss`" in pages["reference/fields.md"] and "`bar_length`" in pages["reference/fields.md"]
    assert pages["reference/handlebt.schema.json"] == (ROOT / "trees" / "handlebt.schema.json").read_text()
    for name, table in TABLES.items():
        page = render(table, DOCS / "results" / "data")
        assert page.startswith(f"# {table.title}") and "Not measured yet" not in page, name


def tutorial_commands(page: Path) -> list[list[str]]:
    """The ``handlebt`` commands of a page's bash blocks, in order, with small episode counts."""
    found = []
    for body in blocks(page, "bash"):
        for line in body.replace("\\\n", " ").splitlines():
            command, _, comment = line.partition("#")
            words = shlex.split(command)
            if not words or words[0] not in ("handlebt", "mkdir", "python") or "not in the smoke test" in comment:
                continue
            for index, word in enumerate(words[:-1]):
                if word in SMALL:
                    words[index + 1] = SMALL[word]
            found.append(words)
    return found


def written_files(page: Path) -> dict[str, str]:
    """The files a page asks its reader to write: code blocks whose first line is ``# file: NAME`` (in XML,
    ``<!-- file: NAME -->``)."""
    return {match.group(1) or match.group(2): body for _, body in BLOCK.findall(page.read_text(encoding="utf-8"))
            if (match := re.match(r"(?:# file: (\S+)|<!-- file: (\S+) -->)\n", body))}


TUTORIALS = ["getting-started.md", "tutorials/first-tree.md", "tutorials/tree-tests.md", "tutorials/learning.md",
             "tutorials/groot-and-btcpp.md", "tutorials/your-own-robot.md", "tutorials/kitchen.md",
             "tutorials/your-own-furniture.md"]


@pytest.mark.slow
@pytest.mark.parametrize("page", TUTORIALS)
def test_each_tutorials_commands_run_as_written(page, tmp_path):
    where = workspace(tmp_path)
    for name, text in written_files(DOCS / page).items():
        (where / name).write_text(text, encoding="utf-8")
    shutil.copy(DOCS / "examples" / "my_robot.py", where / "my_robot.py")
    commands = tutorial_commands(DOCS / page)
    assert commands, f"docs/{page} has no command to run"
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"}
    for words in commands:
        if words[0] == "python":
            words = [sys.executable, *words[1:]]
        done = subprocess.run(words, cwd=where, env=env, capture_output=True, text=True, timeout=600)
        assert done.returncode in (0, 1), f"docs/{page}: `{shlex.join(words)}` exited {done.returncode}:\n" \
                                          f"{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
        assert "Traceback" not in done.stderr, f"docs/{page}: `{shlex.join(words)}`:\n{done.stderr[-3000:]}"


@pytest.mark.slow
def test_the_docs_site_builds_with_warnings_as_errors(tmp_path):
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "DISABLE_MKDOCS_2_WARNING": "true", "NO_MKDOCS_2_WARNING": "1"})
    assert done.returncode == 0, done.stderr[-5000:]
    site = tmp_path / "site"
    api = site / "reference" / "api" / "index.html"
    assert (site / "reference" / "nodes" / "index.html").is_file() and api.is_file()
    assert "handlebt.run" in api.read_text(encoding="utf-8")


def test_the_home_page_points_to_every_tutorial_and_concept():
    home = (DOCS / "index.md").read_text(encoding="utf-8")
    for page in sorted([*(DOCS / "tutorials").glob("*.md"), *(DOCS / "concepts").glob("*.md")]):
        assert f"({page.relative_to(DOCS).as_posix()})" in home, f"index.md does not link {page.name}"


def test_the_readmes_results_are_the_measured_ones():
    """The README's short table quotes the trees' page: each figure is what the measurements give."""
    import json
    import statistics

    from handlebt.executive.results import opened_within, wilson

    rows = json.loads((DOCS / "results" / "data" / "trees.json").read_text())["rows"]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for tree in ("open_drawer", "open_fridge", "open_lever_door", "open_knob_cabinet"):
        quoted = []
        for row in ("learned", "uniform", "learned (stiff pull)", "learned (ideal senses)"):
            episodes = rows[f"{tree} {row}"]["result"]["episodes"]
            opened = sum(opened_within(episode, 6) for episode in episodes)
            low, high = wilson(opened, len(episodes))
            quoted.append(f"{100 * opened / len(episodes):.0f} % [{100 * low:.0f}, {100 * high:.0f}]")
        forces = []
        for row in ("learned", "learned (stiff pull)"):
            peaks = [g["peak_force"] for e in rows[f"{tree} {row}"]["result"]["episodes"] for g in e["grasps"]
                     if g.get("peak_force") is not None]
            forces.append(f"{statistics.median(peaks):.0f} / {max(peaks):.0f} N")
        assert f"| {tree} | {' | '.join(quoted)} | {forces[0]} (stiff: {forces[1]}) |" in readme, (tree, quoted, forces)
    pushed = [rows[f"open_lever_door learned (doors that open away{variant})"]["result"]["episodes"]
              for variant in ("", ", stiff pull")]
    rates, forces = [], []
    for episodes in pushed:
        opened = sum(opened_within(episode, 6) for episode in episodes)
        low, high = wilson(opened, len(episodes))
        rates.append(f"{100 * opened / len(episodes):.0f} % [{100 * low:.0f}, {100 * high:.0f}]")
        peaks = [g["peak_force"] for e in episodes for g in e["grasps"] if g.get("peak_force") is not None]
        forces.append(f"{statistics.median(peaks):.0f} / {max(peaks):.0f} N")
    assert (f"| open_lever_door, doors that open away | {rates[0]} | – | {rates[1]} | – | {forces[0]} "
            f"(stiff: {forces[1]}) |") in readme, (rates, forces)


def test_a_lifelong_row_is_measured_from_an_empty_store_however_often_it_is_measured(tmp_path):
    """A row's ``fresh`` files (a learner's store and model) are gone before its command runs: measuring it again
    learns from nothing again, not from what the last measurement left."""
    import json

    from handlebt.executive.results import Measurement, ResultsTable, measure

    store, model = tmp_path / "learn.sqlite", tmp_path / "learn.model.yaml"
    for left in (store, model):
        left.write_text("what the last measurement left")
    elsewhere = tmp_path / "not yet" / "learn.sqlite"  # a folder a clean checkout has not made
    row = Measurement("row", ("fields", "sensors", "--json"), fresh=(str(store), str(model), str(elsewhere)))
    table = ResultsTable("lifelong", "t", "i", (row,), lambda rows: [])
    written = measure(table, data=tmp_path / "data")
    assert not store.exists() and not model.exists() and elsewhere.parent.is_dir() and written.is_file()
    assert json.loads(written.read_text())["rows"]["row"]["command"] == "handlebt fields sensors --json"


def test_a_run_of_measurements_records_the_commit_its_own_results_files_do_not_dirty(tmp_path):
    """``results measure`` writes each table's JSON into the checkout: the next table of the same run is still
    measured at that commit, while a change to the code makes it ``-dirty``."""
    import subprocess

    from handlebt.executive.learning.provenance import RESULTS_DATA, checkout_commit

    def git(*args: str) -> None:
        subprocess.run(["git", *args], cwd=tmp_path, check=True, capture_output=True)

    data = tmp_path / RESULTS_DATA / "trees.json"
    data.parent.mkdir(parents=True)
    data.write_text("{}")
    (tmp_path / "skill.py").write_text("SPEED = 0.1\n")
    git("init", "-q")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "first")
    head = checkout_commit(tmp_path)
    assert head is not None and not head.endswith("-dirty")
    data.write_text('{"rows": {}}')  # a table just measured
    assert checkout_commit(data.parent) == head  # asked from anywhere in the checkout
    (tmp_path / "skill.py").write_text("SPEED = 0.2\n")
    assert checkout_commit(tmp_path) == f"{head}-dirty"
