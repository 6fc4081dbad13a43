"""``handlebt recording stills``: what rerun's viewer shows of a recording, as PNGs; ``handlebt recording mend``:
a recording cut off mid-write (a killed run, a full disk) made readable up to its last whole message."""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any

from handlebt.executive.cli.arguments import EXIT_OK, option_error


def register(sub: Any) -> None:
    recording = sub.add_parser("recording", help="look at a recording: stills rendered by rerun's viewer; mend one "
                                                 "cut off mid-write")
    actions = recording.add_subparsers(dest="action", required=True, metavar="ACTION")
    stills = actions.add_parser("stills", help="screenshots of a recording at chosen ticks (or its key moments)")
    stills.add_argument("recording", help="the .rrd file `handlebt run` wrote")
    stills.add_argument("--out", required=True, metavar="DIR", help="folder for the PNGs")
    stills.add_argument("--ticks", metavar="T,T,...",
                        help="ticks to show (default: every look, approach done, grasp closed, pull done, the end; "
                             "from the .btlog beside the recording)")
    stills.add_argument("--window-size", default="1600x1000", metavar="WxH", help="viewer size (default 1600x1000)")
    stills.set_defaults(handler=stills_command)
    mend = actions.add_parser("mend", help="a recording cut off mid-write (the run killed, the disk full): a copy "
                                           "holding every whole message, which rerun reads")
    mend.add_argument("recording", help="the cut-off .rrd file (left as it is)")
    mend.add_argument("--out", metavar="FILE", help="the mended copy (default: NAME.mended.rrd beside it)")
    mend.set_defaults(handler=mend_command)


def mend_command(args: argparse.Namespace) -> int:
    from handlebt.executive.observers.mending import RecordingError, mend_recording

    recording = Path(args.recording)
    if not recording.is_file():
        raise option_error("recording", f"no such recording: {recording}")
    try:
        mended = mend_recording(recording, Path(args.out) if args.out else None)
    except RecordingError as exc:
        raise option_error("recording", str(exc)) from None
    if mended.out is None:
        print(f"{recording} reads whole; nothing to mend")
    else:
        print(f"wrote {mended.out}: the first {mended.kept} of {mended.size} bytes, every message {recording} holds "
              "whole")
    return EXIT_OK


def stills_command(args: argparse.Namespace) -> int:
    from handlebt.executive.observers.stills import Moment, key_moments, render_stills
    from handlebt.sim.world import SimWorld

    recording = Path(args.recording)
    if not recording.is_file():
        raise option_error("recording", f"no such recording: {recording}")
    if not re.fullmatch(r"\d{2,5}x\d{2,5}", args.window_size):
        raise option_error("--window-size", f"expected WIDTHxHEIGHT such as 1600x1000, got {args.window_size!r}")
    if args.ticks:
        try:
            moments = [Moment(int(t), "tick") for t in args.ticks.split(",")]
        except ValueError:
            raise option_error("--ticks", f"expected whole numbers separated by commas, got {args.ticks!r}") from None
    else:
        btlog = recording.with_suffix(".btlog")
        if not btlog.is_file():
            raise option_error("--ticks", f"no replay log {btlog} to find the key moments in; give --ticks")
        moments = key_moments(btlog, SimWorld.control_dt)
    for path in render_stills(recording, Path(args.out), moments, args.window_size):
        print(f"wrote {path}", flush=True)
    return EXIT_OK
