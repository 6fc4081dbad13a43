"""The experience store: every finished episode, one row each, in a SQLite database that lasts.

Use ``ExperienceStore`` to append episodes (``handlebt collect`` does) and to read the grasp
attempts a fit needs (``handlebt train`` does). Each episode is written in its own transaction in
WAL mode with full sync, so several processes may write at once and a process that is interrupted or
killed loses at most the episode it had not finished; a row is never half-written.
"""

from __future__ import annotations

import datetime as _dt
import json
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from handlebt.models.task import EpisodeReport, GraspAttempt

COLUMNS = {
    "id": "INTEGER PRIMARY KEY",
    "recorded_at": "TEXT NOT NULL",
    "batch": "TEXT NOT NULL",  # the collect run that wrote the row
    "tree": "TEXT NOT NULL",
    "tree_path": "TEXT NOT NULL",
    "scene": "TEXT NOT NULL",  # JSON: every scene parameter the episode ran with
    "seed": "INTEGER NOT NULL",
    "handle_class": "TEXT",
    "gx": "REAL", "gy": "REAL", "gz": "REAL",  # the best attempt's grasp, handle frame (m)
    "wx": "REAL", "wy": "REAL", "wz": "REAL",  # ... and in the world (m)
    "source": "TEXT",  # uniform | gaussian
    "model_id": "TEXT",
    "outcome": "TEXT NOT NULL",  # fail | grasp | grasp+pull: the episode's best attempt
    "status": "TEXT NOT NULL",  # SUCCESS | FAILURE
    "failure_reason": "TEXT",
    "opened": "REAL",  # m (drawers) or rad (doors)
    "kind": "TEXT",
    "attempts": "INTEGER NOT NULL",
    "grasps": "TEXT NOT NULL",  # JSON: every attempt (position, world, source, outcome, ...)
    "ticks": "INTEGER NOT NULL",
    "sim_time": "REAL NOT NULL",
    "wall_time": "REAL NOT NULL",
    "version": "TEXT NOT NULL",
}
SCHEMA = ("CREATE TABLE IF NOT EXISTS rollouts (" + ", ".join(f"{k} {v}" for k, v in COLUMNS.items()) + ");"
          "CREATE INDEX IF NOT EXISTS rollouts_by_class ON rollouts(handle_class);")


def store_files(path: Path) -> tuple[Path, Path, Path]:
    """The store's database and the files SQLite keeps beside it in WAL mode (its write-ahead log and shared
    memory, which a crashed writer leaves and the next open replays): what starting a store afresh removes."""
    return path, path.with_name(path.name + "-wal"), path.with_name(path.name + "-shm")


def model_beside(path: Path) -> Path:
    """Where ``run --learn`` keeps the lifelong model it refits from the store at ``path``: beside it
    (``learn.sqlite`` → ``learn.model.yaml``)."""
    return path.with_name(path.stem + ".model.yaml")


class StoreError(ValueError):
    """The path cannot be, or does not hold, an experience store, or the store cannot be written now: locked by
    another process, or its disk full (the message says which; what it holds already stays)."""


LOCK_WAIT = 60.0
"""Seconds a store waits for another process's lock on it (another collector writing, a long query) before the
write gives up with a StoreError."""


def _unwritable(path: Path, exc: sqlite3.OperationalError, doing: str) -> StoreError:
    """A StoreError saying why SQLite could not write the store: another process's lock, a full disk, or its
    own message."""
    text = str(exc)
    if "locked" in text or "busy" in text:
        why = f"it stayed locked by another process for {LOCK_WAIT:g} s (a collector or a reader holds it)"
    elif "full" in text:
        why = "its disk is full"
    else:
        why = text
    return StoreError(f"cannot {doing} {path}: {why}; every row it holds already is kept")


def project_version() -> str:
    try:
        return version("handlebt")
    except PackageNotFoundError:  # running from a checkout that is not installed
        return "unknown"


class ExperienceStore:
    """A SQLite file of finished episodes (table ``rollouts``). Open it, add episodes, read attempts."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        if self.path.is_dir():
            raise StoreError(f"{self.path} is a directory; expected a database file such as "
                             "runs/experience.sqlite")
        if not self.path.parent.exists():
            raise StoreError(f"folder {self.path.parent} does not exist")
        try:
            self.db = sqlite3.connect(self.path, timeout=LOCK_WAIT, isolation_level=None)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=FULL")
            self.db.executescript(SCHEMA)
            found = {row[1] for row in self.db.execute("PRAGMA table_info(rollouts)")}
        except sqlite3.OperationalError as exc:
            raise _unwritable(self.path, exc, "open") from None
        except sqlite3.DatabaseError as exc:
            raise StoreError(f"{self.path} is not a handlebt experience store ({exc})") from None
        missing = set(COLUMNS) - found
        if missing:
            self.db.close()
            raise StoreError(f"{self.path} has a `rollouts` table without the columns "
                             f"{', '.join(sorted(missing))}: not a handlebt experience store")

    def close(self) -> None:
        self.db.close()

    def __enter__(self) -> ExperienceStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        self.db.execute("BEGIN IMMEDIATE")
        try:
            yield self.db
        except BaseException:
            self.db.execute("ROLLBACK")
            raise
        self.db.execute("COMMIT")

    def add(self, result: Any, tree: Any, batch: str) -> int:
        """Append one finished episode (an ``EpisodeResult`` with the referee's report); return its row id."""
        report: EpisodeReport = result.report
        best = report.best_attempt()
        local = best.position if best else [None] * 3
        world = best.world if best else [None] * 3
        row = {
            "recorded_at": _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds"),
            "batch": batch, "tree": tree.name, "tree_path": str(tree.path), "scene": json.dumps(report.scene),
            "seed": result.seed, "handle_class": best.handle_class if best else None,
            "gx": local[0], "gy": local[1], "gz": local[2], "wx": world[0], "wy": world[1], "wz": world[2],
            "source": best.source if best else None, "model_id": best.model_id if best else None,
            "outcome": str(report.outcome), "status": result.status,
            "failure_reason": (result.failure or {}).get("reason"), "opened": report.opened, "kind": report.kind,
            "attempts": result.attempts, "grasps": json.dumps([a.to_json() for a in report.grasps]),
            "ticks": result.ticks, "sim_time": result.sim_time, "wall_time": result.wall_time,
            "version": project_version(),
        }
        names = ", ".join(row)
        marks = ", ".join("?" for _ in row)
        try:
            with self._transaction() as db:
                cursor = db.execute(f"INSERT INTO rollouts ({names}) VALUES ({marks})", tuple(row.values()))
        except sqlite3.OperationalError as exc:
            raise _unwritable(self.path, exc, f"add the episode of seed {result.seed} to") from None
        return int(cursor.lastrowid)  # type: ignore[arg-type]

    def rows(self, handle_class: str | None = None, batch: str | None = None) -> list[dict[str, Any]]:
        """Rows as mappings, oldest first (optionally one handle class, one batch)."""
        query, args = "SELECT * FROM rollouts", []
        clauses = []
        if handle_class is not None:
            clauses.append("handle_class = ?")
            args.append(handle_class)
        if batch is not None:
            clauses.append("batch = ?")
            args.append(batch)
        if clauses:
            query += " WHERE " + " AND ".join(clauses)
        cursor = self.db.execute(query + " ORDER BY id", args)
        names = [c[0] for c in cursor.description]
        return [dict(zip(names, row, strict=True)) for row in cursor]

    def attempts(self, handle_class: str, batch: str | None = None) -> list[GraspAttempt]:
        """Every grasp attempt on a handle class (all attempts of every episode), for fitting: by episode
        seed (then as stored), whatever order the workers finished them in, so that a fit (and the
        cross-entropy method's ranking of equal outcomes) is the same with one worker or several."""
        found = []
        for row in sorted(self.rows(None, batch), key=lambda row: (row["seed"], row["id"])):
            for attempt in json.loads(row["grasps"]):
                if attempt.get("handle_class") == handle_class and attempt.get("position") is not None:
                    found.append(GraspAttempt.from_json(attempt))
        return found

    def classes(self) -> dict[str, int]:
        """How many attempts the store holds per handle class."""
        counts: dict[str, int] = {}
        for row in self.rows():
            for attempt in json.loads(row["grasps"]):
                name = attempt.get("handle_class") or "?"
                counts[name] = counts.get(name, 0) + 1
        return counts

    def count(self) -> int:
        return int(self.db.execute("SELECT COUNT(*) FROM rollouts").fetchone()[0])
