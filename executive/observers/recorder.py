"""Stream whole episodes to a rerun recording: the tree's statuses next to the robot's world.

Use ``Recorder`` as an observer of ``handlebt.executive.core.runner.run_episode`` (``handlebt run``
records by default). Per tick it logs the tree's node statuses (a graph, coloured) and transitions (a
text log), the robot and the scene (link transforms), the opening, gripper force and finger gap; when
behaviours perceive or sample it logs the camera's RGB and depth, the 2D and 3D detections, the grasp
sample, every past sample coloured by its outcome, and the W-MLE Gaussian as an ellipsoid.

The world's state is sampled every ``WORLD_EVERY`` ticks and on every tick a status changes; it
and the text log's lines are buffered and sent as columns every ``SEND_EVERY`` seconds of wall time,
then flushed to the file; the other events (status changes, node colours, what behaviours perceived or
sampled) are logged as they happen. What stays the same across a run's episodes
(the robot, each lane's style, a scene shape that did not change) is logged once. Recording stays cheap,
an interrupted run flushes everything, and a killed one leaves a file that reads up to its last flush
(once ``handlebt recording mend`` drops a message the kill cut in two).
A long run is recorded in parts of about ``PART_BYTES`` (``NAME.rrd``, ``NAME.part2.rrd``, ...), so the memory
rerun's file writer holds stays bounded.
A disk that fills stops the recording, not the run: with less than ``DISK_RESERVE`` left the recorder
finishes the file there and says so, and a write rerun could not make is reported when the run ends.
"""

from __future__ import annotations

import glob
import json
import os
import re
import shutil
import sys
import time
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
import py_trees
import rerun as rr
import rerun.blueprint as rrb
import rerun_bindings
from py_trees.common import Status

from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.observer import Observer, TickInfo
from handlebt.models.handle import json_form
from handlebt.models.occupancy import MAP_KEY, PATH_KEY, OccupancyGrid  # drawn on the floor
from handlebt.models.task import Outcome, format_opening

WORLD_EVERY = 4  # the world's state (link transforms, plots) every 4th tick (15 Hz) and whenever a status changes
DISK_RESERVE = 64 * 2**20
"""Bytes the recorder leaves free on the recording's disk: below it, it stops recording (the store, the replay log
and everything else on that disk still have room) and the run goes on."""
SEND_EVERY = 0.5  # s of wall time between sends of the buffered world state (and flushes to the file)
PART_BYTES = 32 * 2**20
"""Bytes of a recording's file after which the recorder goes on in a new part at the next episode. rerun's file
writer holds memory for what it has written to a file until the file is closed (about as much again as the file's
size, measured with rerun 0.41), so a long run recorded in one file grows by a megabyte an episode; in parts it
holds one part's worth. Each part is a whole recording rerun opens on its own, and, sharing the recording id,
rerun opens them together as one."""
STATUS_COLOURS = {Status.SUCCESS: (46, 160, 67), Status.FAILURE: (214, 39, 40), Status.RUNNING: (31, 119, 220),
                  Status.INVALID: (150, 150, 150)}
OUTCOME_COLOURS = {Outcome.GRASP_PULL: (30, 200, 60), Outcome.GRASP: (240, 170, 20), Outcome.FAIL: (220, 40, 40)}
WATCHED_KEYS = ("handle", "grasp", "failure")  # blackboard values shown as text when they change


MAST = "world/robot/head_camera"  # the link the head camera is mounted on
CAMERA = f"{MAST}/camera"  # under the mast's link: the frustum moves with the robot
EYE, LOOK_AT = (-0.9, -1.6, 1.9), (0.45, 0.0, 0.8)  # behind the robot, to its right: robot and handle in view
PLOTS = (("opening", "opening (m for a drawer, rad for a door)"), ("gripper_force", "finger motors' force (N)"),
         ("finger_gap", "finger gap (mm)"))


def default_blueprint() -> rrb.Blueprint:
    """3D world, camera, tree graph, log and plots: the layout a recording opens on.

    The depth image is not drawn into the 3D world (it would fill it with a point cloud); colour and
    depth each have their own view; each plotted quantity has its own view and units; each watched
    blackboard key its own text view (the viewer shows one text document per view).
    """
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(origin="world", name="world", contents=["$origin/**", f"- {CAMERA}/depth"],
                              eye_controls=rrb.EyeControls3D(position=EYE, look_target=LOOK_AT)),
            rrb.Vertical(
                rrb.Tabs(
                    rrb.Spatial2DView(origin=CAMERA, name="head camera (colour)",
                                      contents=["$origin/rgb/**"]),
                    rrb.Spatial2DView(origin=CAMERA, name="head camera (depth)",
                                      contents=["$origin/depth"]),
                ),
                rrb.Tabs(
                    rrb.TextDocumentView(origin=TREE_TEXT, name="tree: each node's status now"),
                    rrb.GraphView(origin="tree", name="tree (graph)", contents=["$origin/**", f"- {TIMELINE}/**",
                                                                                f"- {TREE_TEXT}"]),
                    rrb.StateTimelineView(origin=TIMELINE, name="tree: each node's status over time"),
                ),
                row_shares=[1, 2],  # the tree's ~30 lines in view without scrolling
            ),
            rrb.Vertical(
                rrb.TextLogView(origin="log", name="log"),
                *(rrb.TimeSeriesView(origin=f"plots/{name}", name=title) for name, title in PLOTS),
                rrb.Tabs(*(rrb.TextDocumentView(origin=f"blackboard/{key}", name=f"blackboard: {key}")
                           for key in WATCHED_KEYS)),
            ),
            column_shares=[5, 4, 3],  # the tree's text needs ~70 characters across at 1600 px
        ),
        collapse_panels=True,
    )


TIMELINE = "tree/timeline"  # a lane per node (tree order), its status over time
TREE_TEXT = "tree/text"  # the tree as text, each node's status and feedback at the current tick
TREE_TEXT_WIDTH = 60  # characters a line of it keeps (a long feedback message is cut): its view's width at 1600 px
TREE_TEXT_KEY = "[*] running   [✓] succeeded   [✕] failed   [-] not run (yet, or any more)"

LAYOUT_DX, LAYOUT_DY = 170.0, 90.0  # graph units between neighbouring leaves, and between levels
LEGEND = (("running", Status.RUNNING), ("succeeded", Status.SUCCESS), ("failed", Status.FAILURE),
          ("not run", Status.INVALID))


def tree_layout(root: Any) -> dict[Any, tuple[float, float]]:
    """Top-down positions of a tree's nodes by their ids: leaves side by side in order, each parent
    centred over its children, a level per depth."""
    positions: dict[Any, tuple[float, float]] = {}
    next_leaf = [0]

    def place(node: Any, depth: int) -> float:
        if node.children:
            xs = [place(child, depth + 1) for child in node.children]
            x = (min(xs) + max(xs)) / 2
        else:
            x, next_leaf[0] = next_leaf[0] * LAYOUT_DX, next_leaf[0] + 1
        positions[node.id] = (x, depth * LAYOUT_DY)
        return x

    place(root, 0)
    return positions


def tree_text(root: Any) -> str:
    """The tree as py_trees' text display draws it, each node with its status and feedback, as Markdown (monospace):
    what a person reads at a glance where the graph's labels are too small."""
    lines = [line if len(line) <= TREE_TEXT_WIDTH else line[:TREE_TEXT_WIDTH - 1] + "…"
             for line in py_trees.display.unicode_tree(root, show_status=True).splitlines() if line.strip()]
    return "\n".join(["```text", *lines, "```", "", TREE_TEXT_KEY])


def tree_labels(root: Any) -> dict[Any, str]:
    """A label per node, unique in the tree: its name; a name used twice, with its nearest named ancestor's;
    numbered when that is not enough."""
    nodes = list(root.iterate())
    parents = {child.id: node for node in nodes for child in node.children}
    counts: dict[str, int] = {}
    for node in nodes:
        counts[node.name] = counts.get(node.name, 0) + 1
    def named_ancestor(node: Any) -> Any:
        """The nearest ancestor a tree gave a name of its own (not just its type's)."""
        parent = parents.get(node.id)
        while parent is not None and parent.name == parent.node_type and parent.id in parents:
            parent = parents[parent.id]
        return parent

    labels, used = {}, set()
    for node in reversed(nodes):
        label = node.name
        ancestor = named_ancestor(node) if counts[node.name] > 1 else None
        if ancestor is not None:
            label = f"{node.name} · {ancestor.name}"
        base, n = label, 2
        while label in used:
            label, n = f"{base} ({n})", n + 1
        used.add(label)
        labels[node.id] = label
    return labels


@runtime_checkable
class DrawableWorld(Protocol):
    """A world the recorder can draw: its shapes, their poses, and the plotted quantities (the simulator)."""

    robot: Any

    def visual_shapes(self) -> list[Any]: ...

    def link_poses(self, links: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]: ...

    def opening(self) -> float: ...


def part_path(path: Path, number: int) -> Path:
    """The file of a recording's ``number``-th part (from 1): ``path`` itself, then ``NAME.part2.rrd``, ..."""
    return path if number == 1 else path.with_name(f"{path.stem}.part{number}{path.suffix}")


def recording_parts(path: Path) -> list[Path]:
    """Every file of the recording ``path`` on disk, in order: ``path``, then its parts (none when it was not
    written)."""
    parts: list[Path] = []
    while part_path(path, len(parts) + 1).exists():
        parts.append(part_path(path, len(parts) + 1))
    return parts


class Recorder(Observer):
    """An observer writing every episode of a run to an ``.rrd`` file (or a live viewer too); a run longer than
    ``PART_BYTES`` of recording goes on in parts (``parts``), begun at episode boundaries."""

    def __init__(self, path: Path, application: str = "handlebt", spawn: bool = False):
        self.path = path
        self.parts = [path]  # the files written, in order
        a_part = re.compile(rf"{re.escape(path.stem)}\.part\d+{re.escape(path.suffix)}")
        for stale in path.parent.glob(f"{glob.escape(path.stem)}.part*"):  # an earlier recording's, overwritten
            if a_part.fullmatch(stale.name):
                stale.unlink()
        # the batcher writes what was logged every 0.2 s: fewer, larger chunks than its 8 ms default
        batcher = rr.ChunkBatcherConfig(flush_tick=0.2, flush_num_bytes=8 * 1024 * 1024)
        self.rec = rr.RecordingStream(application, recording_id=f"{application}-{path.stem}", batcher_config=batcher)
        blueprint = default_blueprint()
        if spawn:
            try:
                self.rec.spawn(connect=False, default_blueprint=blueprint)
                self.rec.set_sinks(rr.FileSink(str(path)), rr.GrpcSink(), default_blueprint=blueprint)
            except Exception as exc:  # no viewer can start here (no display): the file is still written
                print(f"handlebt: could not start a rerun viewer ({exc}); recording to {path} only",
                      file=sys.stderr)
                spawn = False
        self._live = spawn  # a live viewer's stream is not cut in parts
        if not spawn:
            try:
                self.rec.save(path, default_blueprint=blueprint)
            except RuntimeError as exc:  # the file cannot take even its header: a full disk, a file too large
                raise InputError.at("record", f"cannot write {path}: {_cause(exc)}", line=0) from None
        self.failure: str | None = None  # why recording stopped before the run ended (None: it has not)
        self.tick_offset = 0
        self.time_offset = 0.0
        self._closed = self._finished = False
        self._ctx: Any = None
        self._buffer: dict[str, list[Any]] = {}
        self._shown: dict[tuple[str, str], Any] = {}  # what each entity last showed, by path and kind (_changed)
        self._lines: list[tuple[int, float, int, str, str]] = []  # text log lines not yet sent
        self._episode = 0
        self._episode_ended = False  # whether an episode has ended in this part (a new part begins only after one)
        self._sent_at = time.perf_counter()
        # the episode in progress (reset by _begin)
        self._statuses: list[Status] = []  # each node's status at the last tick, in tree order
        self._nodes: list[Any] = []
        self._ids: dict[Any, str] = {}
        self._labels: dict[Any, str] = {}
        self._lanes: dict[Any, str] = {}  # each node's lane in the state timeline
        self._positions: dict[Any, tuple[float, float]] = {}
        self._seen: dict[str, Any] = {}
        self._still: set[int] = set()  # links already sent that have not moved since
        self._frame: Any = None
        self._looks = 0  # looks so far in this episode
        self._ticks: list[int] = []
        self._times: list[float] = []
        self._now = (0, 0.0)
        self._stamped = False
        self._links: list[tuple[int, int]] = []
        self._link_paths: list[str] = []
        self._drawable = False

    # -- episode boundaries ------------------------------------------------------------------

    def tick(self, info: TickInfo) -> None:
        if self.failure is not None:
            return
        ctx = info.ctx
        if ctx is not self._ctx:
            self._begin(info)
        tick = self.tick_offset + ctx.clock.ticks
        self._now = (tick, self.time_offset + ctx.clock.now)
        self._stamped = False
        changed = self._log_tree(info.tree)
        if changed:  # behaviours write the blackboard and perceive on the tick they finish
            self._log_blackboard(ctx)
            self._log_perception(ctx, info.world)
            self._log_navigation(ctx)
        if changed or ctx.clock.ticks % WORLD_EVERY == 0:
            self._ticks.append(tick)
            self._times.append(self.time_offset + ctx.clock.now)
            self._buffer_world(info.world)
        if time.perf_counter() - self._sent_at >= SEND_EVERY:
            self._send_columns()

    def _begin(self, info: TickInfo) -> None:
        self._send_columns()
        if self._episode_ended and not self._live and self.failure is None and self._part_size() >= PART_BYTES:
            self._next_part()
        ctx, world = info.ctx, info.world
        self._ctx = ctx
        self._statuses = []
        self._seen = {}
        self._still = set()
        self._frame = None
        self._looks = 0
        self._ticks, self._times = [], []
        self._now = (self.tick_offset, self.time_offset)
        self._episode = info.episode
        self._stamped = False
        self.rec.set_time("tick", sequence=self.tick_offset)
        self.rec.set_time("sim_time", duration=self.time_offset)
        self.rec.set_time("episode", sequence=info.episode)
        self._say(f"episode {info.episode} (seed {ctx.seed}) begins", "INFO")
        self._log_tree_structure(info.tree.root)
        self._links, self._link_paths = [], []
        self._drawable = isinstance(world, DrawableWorld)
        if self._drawable:
            self._log_new("world", "z up", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
            for index, shape in enumerate(world.visual_shapes()):
                key = (shape.body, shape.link)
                if key not in self._links:
                    self._links.append(key)
                    self._link_paths.append(f"world/{shape.name}")
                # the robot is the same every episode; the scene's shapes are drawn again where they differ
                self._log_shape(f"world/{shape.name}/shape{index}", shape, static=shape.name.startswith("robot/"))

    def episode_end(self, result: Any) -> None:
        """Close the episode's timeline span: send what is buffered, log the outcome."""
        if self._ctx is None or self.failure is not None:
            return
        report = result.report
        opened = format_opening(report.opened, report.kind) if report is not None else "unknown"
        reason = f", {result.failure.get('reason')} at {result.failure.get('node')!r}" if result.failure else ""
        level = "INFO" if result.succeeded else "WARN"
        self._say(f"episode (seed {result.seed}) {result.status}: opened {opened}, {result.attempts} attempt(s)"
                  f"{reason}", level)
        self._send_columns()
        self._episode_ended = True
        self.tick_offset += result.ticks
        self.time_offset += result.sim_time + self._ctx.clock.dt
        self._ctx = None

    def _part_size(self) -> int:
        try:
            return self.parts[-1].stat().st_size
        except OSError:
            return 0

    def _next_part(self) -> None:
        """Finish this part's file and go on in the next; what the viewer showed on from earlier episodes (the
        robot, the tree, unchanged shapes) is logged again in it, so each part's data reads on its own."""
        path = part_path(self.path, len(self.parts) + 1)
        try:
            self.rec.flush(timeout_sec=10.0)
            # the layout (default blueprint) is the first part's alone: rerun 0.41 keeps two threads for every
            # stream it makes to send one, and the parts are opened together (alone, the viewer lays one out itself)
            self.rec.set_sinks(rr.FileSink(str(path)))
        except RuntimeError as exc:  # the part cannot be begun: a full disk, a folder gone
            self._stopped(f"cannot begin its part {path}: {_cause(exc)}")
            return
        self.parts.append(path)
        self._shown = {}
        self._episode_ended = False

    def close(self) -> None:
        """Write what is buffered, finish the file, and let the stream's threads go."""
        if self._closed:
            return
        self._closed = True
        self._send_columns()
        self._finish()
        # rerun 0.41 keeps a dropped stream's batcher and sender threads until orphaned streams are swept. (The stream
        # it makes for the default blueprint keeps its two all the same: a process gains two threads per recorded run)
        del self.rec
        rerun_bindings.flush_and_cleanup_orphaned_recordings()

    # -- the tree ----------------------------------------------------------------------------

    def _log(self, path: str, *data: Any) -> None:
        """Log at this tick's time (set on the stream only when something is logged)."""
        if not self._stamped:
            self.rec.set_time("tick", sequence=self._now[0])
            self.rec.set_time("sim_time", duration=self._now[1])
            self._stamped = True
        self.rec.log(path, *data)

    def _log_new(self, path: str, shows: Any, *data: Any, static: bool = False) -> None:
        """Log ``data`` unless the last of its kind logged at ``path`` showed the same (``shows``, comparable):
        what is the same from one episode or look to the next (the robot, the tree's edges, the camera's
        intrinsics) is logged once, and the viewer shows it on until it changes."""
        if self._changed(path, type(data[0]).__name__, shows):
            if static:
                self.rec.log(path, *data, static=True)
            else:
                self._log(path, *data)

    def _changed(self, path: str, kind: str, shows: Any) -> bool:
        """Whether ``path``'s last ``kind`` of data showed other than ``shows`` (or none was logged); remembers it."""
        if (path, kind) in self._shown and self._shown[(path, kind)] == shows:
            return False
        self._shown[(path, kind)] = shows
        return True

    def _say(self, text: str, level: str) -> None:
        """A line of the text log, at this tick's time: buffered, sent with the world's state."""
        self._lines.append((self._now[0], self._now[1], self._episode, text, level))

    def _log_tree_structure(self, root: Any) -> None:
        self._nodes = list(root.iterate())
        self._ids = {node.id: f"{i}:{node.name}" for i, node in enumerate(self._nodes)}
        self._labels = tree_labels(root)
        self._positions = tree_layout(root)
        edges = [(self._ids[node.id], self._ids[child.id]) for node in self._nodes for child in node.children]
        self._log_new("tree", edges, rr.GraphEdges(edges, graph_type="directed"))
        width = len(str(len(self._nodes)))
        self._lanes = {node.id: TIMELINE + "/" + rr.escape_entity_path_part(f"{i:0{width}d} {self._labels[node.id]}")
                       for i, node in enumerate(self._nodes)}
        configuration = rr.StateConfiguration(values=[s.value for _, s in LEGEND], labels=[n for n, _ in LEGEND],
                                              colors=[STATUS_COLOURS[s] for _, s in LEGEND])
        for lane in self._lanes.values():
            self._log_new(lane, "legend", configuration, static=True)
        legend = list(LEGEND)
        self._log_new("tree/legend", "legend", rr.GraphNodes([f"legend:{name}" for name, _ in legend],
                                                  labels=[name for name, _ in legend],
                                                  colors=[STATUS_COLOURS[status] for _, status in legend],
                                                  positions=[(-LAYOUT_DX + i * LAYOUT_DX, -LAYOUT_DY)
                                                             for i in range(len(legend))]))
        self._log_node_colours()

    def _log_node_colours(self) -> None:
        ids = [self._ids[node.id] for node in self._nodes]
        self._log("tree", rr.GraphNodes(ids, labels=[self._labels[node.id] for node in self._nodes],
                                           positions=[self._positions[node.id] for node in self._nodes],
                                           colors=[STATUS_COLOURS[node.status] for node in self._nodes]))

    def _log_tree(self, tree: py_trees.trees.BehaviourTree) -> bool:
        """Log status transitions; whether any status changed this tick."""
        statuses = [node.status for node in self._nodes]
        before = self._statuses or [Status.INVALID] * len(statuses)
        if statuses == before:
            return False
        self._statuses = statuses
        for node, was, now in zip(self._nodes, before, statuses, strict=True):
            if now == was or (node.children and now == Status.INVALID):
                continue
            self._log(self._lanes[node.id], rr.StateChange(state=now.value))
            message = f" — {node.feedback_message}" if node.feedback_message else ""
            level = "WARN" if now == Status.FAILURE else "DEBUG" if node.children else "INFO"
            self._say(f"{node.name}: {was.value} → {now.value}{message}", level)
        self._log_node_colours()
        self._log(TREE_TEXT, rr.TextDocument(tree_text(tree.root), media_type=rr.MediaType.MARKDOWN))
        return True

    # -- the blackboard and what behaviours perceived or sampled -----------------------------

    def _log_blackboard(self, ctx: Any) -> None:
        for key in WATCHED_KEYS:
            value = ctx.blackboard.get(key, None)
            if value is None or value is self._seen.get(key):  # behaviours write new values, never mutate
                continue
            self._seen[key] = value
            value = shown = json_form(value)
            if isinstance(value, dict):
                shown = {k: v for k, v in value.items() if k not in ("box", "gaussian")}
            self._log(f"blackboard/{key}", rr.TextDocument(json.dumps(shown, indent=1, default=str)))
            if key == "grasp":
                self._log_grasp(value, ctx.record.attempts)

    def _log_navigation(self, ctx: Any) -> None:
        """The robot's own map of the floor (occupied cells, in its odometry frame) and the way it planned across
        it, when they change."""
        grid = ctx.blackboard.get(MAP_KEY, None)
        if isinstance(grid, OccupancyGrid) and self._seen.get(MAP_KEY) != grid.looks:
            self._seen[MAP_KEY] = grid.looks
            cells = grid.occupied_centres()
            self._log("world/robot_map", rr.Points3D(np.column_stack([cells, np.full(len(cells), 0.01)]),
                                                     radii=0.02, colors=[(90, 120, 200)]))
        path = ctx.blackboard.get(PATH_KEY, None)
        if isinstance(path, list) and path and path is not self._seen.get(PATH_KEY):
            self._seen[PATH_KEY] = path
            self._log("world/robot_path", rr.LineStrips3D([[(x, y, 0.03) for x, y in path]], radii=0.01,
                                                          colors=[(255, 160, 40)]))

    def _log_grasp(self, grasp: dict[str, Any], attempts: list[Any]) -> None:
        # unlabelled: the look's box label is beside it (the source is in the blackboard view)
        self._log("world/grasp/current", rr.Points3D([grasp["world"]], radii=0.006, colors=[(255, 230, 0)]))
        past = attempts[:-1]
        if past:
            colours = [OUTCOME_COLOURS[a.outcome] for a in past]
            self._log("world/grasp/history", rr.Points3D([a.world for a in past], radii=0.004,
                                                            colors=colours, labels=[str(a.outcome) for a in past]))
        gaussian = grasp.get("gaussian")
        box = grasp.get("box")
        if gaussian and box:
            rotation = np.asarray(box["rotation"])
            values, vectors = np.linalg.eigh(np.asarray(gaussian["covariance"]))
            axes = rotation @ vectors
            if np.linalg.det(axes) < 0:
                axes[:, 0] = -axes[:, 0]
            centre = np.asarray(box["centre"]) + rotation @ np.asarray(gaussian["mean"])
            self._log("world/grasp/gaussian", rr.Ellipsoids3D(
                centers=[centre], half_sizes=[2 * np.sqrt(np.maximum(values, 0))],
                quaternions=[_quaternion(axes)], colors=[(80, 160, 255)]))

    def _log_perception(self, ctx: Any, world: Any) -> None:
        frame = ctx.sensors.get("head_camera")
        if frame is None or frame is self._frame:
            return
        self._frame = frame
        height, width = frame.depth.shape
        pose = frame.camera_to_world
        if self._drawable and MAST in self._link_paths:  # the camera's pose relative to the mast's link
            position, quaternion = world.link_poses([self._links[self._link_paths.index(MAST)]])
            link = np.eye(4)
            link[:3, :3], link[:3, 3] = _rotation(quaternion[0]), position[0]
            pose = np.linalg.inv(link) @ pose
        self._log(CAMERA, rr.Transform3D(translation=pose[:3, 3], mat3x3=pose[:3, :3]))  # computed: never quite equal
        self._log_new(CAMERA, (np.asarray(frame.intrinsics).tobytes(), width, height),
                      rr.Pinhole(image_from_camera=frame.intrinsics, width=width, height=height,
                                 camera_xyz=rr.ViewCoordinates.RDF, image_plane_distance=0.3))
        self._log(f"{CAMERA}/rgb", rr.Image(frame.rgb))
        # the frame the robot received, noise and holes and all; a pixel without a reading is 0, rerun's "none"
        self._log(f"{CAMERA}/depth", rr.DepthImage(np.where(frame.valid_depth(), frame.depth, 0.0).astype(np.float32),
                                                   meter=1.0))
        detections = json_form(ctx.blackboard.get("detections", None) or [])
        labels = [f"{d.get('class')} {d.get('score', 0):.2f}" for d in detections]
        self._log(f"{CAMERA}/rgb/detections", rr.Boxes2D(
            array=[d["box2d"] for d in detections] or np.zeros((0, 4)), array_format=rr.Box2DFormat.XYXY,
            labels=labels))
        boxes = [d["box"] for d in detections]
        self._looks += 1  # each look's boxes stay where they were seen, under their own entity
        self._log(f"world/looks/look{self._looks}", rr.Boxes3D(
            centers=[b["centre"] for b in boxes] or np.zeros((0, 3)),
            half_sizes=[b["half_extents"] for b in boxes] or np.zeros((0, 3)),
            quaternions=[_quaternion(np.asarray(b["rotation"])) for b in boxes] or np.zeros((0, 4)),
            labels=[f"look {self._looks}: {label}" for label in labels], colors=[(255, 140, 0)] * len(boxes)))

    # -- the world, buffered -----------------------------------------------------------------

    def _buffer_world(self, world: Any) -> None:
        if not self._drawable:
            return
        positions, quaternions = world.link_poses(self._links)
        self._buffer.setdefault("positions", []).append(positions)
        self._buffer.setdefault("quaternions", []).append(quaternions)
        gap, force = world.robot.finger_readings()
        self._buffer.setdefault("opening", []).append(world.opening())
        self._buffer.setdefault("gripper_force", []).append(force)
        self._buffer.setdefault("finger_gap", []).append(1000 * gap)  # mm

    def _stopped(self, why: str) -> None:
        """Stop recording for the rest of the run, saying why once; what was written stays readable."""
        if self.failure is None:
            self.failure = why
            print(f"handlebt: recording to {self.path} stopped: {why}; the file keeps what was recorded before, "
                  "and the run goes on", file=sys.stderr, flush=True)

    def _finish(self) -> None:
        """Write what the stream holds and finish the file (once)."""
        if self._finished:
            return
        self._finished = True
        try:
            self.rec.flush(timeout_sec=10.0)  # a live viewer that went away must not hold the run forever
        except RuntimeError as exc:  # rerun's writer gave up mid-run (the disk filled, the file grew too large)
            self._stopped(f"rerun could not write all of it ({_cause(exc)}: is the disk full?)")
        self.rec.disconnect()

    def _disk_full(self) -> bool:
        try:
            free = shutil.disk_usage(self.path.parent).free
        except OSError:
            return False
        if free >= DISK_RESERVE:
            return False
        self._stopped(f"its disk has {free / 2**20:.0f} MB free, less than the {DISK_RESERVE / 2**20:.0f} MB the "
                      "recorder leaves")
        self._finish()
        return True

    def _send_columns(self) -> None:
        self._sent_at = time.perf_counter()
        if self.failure is not None or self._disk_full():
            return
        if self._lines:
            ticks, times, episodes, texts, levels = zip(*self._lines, strict=True)
            self.rec.send_columns("log", indexes=[rr.TimeColumn("tick", sequence=ticks),
                                                  rr.TimeColumn("sim_time", duration=times),
                                                  rr.TimeColumn("episode", sequence=episodes)],
                                  columns=rr.TextLog.columns(text=texts, level=levels))
            self._lines = []
        ticks = self._ticks  # type: ignore[assignment]
        if not ticks:
            return
        indexes = [rr.TimeColumn("tick", sequence=ticks), rr.TimeColumn("sim_time", duration=self._times)]
        if self._buffer.get("positions"):
            positions = np.stack(self._buffer["positions"])  # samples × links × 3
            quaternions = np.stack(self._buffer["quaternions"])
            moving = (np.ptp(positions, axis=0).max(axis=1) > 1e-6) | (np.ptp(quaternions, axis=0).max(axis=1) > 1e-6)
            first = [rr.TimeColumn("tick", sequence=ticks[:1]), rr.TimeColumn("sim_time", duration=self._times[:1])]
            for i, (path, moved) in enumerate(zip(self._link_paths, moving.tolist(), strict=True)):
                if not moved and i in self._still:
                    continue  # a link that stays put (the cabinet, a closed drawer) is not sent again
                if moved:
                    self._still.discard(i)
                    self.rec.send_columns(path, indexes=indexes,
                                          columns=_pose_columns(positions[:, i], quaternions[:, i]))
                else:
                    self._still.add(i)
                    self.rec.send_columns(path, indexes=first,
                                          columns=_pose_columns(positions[:1, i], quaternions[:1, i]))
            for name, _ in PLOTS:
                self.rec.send_columns(f"plots/{name}", indexes=indexes,
                                      columns=[_column(rr.components.ScalarBatch, rr.Scalars.descriptor_scalars(),
                                                       self._buffer[name])])
        self._buffer = {}
        self._ticks, self._times = [], []

    def _log_shape(self, path: str, shape: Any, static: bool) -> None:
        drawn = (shape.geometry, shape.size, shape.mesh, shape.position, shape.quaternion, shape.rgba)
        if not self._changed(path, "shape", drawn):  # as the last episode drew it (not which body it is)
            return
        colour = [int(255 * c) for c in shape.rgba]
        self.rec.log(path, rr.Transform3D(translation=shape.position, quaternion=shape.quaternion), static=static)
        if shape.geometry == "box":
            geometry = rr.Boxes3D(half_sizes=[np.asarray(shape.size) / 2], colors=[colour], fill_mode="solid")
        elif shape.geometry == "cylinder":
            geometry = rr.Cylinders3D(lengths=[shape.size[0]], radii=[shape.size[1]], colors=[colour],  # type: ignore[assignment]
                                      fill_mode="solid")
        elif shape.geometry == "sphere":
            geometry = rr.Ellipsoids3D(half_sizes=[[shape.size[0]] * 3], colors=[colour], fill_mode="solid")  # type: ignore[assignment]
        elif shape.geometry == "mesh" and Path(shape.mesh).is_file():
            geometry = rr.Asset3D(path=shape.mesh)  # type: ignore[assignment]
        else:
            return
        self.rec.log(path, geometry, static=static)


def _column(batch: type, descriptor: Any, values: Any) -> Any:
    """One component's values over time, as the column ``rr.<Archetype>.columns`` makes of them, built from
    the component directly: the same column in a quarter of the time (an archetype's ``columns`` checks
    and converts every field it has). Use it for what is sent every flush."""
    return batch(values).described(descriptor).partition()


def _pose_columns(positions: np.ndarray, quaternions: np.ndarray) -> list[Any]:
    """A link's poses over time: the translation and quaternion columns of ``rr.Transform3D.columns``."""
    return [_column(rr.components.Translation3DBatch, rr.Transform3D.descriptor_translation(), positions),
            _column(rr.components.RotationQuatBatch, rr.Transform3D.descriptor_quaternion(), quaternions)]


def _rotation(quaternion: np.ndarray) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    return Rotation.from_quat(quaternion).as_matrix()


def _quaternion(rotation: np.ndarray) -> list[float]:
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(rotation).as_quat().tolist()


def _cause(exc: BaseException) -> str:
    """The operating system's reason inside one of rerun's errors (``... No space left on device (os error 28)``)."""
    text = str(exc)
    for code in (28, 27, 13, 30):  # ENOSPC, EFBIG, EACCES, EROFS
        if f"(os error {code})" in text:
            return os.strerror(code)
    return text
