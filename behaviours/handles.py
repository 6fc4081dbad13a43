"""Reading the handle and grasp values that behaviours pass each other on the blackboard.

``detect_handle`` writes detections, ``select_handle`` one of them as ``handle``, ``sample_grasp`` a
``grasp``: plain mappings (lists, not arrays) so they print, compare and record well. Use
:func:`articulation_of` and :func:`grasp_target` to read them back with a clear error when a tree passes
something else.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from executive.core.behaviour import Action, ParameterError
from models.geometry import OrientedBox


def _box(value: Any, what: str) -> OrientedBox:
    if not isinstance(value, dict) or not isinstance(value.get("box"), dict):
        raise ParameterError(f"{what} is not a handle detection (a mapping with a 'box'); "
                             "pass what select_handle wrote, e.g. \"{handle}\"")
    try:
        box = OrientedBox.from_dict(value["box"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ParameterError(f"{what}: its 'box' needs centre, rotation and half_extents ({exc})") from None
    if box.centre.shape != (3,) or box.rotation.shape != (3, 3) or box.half_extents.shape != (3,):
        raise ParameterError(f"{what}: its 'box' has the wrong shape")
    return box


def grasp_target(behaviour: Action, key: str = "grasp") -> tuple[np.ndarray, OrientedBox]:
    """The grasp's world position and the handle box it was sampled in."""
    grasp = behaviour.param(key)
    box = _box(grasp, f"parameter {key!r}")
    try:
        position = np.asarray(grasp["world"], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise ParameterError(f"parameter {key!r} is not a grasp sample (a mapping with 'world'); "
                             "pass what sample_grasp wrote, e.g. \"{grasp}\"") from None
    if position.shape != (3,):
        raise ParameterError(f"parameter {key!r}: 'world' must be three numbers")
    return position, box


def articulation_of(behaviour: Action, key: str = "handle") -> tuple[OrientedBox, Any]:
    """The handle's box and the drawer or door it belongs to (``None`` when it belongs to nothing).

    ``detect_handle`` associates each detection with the robot's map of the scene when it sees it; the
    association holds after the handle has moved (a drawer pulled out).
    """
    handle = behaviour.param(key)
    box = _box(handle, f"parameter {key!r}")
    world = behaviour.world
    name = handle.get("articulation", "")
    if name:
        for art in world.articulations:
            if art.name == name:
                return box, art
    return box, (world.articulation_at(box.centre) if "articulation" not in handle else None)
