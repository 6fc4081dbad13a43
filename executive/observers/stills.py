"""Stills of a recording, rendered by rerun's own viewer: what a person opening the recording sees.

Use ``render_stills`` (``handlebt recording stills RUN.rrd --out DIR``). For each chosen tick the
recording is cut there (``rerun rrd split``), opened in the viewer with the recorder's layout and
the time cursor at the cut, and screenshotted (``--screenshot-to``); without a screen the viewer
runs under a virtual X display (``xvfb-run``). By default the ticks are the key moments the run's
replay log (``.btlog`` beside the recording) shows: every look, each approach done, grasp closed and
pull done, and the end.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from handlebt.executive.btcpp.btlog import read_btlog
from handlebt.executive.btcpp.vocabulary import BtStatus
from handlebt.executive.core.diagnostics import InputError

MOMENTS = {"detect_handle": "look", "approach": "approach done", "grasp": "grasp closed", "pull": "pull done"}
"""The nodes whose success is a key moment of an attempt, and what a still of it is called."""
DEFAULT_SIZE = "1600x1000"


@dataclass(frozen=True)
class Moment:
    """A tick worth a still, and what happened there."""

    tick: int
    label: str

    @property
    def file_name(self) -> str:
        return f"tick{self.tick:05d}-{'-'.join(self.label.split())}.png"


def key_moments(btlog: Path, dt: float) -> list[Moment]:
    """Every success of a key node in the replay log, and the log's last transition (the end)."""
    log = read_btlog(btlog)
    tags = {int(e.get("_uid")): e.tag for e in ET.fromstring(log.xml).iter() if e.get("_uid")}  # type: ignore[arg-type]
    moments = [Moment(round(t.time / dt), MOMENTS[tags[t.uid]]) for t in log.transitions
               if t.status == BtStatus.SUCCESS and tags.get(t.uid) in MOMENTS]
    if log.transitions:
        moments.append(Moment(round(log.transitions[-1].time / dt), "end"))
    unique: dict[int, Moment] = {}
    for moment in moments:
        unique.setdefault(moment.tick, moment)
    return sorted(unique.values(), key=lambda m: m.tick)


def _first_tick(part: Path) -> int:
    found = re.search(r"_(\d+)__\d+\.rrd$", part.name)
    return int(found.group(1)) if found else -1


def viewer_command() -> list[str]:
    """How to start rerun's viewer here: directly with a screen, under ``xvfb-run`` without one."""
    rerun = shutil.which("rerun")
    if rerun is None:
        raise InputError.at("recording stills", "rerun's viewer is not on PATH (pip install rerun-sdk)", line=0)
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or not sys.platform.startswith("linux"):
        return [rerun]
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        raise InputError.at("recording stills", "no screen (DISPLAY is not set) and no virtual one: install Xvfb "
                                                "(apt-get install xvfb; the viewer also needs a Vulkan driver such "
                                                "as mesa-vulkan-drivers) or run where there is a display", line=0)
    return [xvfb, "-a", "-s", "-screen 0 1920x1200x24", rerun]


def application_of(recording: Path) -> str:
    """The application id a recording was made under (the layout must be saved under the same)."""
    import rerun.chunk

    try:
        entries = rerun.chunk.RrdReader(str(recording)).recordings()
    except Exception as exc:  # rerun raises its own error types for a file that is not a recording
        raise InputError.at(str(recording), f"not a rerun recording: {exc}", line=0) from None
    if not entries:
        raise InputError.at(str(recording), "the file holds no recording", line=0)
    return entries[0].application_id


def render_stills(recording: Path, out: Path, moments: list[Moment], size: str = DEFAULT_SIZE,
                  timeout: float = 180.0) -> list[Path]:
    """Screenshot the recording at each moment; the PNGs written."""
    import rerun.blueprint as rrb

    from handlebt.executive.observers.recorder import default_blueprint

    viewer = viewer_command()
    application = application_of(recording)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with tempfile.TemporaryDirectory() as scratch:
        layout = Path(scratch) / "layout.rbl"
        blueprint = default_blueprint()
        rrb.Blueprint(blueprint.root_container, rrb.TimePanel(state="collapsed", play_state="following"),
                      collapse_panels=True).save(application, str(layout))
        for moment in moments:
            cut = Path(scratch) / str(moment.tick)
            cut.mkdir()
            split = subprocess.run([viewer[-1], "rrd", "split", "--output-dir", str(cut), "--timeline", "tick",
                                    "--time", str(moment.tick + 1), str(recording)], capture_output=True, text=True,
                                   timeout=timeout)
            # the parts are named <recording>_<first tick>__<end>.rrd: the earliest holds everything before the cut
            parts = sorted(cut.glob("*.rrd"), key=_first_tick)
            up_to = parts[:1]
            if split.returncode != 0 or not up_to:
                raise InputError.at(str(recording), f"rerun could not cut the recording at tick {moment.tick}: "
                                                    f"{(split.stderr or split.stdout).strip()[-300:]}", line=0)
            before = up_to[0]
            target = out / moment.file_name
            shot = subprocess.run([*viewer, str(before), str(layout), "--window-size", size, "--screenshot-to",
                                   str(target)], capture_output=True, text=True, timeout=timeout)
            if shot.returncode != 0 or not target.exists():
                raise InputError.at(str(recording), f"rerun's viewer took no screenshot: "
                                                    f"{(shot.stderr or shot.stdout).strip()[-300:]}", line=0)
            written.append(target)
    return written
