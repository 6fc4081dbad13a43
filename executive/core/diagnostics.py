"""Problems found in user input, each pinned to ``file:line:col``.

Use ``Diagnostic`` for one problem and raise ``InputError`` with all of them, so
the CLI can print every problem at once and exit 2 without a traceback.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class Location:
    """A 1-based position in a source file (line 0: a command-line option, no position)."""

    file: str
    line: int = 1
    column: int = 1

    def __str__(self) -> str:
        if self.line == 0:  # not a file: a command-line option
            return self.file
        return f"{self.file}:{self.line}:{self.column}"


@dataclass(frozen=True)
class Diagnostic:
    """One problem in user input, with where it is and what was expected."""

    location: Location
    message: str

    def __str__(self) -> str:
        return f"{self.location}: {self.message}"


class InputError(Exception):
    """Raised when user input (a tree, a scene, a model file, CLI arguments) is invalid."""

    def __init__(self, diagnostics: list[Diagnostic] | Diagnostic):
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        first_seen: dict[str, int] = {}
        for d in diagnostics:
            first_seen.setdefault(d.location.file, len(first_seen))
        # files in the order their problems were found, each file's problems in line order
        self.diagnostics = sorted(diagnostics, key=lambda d: (first_seen[d.location.file], d.location))
        super().__init__("\n".join(str(d) for d in self.diagnostics))

    @classmethod
    def at(cls, file: str, message: str, line: int = 1, column: int = 1) -> InputError:
        return cls(Diagnostic(Location(file, line, column), message))


def suggestion(name: str, candidates: Iterable[str]) -> str:
    """A ``did you mean`` phrase for ``name`` among ``candidates``, or an empty string."""
    matches = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean {matches[0]!r}?)" if matches else ""
