"""Reading the handle and grasp values that behaviours pass each other on the blackboard.

``detect_handle`` writes detections, ``select_handle`` one of them as ``handle``, ``sample_grasp`` a
``grasp``: plain mappings (lists, not arrays) so they print, compare and record well. Use
:func:`handle_of` and :func:`grasp_target` to read them back with a clear error when a tree passes
something else.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handlebt.executive.core.behaviour import Action, ParameterError
from handlebt.models.articulation import ArticulationModel
from handlebt.models.geometry import OrientedBox
from handlebt.models.task import ArticulationKind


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


def handle_of(behaviour: Action, key: str = "handle") -> tuple[OrientedBox, ArticulationModel | None]:
    """The handle's box and what the robot estimated it belongs to (``None``: not estimated).

    ``detect_handle`` estimates the kinematics from the panel around each handle it sees (a drawer's
    axis, a door's hinge) and writes it as the detection's ``opens``.
    """
    handle = behaviour.param(key)
    box = _box(handle, f"parameter {key!r}")
    opens = handle.get("opens")
    if not isinstance(opens, dict):
        return box, None
    try:
        return box, ArticulationModel.from_json(opens)
    except (KeyError, TypeError, ValueError) as exc:
        raise ParameterError(f"parameter {key!r}: its 'opens' is not a kinematic model ({exc})") from None


def is_knob(behaviour: Action, key: str = "handle") -> bool:
    """Whether the handle was perceived as a round knob (its grasp is checked as a sphere's)."""
    handle = behaviour.param(key)
    return isinstance(handle, dict) and handle.get("class") == "knob"


def lever_frame(box: OrientedBox, opens: ArticulationModel) -> OrientedBox:
    """A lever's box in the lever's own frame: y from its shaft to its tip. A lever on a door points away
    from the door's free edge, toward the hinge (its shaft is at the edge end); elsewhere it is left as seen."""
    if opens.kind != ArticulationKind.DOOR:
        return box
    if box.rotation[:, 1] @ (opens.hinge_point - box.centre) >= 0:
        return box
    turned = box.rotation @ np.diag([1.0, -1.0, -1.0])  # half a turn about its x (the normal)
    return OrientedBox(box.centre, turned, box.half_extents)


LEVER_SHAFT_INSET = 0.012  # m: a lever's shaft is about this far in from its grip's inner end (door hardware)


def lever_shaft(box: OrientedBox) -> tuple[np.ndarray, np.ndarray]:
    """Where a lever turns: a point on its shaft and the shaft's axis (out of the door, signed so that a
    positive turn takes the grip's tip down). ``box`` is in the lever's frame, y from the shaft to the tip
    (:func:`lever_frame`)."""
    along = box.rotation[:, 1]
    pivot = box.centre - (box.half_extents[1] - LEVER_SHAFT_INSET) * along
    axis = box.rotation[:, 0].copy()
    if np.cross(axis, along)[2] > 0:
        axis = -axis
    return pivot, axis


PIXEL_WIDENING = 0.002  # m: a box's width across carries about a pixel's widening at the robot's distances


def bar_thickness(box: OrientedBox) -> float:
    """How thick the handle looks where the fingers close on it (m): both the box's depth (from the fitted
    cross-section) and its width across (less a pixel's widening) measure a round bar; their mean."""
    return float(box.half_extents[0] + box.half_extents[2] - PIXEL_WIDENING)
