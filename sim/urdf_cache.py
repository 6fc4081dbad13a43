"""Generated URDF files, written once per content into a temporary cache folder."""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path


def cached_urdf(text: str, stem: str) -> str:
    """The path of a file holding ``text``; written atomically, so parallel workers can share it."""
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    folder = Path(tempfile.gettempdir()) / "handlebt-urdf"
    folder.mkdir(exist_ok=True)
    path = folder / f"{stem}-{digest}.urdf"
    if not path.exists():
        partial = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        partial.write_text(text)
        partial.replace(path)
    return str(path)
