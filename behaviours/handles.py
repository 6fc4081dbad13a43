"""Reading the handle and grasp values that behaviours pass each other on the blackboard.

``detect_handle`` writes a list of ``Handle``, ``select_handle`` one of them
as ``handle``, ``sample_grasp`` a ``GraspSample`` as ``grasp``. A tree (or a
tree test) may also write their JSON form (mappings with ``class``, ``box``, ...). Use ``handle_of``,
``perceived_handle`` and ``grasp_target`` to read either back, with a clear error when a tree
passes something else.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handlebt.executive.core.behaviour import Action, ParameterError
from handlebt.models.articulation import ArticulationModel
from handlebt.models.geometry import OrientedBox
from handlebt.models.handle import GraspSample, Handle
from handlebt.models.task import ArticulationKind


def _handle(value: Any, what: str) -> Handle:
    if isinstance(value, Handle):
        return value
    if not isinstance(value, dict) or not isinstance(value.get("box"), dict):
        raise ParameterError(f"{what} is not a handle detection (a mapping with a 'box'); "
                             "pass what select_handle wrote, e.g. \"{handle}\"")
    try:
        handle = Handle.from_json(value)
    except (KeyError, TypeError, ValueError) as exc:
        raise ParameterError(f"{what} needs a 'class', a 'box' with centre, rotation and half_extents, and an "
                             f"'opens' that is a kinematic model where it has one ({type(exc).__name__}: "
                             f"{exc})") from None
    box = handle.box
    if box.centre.shape != (3,) or box.rotation.shape != (3, 3) or box.half_extents.shape != (3,):
        raise ParameterError(f"{what}: its 'box' has the wrong shape")
    return handle


def perceived_handles(value: Any, what: str) -> list[Handle]:
    """A list of handles (what ``detect_handle`` wrote, or their JSON form); ParameterError if not one."""
    if not isinstance(value, list):
        raise ParameterError(f"{what} must be the list detect_handle writes")
    return [_handle(item, f"{what}[{index}]") for index, item in enumerate(value)]


def perceived_handle(behaviour: Action, key: str = "handle") -> Handle:
    """The handle a parameter names (``"{handle}"``), typed."""
    return _handle(behaviour.param(key), f"parameter {key!r}")


def grasp_target(behaviour: Action, key: str = "grasp") -> tuple[np.ndarray, OrientedBox]:
    """The grasp's world position and the handle box it was sampled in."""
    grasp = behaviour.param(key)
    if not isinstance(grasp, GraspSample):
        if not isinstance(grasp, dict) or not isinstance(grasp.get("box"), dict):
            raise ParameterError(f"parameter {key!r} is not a grasp sample (a mapping with 'world' and 'box'); "
                                 "pass what sample_grasp wrote, e.g. \"{grasp}\"")
        try:
            grasp = GraspSample.from_json({"position": grasp.get("world"), **grasp})
        except (KeyError, TypeError, ValueError):
            raise ParameterError(f"parameter {key!r} is not a grasp sample: 'world' must be three numbers and "
                                 "'box' a box with centre, rotation and half_extents") from None
    return np.asarray(grasp.world, dtype=float), grasp.box


def handle_of(behaviour: Action, key: str = "handle") -> tuple[OrientedBox, ArticulationModel | None]:
    """The handle's box and what the robot estimated it belongs to (``None``: not estimated).

    ``detect_handle`` estimates the kinematics from the panel around each handle it sees (a drawer's
    axis, a door's hinge) and writes it as the detection's ``opens``.
    """
    handle = perceived_handle(behaviour, key)
    return handle.box, handle.opens


def perceived_class(behaviour: Action, key: str = "handle") -> str | None:
    """The class the detector gave the handle a behaviour's ``key`` parameter holds (None: not a detection)."""
    value = behaviour.param(key)
    return value.handle_class if isinstance(value, Handle) else value.get("class") if isinstance(value, dict) else None


def is_knob(behaviour: Action, key: str = "handle") -> bool:
    """Whether the handle was perceived as a round knob (its grasp is checked as a sphere's)."""
    return perceived_class(behaviour, key) == "knob"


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
    (``lever_frame``)."""
    along = box.rotation[:, 1]
    pivot = box.centre - (box.half_extents[1] - LEVER_SHAFT_INSET) * along
    axis = box.rotation[:, 0].copy()
    if np.cross(axis, along)[2] > 0:
        axis = -axis
    return pivot, axis


def bar_thickness(box: OrientedBox) -> float:
    """How thick the handle looks where the fingers close on it (m): both the box's depth (from the fitted
    cross-section) and its width across measure a round bar; their mean."""
    return float(box.half_extents[0] + box.half_extents[2])
