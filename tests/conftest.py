"""Shared fixtures: a fake world for executive tests, and helpers to write tree files."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest


class FakeWorld:
    """A world with no physics: it only counts control steps."""

    control_dt = 1 / 60

    def __init__(self, scene: dict, seed: int):
        self.scene, self.seed, self.steps, self.closed = scene, seed, 0, False

    def step(self) -> None:
        self.steps += 1

    def outcome(self) -> dict:
        return {"grasped": False, "opened": 0.0}

    def close(self) -> None:
        self.closed = True


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--all", action="store_true", help="also run the slow tests (what CI runs)")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """A plain ``pytest`` runs the quick tests; ``pytest --all`` adds the ones marked slow."""
    if config.getoption("--all"):
        return
    skip = pytest.mark.skip(reason="slow: run with pytest --all")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(autouse=True)
def _work_in_a_scratch_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each test runs in its own folder, so default outputs (runs/*.rrd) never land in the checkout."""
    monkeypatch.chdir(tmp_path)


@pytest.fixture
def fake_world():
    return FakeWorld


@pytest.fixture
def write_tree(tmp_path: Path):
    """Write a YAML file (dedented) under a temporary folder and return its path."""

    def write(text: str, name: str = "tree.yaml") -> Path:
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
        return path

    return write
