"""A progress line for long work (collecting rollouts, benchmarks), on stderr so stdout stays clean.

Use ``Progress`` with the number of items; call ``Progress.advance`` after each. On a
terminal it redraws one line; in a log it prints a line every tenth of the way.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    def __init__(self, total: int, label: str, stream: TextIO | None = None):
        self.total, self.label = total, label
        self.stream = stream or sys.stderr
        self.done = self.succeeded = 0
        self.start = time.perf_counter()
        self.live = self.stream.isatty()
        self._next_report = max(1, total // 10)

    def advance(self, succeeded: bool) -> None:
        self.done += 1
        self.succeeded += bool(succeeded)
        if self.live or self.done >= self._next_report or self.done == self.total:
            self._next_report = self.done + max(1, self.total // 10)
            self._show()

    def _show(self) -> None:
        elapsed = time.perf_counter() - self.start
        left = elapsed / self.done * (self.total - self.done) if self.done else 0.0
        text = (f"{self.label}: {self.done}/{self.total} episodes, {self.succeeded} succeeded, "
                f"{elapsed:.0f} s elapsed, ~{left:.0f} s left")
        if self.live:
            end = "\n" if self.done == self.total else ""
            self.stream.write(f"\r{text}\033[K{end}")
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.live and self.done < self.total:
            self.stream.write("\n")
            self.stream.flush()
