"""Replay logs in BehaviorTree.CPP's ``FileLogger2`` format (``.btlog``), which Groot2's log replay opens.

Use ``BtLogWriter`` as an observer of a run. The file is what BT.CPP's own logger writes: the
header ``BTCPP4-FileLogger2`` and a protocol byte, the tree's XML with ``_uid`` s (its length first, a
little-endian int32), the start time (int64 microseconds since the epoch), then one 9-byte record
per status change: microseconds since the start (6 bytes), the node's uid (2), its new status (1).
Times are simulation time; the episodes of a run follow one another in one file.
"""

from __future__ import annotations

import contextlib
import struct
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

from handlebt.executive.btcpp.instance import StatusTracker, TreeInstance
from handlebt.executive.btcpp.vocabulary import BtStatus
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.registry import Registry
from handlebt.executive.core.tree_loader import TreeSpec

MAGIC = b"BTCPP4-FileLogger2"
PROTOCOL = 1
RECORD = 9


@dataclass(frozen=True)
class Transition:
    """One status change in a log: when (s after the log's start), which node, to what."""

    time: float
    uid: int
    status: BtStatus


@dataclass(frozen=True)
class BtLog:
    """A ``.btlog`` read back: the tree XML, the start (µs since the epoch) and every transition."""

    xml: str
    start_us: int
    transitions: list[Transition]


def read_btlog(path: str | Path) -> BtLog:
    """Read a ``FileLogger2`` file (handlebt's or BT.CPP's); ValueError if it is not one."""
    data = Path(path).read_bytes()
    if not data.startswith(MAGIC) or len(data) < len(MAGIC) + 5:
        raise ValueError(f"{path}: not a BehaviorTree.CPP FileLogger2 log (no {MAGIC.decode()} header)")
    at = len(MAGIC) + 1
    (length,) = struct.unpack_from("<i", data, at)
    at += 4
    if length < 0 or len(data) < at + length + 8:
        raise ValueError(f"{path}: cut short: the header promises {length} bytes of tree XML and a start time")
    xml = data[at:at + length].decode("utf-8")
    at += length
    (start,) = struct.unpack_from("<q", data, at)
    at += 8
    body = data[at:]
    if len(body) % RECORD:
        raise ValueError(f"{path}: {len(body)} bytes of transitions is not a whole number of {RECORD}-byte records")
    transitions = [Transition(int.from_bytes(body[i:i + 6], "little") / 1e6,
                              int.from_bytes(body[i + 6:i + 8], "little"), BtStatus(body[i + 8]))
                   for i in range(0, len(body), RECORD)]
    return BtLog(xml, start, transitions)


class BtLogWriter(Observer):
    """Writes a run's status changes to ``path`` as BT.CPP's ``FileLogger2`` does."""

    def __init__(self, path: str | Path, tree: TreeSpec, registry: Registry | None = None):
        self.path = Path(path)
        self.instance = TreeInstance(tree, registry)
        self.tracker = StatusTracker(self.instance)
        xml = self.instance.xml.encode("utf-8")
        try:
            self._file: BinaryIO | None = self.path.open("wb")
            self._file.write(MAGIC + bytes((PROTOCOL,)) + struct.pack("<i", len(xml)) + xml
                             + struct.pack("<q", int(time.time() * 1e6)))
            self._file.flush()
        except OSError as exc:
            raise InputError.at("record", f"cannot write the replay log {self.path}: {exc.strerror}", line=0) from None
        self._episode: int | None = None
        self._offset = 0.0
        self._last = 0.0

    def tick(self, info: TickInfo) -> None:
        if self._file is None:
            return
        if info.episode != self._episode:  # the next episode starts where the last one ended
            if self._episode is not None:
                self._offset = self._last + info.ctx.clock.dt
            self._episode = info.episode
        self._last = self._offset + info.ctx.clock.now
        stamp = round(self._last * 1e6).to_bytes(6, "little")
        records = b"".join(stamp + uid.to_bytes(2, "little") + bytes((int(status),))
                           for uid, status in self.tracker.update(info.tree.root))
        try:
            self._file.write(records)
        except OSError as exc:  # the disk filled: the log keeps what it holds, the run goes on
            print(f"handlebt: the replay log {self.path} stopped: {exc.strerror}; it keeps what was written before, "
                  "and the run goes on", file=sys.stderr, flush=True)
            self.close()

    def close(self) -> None:
        if self._file is not None:
            file, self._file = self._file, None
            with contextlib.suppress(OSError):  # what it could not flush is what the disk had no room for
                file.close()


def transitions_of(log: BtLog) -> dict[int, list[BtStatus]]:
    """Each node's statuses in order, by uid: what a replay shows of it."""
    found: dict[int, list[BtStatus]] = {}
    for transition in log.transitions:
        found.setdefault(transition.uid, []).append(transition.status)
    return found

