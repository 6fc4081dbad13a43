"""Mend a recording cut off mid-write (the process killed, the disk full): keep every message it holds whole.

Use ``mend_recording`` (``handlebt recording mend``) on an ``.rrd`` file that rerun's readers refuse because
its last message is cut short. rerun writes a recording as a stream of framed messages, so a file cut anywhere
holds every message before the cut whole; the mended copy is the file up to the start of the cut message. The
original is left as it is.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from pathlib import Path

from rerun.chunk import RrdReader

CUT_MESSAGE = re.compile(r"Message payload \(start (\d+), length \d+\) exceeds file size \((\d+)\)")
"""How rerun 0.41's reader reports a message cut short by the end of the file."""
FRAME_HEADER = 16
"""Bytes of rerun's header before each message's payload (its kind and its length, eight bytes each)."""


@dataclass(frozen=True)
class Mended:
    """What ``mend_recording`` did: ``out`` holds ``kept`` bytes of the original's ``size`` and reads whole
    (``out`` is None when the recording needed no mending)."""

    out: Path | None
    kept: int
    size: int


class RecordingError(ValueError):
    """The file is not a recording rerun can read, even cut back (the message says why)."""


def _read_error(path: Path) -> str | None:
    """None when rerun reads every chunk of the file, else its reader's error."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a file without its footer warns, then is scanned
            for _ in RrdReader(path).stream():
                pass
    except (RuntimeError, ValueError, OSError) as exc:
        return str(exc)
    return None


def mend_recording(path: Path, out: Path | None = None) -> Mended:
    """Write ``out`` (default ``NAME.mended.rrd`` beside it) as ``path`` up to the message the end of the file cut
    short, and check that it reads; RecordingError when the file is damaged otherwise."""
    size = path.stat().st_size
    error = _read_error(path)
    if error is None:
        return Mended(None, size, size)
    cut = CUT_MESSAGE.search(error)
    if cut is None or int(cut.group(2)) != size:
        raise RecordingError(f"{path} cannot be read, and not because its end was cut off: {error}")
    kept = int(cut.group(1)) - FRAME_HEADER
    out = out or path.with_name(f"{path.stem}.mended.rrd")
    with path.open("rb") as source, out.open("wb") as target:
        target.write(source.read(kept))
    still = _read_error(out)
    if still is not None:
        out.unlink()
        raise RecordingError(f"{path} cut back to its last whole message ({kept} bytes) still does not read: {still}")
    return Mended(out, kept, size)
