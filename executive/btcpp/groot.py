"""Live monitoring with Groot2: the publisher side of its protocol, served while a run goes on.

Use ``GrootPublisher`` as an observer of a run (``handlebt run --groot [PORT]``). It speaks what
BT.CPP's ``Groot2Publisher`` speaks over ZeroMQ: a REP socket on ``port`` answering requests of a
6-byte header (protocol 2, a request type, a request id) with the header, the tree's 16-byte UUID and
the answer: ``T`` the tree's XML (with ``_uid`` s), ``S`` every node's status, ``B`` the blackboard
of the named (sub)trees as MessagePack. A PUB socket is bound on ``port + 1`` as BT.CPP does (Groot2
subscribes to it for breakpoints, which handlebt does not offer).
"""

from __future__ import annotations

import json
import struct
import threading
import uuid
from typing import Any

import msgpack
import zmq

from handlebt.executive.btcpp.instance import StatusTracker, TreeInstance
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.executive.core.registry import Registry
from handlebt.executive.core.tree_loader import TreeSpec

DEFAULT_PORT = 1667
PROTOCOL_ID = 2
HEADER = struct.Struct("<BBI")
FULLTREE, STATUS, BLACKBOARD = ord("T"), ord("S"), ord("B")
UNSUPPORTED = {ord(c): what for c, what in (("I", "breakpoints"), ("R", "breakpoints"), ("N", "breakpoints"),
                                           ("U", "breakpoints"), ("A", "breakpoints"), ("D", "breakpoints"),
                                           ("H", "breakpoints"), ("O", "recording transitions"),
                                           ("P", "recording transitions"))}


class GrootPublisher(Observer):
    """Serves a run's tree, statuses and blackboard to Groot2 (or any client of its protocol)."""

    def __init__(self, tree: TreeSpec, port: int = DEFAULT_PORT, host: str = "127.0.0.1",
                 registry: Registry | None = None):
        self.instance = TreeInstance(tree, registry)
        self.tracker = StatusTracker(self.instance)
        self.tree_uuid = uuid.uuid4().bytes
        self.port = port
        self._lock = threading.Lock()
        self._status = self.tracker.groot_buffer()
        self._board: dict[str, Any] = {}
        self._context = zmq.Context()
        self._server = self._context.socket(zmq.REP)
        self._notifier = self._context.socket(zmq.PUB)
        for socket, at in ((self._server, port), (self._notifier, port + 1)):
            socket.setsockopt(zmq.LINGER, 0)
            try:
                socket.bind(f"tcp://{host}:{at}")
            except zmq.ZMQError as exc:
                self._context.destroy(linger=0)
                raise InputError.at("--groot", f"cannot serve Groot2 on {host}:{at}: {exc.strerror}; "
                                               "choose another port (--groot PORT uses PORT and PORT+1)",
                                    line=0) from None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, name="groot2-publisher", daemon=True)
        self._thread.start()

    def tick(self, info: TickInfo) -> None:
        self.tracker.update(info.tree.root)
        board = info.ctx.blackboard.items()
        with self._lock:
            self._status = self.tracker.groot_buffer()
            self._board = board

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._context.destroy(linger=0)

    # -- the server thread -------------------------------------------------------------------------

    def _serve(self) -> None:
        poller = zmq.Poller()
        poller.register(self._server, zmq.POLLIN)
        while not self._stop.is_set():
            try:
                if not poller.poll(timeout=50):
                    continue
                frames = self._server.recv_multipart()
            except zmq.ZMQError:
                return  # the publisher is closing
            try:
                reply = self._answer(frames)
            except Exception as exc:  # a request it cannot answer must not stop it answering the next client
                reply = [b"error", f"cannot answer this request: {type(exc).__name__}: {exc}".encode()]
            try:  # a client that asked and went away is not waiting: ZeroMQ drops its answer
                self._server.send_multipart(reply)
            except zmq.ZMQError:
                return

    def _answer(self, frames: list[bytes]) -> list[bytes]:
        if not frames or len(frames[0]) < HEADER.size:
            return [b"error", b"the request header needs 6 bytes"]
        protocol, request, _ = HEADER.unpack_from(frames[0])
        if protocol != PROTOCOL_ID:
            return [b"error", f"protocol {protocol}; this publisher speaks Groot2 protocol {PROTOCOL_ID}".encode()]
        reply = frames[0][:HEADER.size] + self.tree_uuid
        if request == FULLTREE:
            return [reply, self.instance.xml.encode("utf-8")]
        if request == STATUS:
            with self._lock:
                return [reply, self._status]
        if request == BLACKBOARD:
            names = frames[1].decode("utf-8", "replace").split(";") if len(frames) > 1 else []
            return [reply, self._blackboards(names)]
        if request in UNSUPPORTED:
            return [b"error", f"handlebt's publisher does not support {UNSUPPORTED[request]}".encode()]
        return [reply]  # as BT.CPP does for a request it does not know

    def _blackboards(self, names: list[str]) -> bytes:
        """The named trees' blackboards (the main tree by its ID, subtrees by their fullpath); handlebt's
        subtrees share the main tree's blackboard, so each shows the same entries."""
        with self._lock:
            board = dict(self._board)
        known = {self.instance.main_id, *self.instance.subtrees}
        entries = json.loads(json.dumps(board, default=_plain))
        return msgpack.packb({name: entries for name in names if name in known}, use_bin_type=True)


def _plain(value: Any) -> Any:
    """A blackboard value BT.CPP's JSON export could hold: arrays as lists, anything else as text."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if hasattr(value, "to_json"):
        return value.to_json()
    return str(value)
