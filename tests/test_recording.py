"""A user watches a run in rerun: every episode is in the recording, and a killed run's file still reads."""

from __future__ import annotations

import collections
import itertools
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest
from rerun.chunk import RrdReader

import handlebt
from handlebt.executive.cli import main
from handlebt.executive.observers.mending import mend_recording

ROOT = Path(__file__).resolve().parent.parent
OPEN_DRAWER = str(ROOT / "trees" / "open_drawer.yaml")


def rows_by_entity(path: Path) -> tuple[dict[str, int], dict[str, set[str]]]:
    """Rows per entity path, and the timelines each entity is logged on."""
    rows: dict[str, int] = collections.Counter()
    timelines: dict[str, set[str]] = collections.defaultdict(set)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a file without its footer (a killed run) warns, then scans
        for chunk in RrdReader(path).stream():
            rows[chunk.entity_path] += chunk.num_rows
            timelines[chunk.entity_path].update(chunk.timeline_names)
    return rows, timelines


def test_a_run_records_the_tree_the_world_and_the_camera(tmp_path, capsys):
    path = tmp_path / "drawer.rrd"
    assert main(["run", OPEN_DRAWER, "--episodes", "2", "--seed", "3", "--record", str(path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["recording"] == str(path)
    ticks = sum(episode["ticks"] for episode in report["episodes"])
    rows, timelines = rows_by_entity(path)
    samples = rows["/plots/opening"]  # the world's state: every 4th tick and every tick a status changes
    assert ticks / 4 <= samples <= ticks / 2
    for moving in ("/world/robot/panda_hand", "/world/robot/panda_link4", "/plots/gripper_force", "/plots/finger_gap"):
        assert rows[moving] == samples
    assert 2 <= rows["/world/drawer/cabinet"] < samples / 4  # what never moves is sent once per flush at most
    assert rows["/world/drawer/drawer0"] > rows["/world/drawer/cabinet"]  # the drawer moves when pulled
    assert {"tick", "sim_time"} <= timelines["/plots/opening"]
    assert "episode" in timelines["/log"]  # episodes are told apart on their own timeline
    assert rows["/world/robot/head_camera/camera/rgb"] >= 2  # at least one look per episode
    assert rows["/world/robot/head_camera/camera/depth"] == rows["/world/robot/head_camera/camera/rgb"]
    assert rows["/world/robot/head_camera/camera/rgb/detections"] == rows["/world/robot/head_camera/camera/rgb"]
    looks = [name for name in rows if name.startswith("/world/looks/look")]
    assert looks and sum(rows[name] for name in looks) == rows["/world/robot/head_camera/camera/rgb"]  # kept apart
    attempts = sum(episode["attempts"] for episode in report["episodes"])
    assert rows["/world/grasp/current"] == attempts
    assert rows["/world/grasp/gaussian"] == attempts  # the shipped model: an ellipsoid per sample
    assert rows["/blackboard/handle"] >= 2 and rows["/blackboard/grasp"] == attempts
    assert rows["/tree"] > 4  # the graph's edges, then its node colours whenever a status changes
    lanes = [name for name in rows if name.startswith("/tree/timeline/")]
    assert len(lanes) >= 20 and all(rows[lane] >= 1 for lane in lanes)  # a lane per node, styled once per run
    root = max(lanes)  # lanes are numbered in py_trees' iteration order: the root comes last
    assert rows[root] == 1 + 2 * len(report["episodes"])  # its style, then running and its end in each episode
    assert rows["/log"] > 10
    assert any(name.startswith("/world/robot/panda_link3/shape") for name in rows)  # the arm's meshes
    # what is the same in every episode and look is logged once: the legend, the camera's intrinsics
    camera_looks = rows["/world/robot/head_camera/camera/rgb"]
    assert rows["/tree/legend"] == 1 and rows["/world/robot/head_camera/camera"] <= 1 + camera_looks


def test_a_long_run_is_recorded_in_parts_each_a_whole_recording(tmp_path, monkeypatch, capsys):
    """rerun's file writer holds memory for all it has written to an open file, so a long run goes on in a new file
    once a part is big enough; each part reads on its own, the robot and the tree in it."""
    from handlebt.executive.observers import recorder

    monkeypatch.setattr(recorder, "PART_BYTES", 1)  # a new part at every episode
    path = tmp_path / "long.rrd"
    (tmp_path / "long.part7.rrd").write_bytes(b"an earlier recording's part")
    (tmp_path / "long.party.rrd").write_bytes(b"not a part: kept")
    assert main(["run", OPEN_DRAWER, "--episodes", "3", "--seed", "3", "--record", str(path)]) == 0
    out = capsys.readouterr().out
    parts = [path, tmp_path / "long.part2.rrd", tmp_path / "long.part3.rrd"]
    assert f"recording: {path} and 2 more part(s) to long.part3.rrd" in out
    assert not (tmp_path / "long.part7.rrd").exists() and (tmp_path / "long.party.rrd").exists()
    episodes_seen = []
    for part in parts:
        rows, _ = rows_by_entity(part)
        assert rows["/tree"] >= 1 and rows["/tree/legend"] == 1  # the tree and its legend, again in each part
        assert any(name.startswith("/world/robot/panda_link3/shape") for name in rows)  # the robot's meshes too
        assert rows["/plots/opening"] > 30  # its episode's world
        episodes_seen.append(rows["/log"])
    assert all(lines >= 2 for lines in episodes_seen)  # each begins and ends an episode
    threads = []
    report = handlebt.run("open_drawer", episodes=3, record=path,
                          on_episode=lambda done: threads.append(len(os.listdir("/proc/self/task"))))
    assert report.recording_parts == parts  # a later recording to the same name drops the earlier's parts ...
    assert threads[1] == threads[2]  # ... and a new part holds no thread more than the last
    handlebt.run("open_drawer", episodes=2, record=path)
    assert not parts[2].exists()


def test_recording_is_on_by_default_and_can_be_turned_off(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(ROOT / "trees" / "smoke.yaml"), "--seed", "4"]) == 0
    out = capsys.readouterr().out
    assert "recording: runs/smoke-4.rrd (open it with: rerun runs/smoke-4.rrd)" in out
    assert (tmp_path / "runs" / "smoke-4.rrd").stat().st_size > 1000
    assert main(["run", str(ROOT / "trees" / "smoke.yaml"), "--seed", "5", "--no-record"]) == 0
    assert not (tmp_path / "runs" / "smoke-5.rrd").exists()
    assert main(["run", str(ROOT / "trees" / "smoke.yaml"), "--record", str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err


@pytest.mark.parametrize(("viewer_installed", "said"), [(True, "no display for a live viewer"),
                                                        (False, "no rerun viewer on PATH")])
def test_a_live_viewer_that_cannot_start_falls_back_to_the_file(tmp_path, monkeypatch, capsys, viewer_installed,
                                                                said):
    """Whether or not this machine has the viewer, --spawn without a display records to the file."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    if viewer_installed:  # a stand-in viewer: never started, since there is no display to start it on
        viewer = bin_dir / "rerun"
        viewer.write_text("#!/bin/sh\nexit 1\n")
        viewer.chmod(0o755)
    monkeypatch.setenv("PATH", str(bin_dir))
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    path = tmp_path / "live.rrd"
    assert main(["run", str(ROOT / "trees" / "smoke.yaml"), "--spawn", "--record", str(path)]) == 0
    assert said in capsys.readouterr().err
    assert rows_by_entity(path)[0]["/log"] >= 2


@pytest.mark.slow
@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
def test_an_interrupted_run_leaves_a_readable_recording(tmp_path, how):
    path = tmp_path / "interrupted.rrd"
    process = subprocess.Popen([sys.executable, "-m", "handlebt", "run", OPEN_DRAWER, "--episodes", "50",
                                "--record", str(path)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        if path.exists() and path.stat().st_size > 2_000_000:  # the meshes, then some ticks
            break
        time.sleep(0.2)
    time.sleep(1.0)
    process.send_signal(how)
    _, err = process.communicate(timeout=60)
    assert process.returncode == {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -9}[how], err
    assert "Traceback" not in err
    if how == signal.SIGKILL:  # killed mid-write, the file may end in a cut message, which rerun's reader refuses
        mended = mend_recording(path)
        path = mended.out or path
    rows, _ = rows_by_entity(path)
    assert rows["/world/robot/panda_hand"] >= 30 and rows["/plots/opening"] >= 30  # sent before the end
    assert rows["/log"] > 10


def test_a_recording_cut_mid_message_is_mended_to_every_whole_message_it_holds(tmp_path, capsys):
    whole = tmp_path / "whole.rrd"
    assert main(["run", OPEN_DRAWER, "--record", str(whole)]) == 0
    data = whole.read_bytes()
    cut = tmp_path / "cut.rrd"
    cut.write_bytes(data[:len(data) * 2 // 3])  # the process killed, or the disk full, two thirds of the way
    with pytest.raises(RuntimeError, match="exceeds file size"):
        rows_by_entity(cut)
    capsys.readouterr()
    assert main(["recording", "mend", str(cut)]) == 0
    assert f"wrote {tmp_path / 'cut.mended.rrd'}" in capsys.readouterr().out
    assert cut.read_bytes() == data[:len(data) * 2 // 3]  # the original is left as it was
    mended_rows, _ = rows_by_entity(tmp_path / "cut.mended.rrd")
    whole_rows, _ = rows_by_entity(whole)
    assert mended_rows["/tree"] >= 1  # the robot's meshes and the tree come first; the episode's data after
    assert 0 < sum(mended_rows.values()) < sum(whole_rows.values())
    assert main(["recording", "mend", str(whole)]) == 0
    assert "reads whole; nothing to mend" in capsys.readouterr().out
    (tmp_path / "junk.rrd").write_bytes(b"not a recording at all")
    assert main(["recording", "mend", str(tmp_path / "junk.rrd")]) == 2
    assert "not because its end was cut off" in capsys.readouterr().err


def _views(container) -> list:
    found = []
    for item in container.contents:
        found += _views(item) if hasattr(item, "contents") and not hasattr(item, "origin") else [item]
    return found


def test_the_default_layout_gives_each_thing_a_view_the_viewer_can_show():
    from handlebt.executive.observers.recorder import WATCHED_KEYS, default_blueprint

    views = _views(default_blueprint().root_container)
    kinds = [type(v).__name__ for v in views]
    assert kinds.count("TimeSeriesView") == 3  # opening, force, gap: each its own axis and units
    text = [v for v in views if type(v).__name__ == "TextDocumentView"]
    assert sorted(str(v.origin) for v in text) == sorted(["tree/text", *(f"blackboard/{k}" for k in WATCHED_KEYS)])
    (world,) = [v for v in views if type(v).__name__ == "Spatial3DView"]
    assert "- world/robot/head_camera/camera/depth" in str(world.contents)  # no depth point cloud over the scene
    cameras = [v for v in views if type(v).__name__ == "Spatial2DView"]
    assert len(cameras) == 2 and any("depth" in str(v.contents) for v in cameras)
    (timeline,) = [v for v in views if type(v).__name__ == "StateTimelineView"]  # a lane per node
    (graph,) = [v for v in views if type(v).__name__ == "GraphView"]
    assert str(timeline.origin) == "tree/timeline" and "- tree/timeline/**" in str(graph.contents)


def test_the_tree_reads_as_text_with_each_nodes_status_and_feedback():
    """The graph's labels are small at a glance; the text view of the tree is what a person reads."""
    import py_trees

    from handlebt.executive.observers.recorder import TREE_TEXT_WIDTH, tree_text

    root = py_trees.composites.Sequence("open", memory=True, children=[
        py_trees.behaviours.Success("detect_handle"), py_trees.behaviours.Running("approach")])
    root.tick_once()
    root.children[1].feedback_message = "reach " + "x" * 200
    text = tree_text(root)
    assert text.startswith("```text\n") and "[✓] succeeded" in text
    assert "detect_handle [✓]" in text and "approach [*] -- reach" in text
    drawn = text.split("```")[1].splitlines()[1:]  # the tree, inside its code block
    assert max(len(line) for line in drawn) <= TREE_TEXT_WIDTH


def test_the_tree_is_drawn_top_down_with_a_label_each_and_a_legend():
    import numpy as np

    from handlebt.executive.cli.arguments import load
    from handlebt.executive.core.builder import build_tree
    from handlebt.executive.core.context import BlackboardView, EpisodeContext, SimClock
    from handlebt.executive.observers.recorder import LEGEND, tree_labels, tree_layout

    tree = load(str(ROOT / "trees" / "open_drawer.yaml"))
    root = build_tree(tree.root, EpisodeContext(None, SimClock(1 / 60), np.random.default_rng(0), BlackboardView(),
                                                tree.path.parent))
    nodes = list(root.iterate())
    labels, positions = tree_labels(root), tree_layout(root)
    assert len(set(labels.values())) == len(nodes)  # no two nodes share a label (release, retreat, verify ...)
    for node in nodes:
        for child in node.children:
            assert positions[child.id][1] > positions[node.id][1]  # children below their parent
    leaves = sorted(positions[n.id][0] for n in nodes if not n.children)
    assert min(b - a for a, b in itertools.pairwise(leaves)) > 100  # leaves side by side, apart
    assert [name for name, _ in LEGEND] == ["running", "succeeded", "failed", "not run"]


def test_stills_come_at_the_key_moments_of_the_run(tmp_path):
    from handlebt.executive.observers.stills import key_moments

    path = tmp_path / "run.rrd"
    assert main(["run", str(ROOT / "trees" / "open_drawer.yaml"), "--record", str(path), "--set", "model=null"]) == 0
    moments = key_moments(path.with_suffix(".btlog"), 1 / 60)
    labels = [m.label for m in moments]
    assert labels[0] == "look" and "approach done" in labels and "grasp closed" in labels
    assert labels[-1] in ("pull done", "end")
    assert [m.tick for m in moments] == sorted({m.tick for m in moments})
    assert labels.index("approach done") < labels.index("grasp closed")


def test_stills_without_a_screen_or_a_virtual_one_say_what_to_install(tmp_path, monkeypatch, capsys):
    recording = tmp_path / "r.rrd"
    recording.write_bytes(b"x")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "rerun").write_text("#!/bin/sh\nexit 0\n")
    (bin_dir / "rerun").chmod(0o755)
    monkeypatch.setenv("PATH", str(bin_dir))
    assert main(["recording", "stills", str(recording), "--out", str(tmp_path / "s"), "--ticks", "3"]) == 2
    assert "install Xvfb" in capsys.readouterr().err
    assert main(["recording", "stills", str(tmp_path / "none.rrd"), "--out", "s"]) == 2
    assert main(["recording", "stills", str(recording), "--out", "s", "--ticks", "a,b"]) == 2


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xvfb-run") is None and not os.environ.get("DISPLAY"), reason="needs a screen or Xvfb")
def test_stills_are_what_reruns_viewer_shows(tmp_path):
    path = tmp_path / "run.rrd"
    assert main(["run", str(ROOT / "trees" / "smoke.yaml"), "--record", str(path)]) == 0
    assert main(["recording", "stills", str(path), "--out", str(tmp_path / "stills"), "--ticks", "0,20",
                 "--window-size", "800x500"]) == 0
    shots = sorted((tmp_path / "stills").glob("*.png"))
    assert [p.name for p in shots] == ["tick00000-tick.png", "tick00020-tick.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 20_000 for p in shots)


def test_link_poses_go_out_as_reruns_own_transform_columns():
    """The recorder builds each moving link's pose columns itself (cheaper): they are rerun's, field for field."""
    import numpy as np
    import rerun as rr

    from handlebt.executive.observers.recorder import _pose_columns

    rng = np.random.default_rng(0)
    positions, quaternions = rng.normal(size=(7, 3)), rng.normal(size=(7, 4))
    theirs = rr.Transform3D.columns(translation=positions, quaternion=quaternions)
    ours = _pose_columns(positions, quaternions)

    def by_component(columns) -> list:
        return sorted(((str(column.descriptor), column.as_arrow_array()) for column in columns), key=lambda c: c[0])

    assert by_component(ours) == by_component(theirs)  # pyarrow arrays compare by value
    assert by_component(_pose_columns(positions, quaternions[::-1])) != by_component(theirs)
