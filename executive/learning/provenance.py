"""Where a fitted model came from: what every model file ``train``, ``bench paper`` or ``run --learn`` writes.

Use ``provenance`` when saving a model: the handlebt version and git commit (when the code is a
checkout), the command line, and what the caller adds (seeds, store, batches, detector, rollouts,
weighting, rounds). ``describe`` says it in one line for a person.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from functools import cache
from pathlib import Path
from typing import Any

from handlebt.models.experience import project_version

RESULTS_DATA = "docs/results/data"
"""Where ``handlebt results measure`` writes what it measured: a change there is an output, not a change to what is
measured, so it does not make a checkout dirty (a run of measurements would otherwise mark all but its first)."""


@cache
def git_commit() -> str | None:
    """The checkout's commit (with ``-dirty`` when it has uncommitted changes), or None outside a checkout."""
    return checkout_commit(Path(__file__).resolve().parent)


def checkout_commit(where: Path) -> str | None:
    """The commit of the checkout holding ``where`` (``-dirty`` when a tracked file other than the results' data
    has uncommitted changes), or None outside a checkout."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ":(top)",
                                f":(top,exclude){RESULTS_DATA}"], cwd=where, capture_output=True, text=True,
                               timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


_invocation: list[str] = []


def record_command(arguments: list[str]) -> None:
    """Say which ``handlebt`` command is running (the CLI does, before it runs it)."""
    _invocation[:] = ["handlebt", *arguments]


def command_line() -> str:
    """The ``handlebt`` command that is running, as a person would type it; else how Python was started."""
    return shlex.join(_invocation or sys.argv)


def provenance(**facts: Any) -> dict[str, Any]:
    """The version, commit and command, then ``facts`` (None values left out)."""
    found = {"handlebt": project_version(), "commit": git_commit(), "command": command_line()}
    found.update(facts)
    return {k: v for k, v in found.items() if v is not None}


def describe(facts: dict[str, Any]) -> str:
    """One line: what a model was fitted on, by what, from which code."""
    parts = []
    if "rollouts" in facts:
        parts.append(f"{facts['rollouts']} rollouts")
    if "batches" in facts:
        parts.append(f"batches {', '.join(facts['batches'])}")
    if "store" in facts:
        parts.append(f"in {facts['store']}")
    if "detector" in facts:
        parts.append(f"detector {facts['detector']}")
    if "weighting" in facts:
        parts.append(f"weights {facts['weighting']}")
    commit = facts.get("commit")
    where = f" at {commit[:12]}{'-dirty' if commit.endswith('-dirty') else ''}" if commit else ""
    parts.append(f"handlebt {facts.get('handlebt', '?')}{where}")
    return "fitted on " + "; ".join(parts)
