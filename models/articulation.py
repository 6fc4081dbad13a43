"""How what a handle belongs to moves, estimated from what the robot sees and from how its hand moved.

Use ``from_panel`` when a handle is detected: the panel around it says which way a drawer slides
(its normal) or where a door's hinge is (the far edge of a panel that extends to one side of the
handle). Use ``fit_path`` on the hand's positions while it pulled: a line (prismatic) or a
circle (revolute) is fitted and the better model kept, as in Sturm, Stachniss and Burgard, "A
probabilistic framework for learning kinematic models of articulated objects" (JAIR 2011). Nothing
here reads a map or a URDF.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from handlebt.models.task import ArticulationKind

UP = np.array([0.0, 0.0, 1.0])
PLANE_TOLERANCE = 0.012  # m: panel points lie this close to the panel's plane
GAP = 0.04  # m: a gap in the panel wider than this ends it (the posts hide less)
NEAR_EDGE = 0.18  # m: a handle this close to its panel's edge, with much more panel beyond, is on a door
AT_BORDER = 0.02  # m: a run whose end lies this near a point seen in the image's outermost columns, with nothing
# seen past it within EDGE_LOOK, is cut by the image's border, not ended by the panel's edge (two validation drawers
# seen turned were taken for doors so; a door's free edge at the border shows what lies behind it)
EDGE_LOOK = 0.05  # m past a run's end looked at for what lies beyond it
NARROWEST_DOOR = 0.35  # m, hinge to free edge: about the narrowest kitchen door (a wall cabinet's); a door seen cut
# by the view is taken at least this wide (knobs so seen were hinged 11-15 cm off, and slipped late in the pull)
BEYOND_VIEW = 1.6  # a door's panel that runs out of view at its hinge's end is taken this much wider than seen:
# the hinge lies beyond the last point seen, and one taken too near turns the pull's arc too fast, pressing the
# handle across its motion (validation fridges and knob cabinets whose hinge was so cut, 100000-100029: at 1.0,
# 106 and 85 N at most; at 1.6, 53 and 61 N)


@dataclass
class ArticulationModel:
    """A drawer (``axis``: the direction it slides out) or a door (``hinge_point``, ``hinge_axis``: the
    axis it swings open about, right-handed, ``radius`` from the handle), with what the estimate rests on."""

    kind: ArticulationKind
    axis: np.ndarray | None = None
    hinge_point: np.ndarray | None = None
    hinge_axis: np.ndarray | None = None
    radius: float | None = None
    evidence: str = ""

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"kind": str(self.kind), "evidence": self.evidence}
        for name in ("axis", "hinge_point", "hinge_axis"):
            value = getattr(self, name)
            if value is not None:
                data[name] = np.round(value, 5).tolist()
        if self.radius is not None:
            data["radius"] = round(float(self.radius), 4)
        return data

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ArticulationModel:
        arrays = {name: np.asarray(data[name], dtype=float) for name in ("axis", "hinge_point", "hinge_axis")
                  if data.get(name) is not None}
        return cls(ArticulationKind(data["kind"]), radius=data.get("radius"), evidence=data.get("evidence", ""),
                   **arrays)

    def opening_of(self, start: np.ndarray, now: np.ndarray) -> float:
        """How far it opened while a hand on it moved from ``start`` to ``now``: metres, or radians."""
        if self.kind == ArticulationKind.DRAWER:
            return float((np.asarray(now) - np.asarray(start)) @ self.axis)
        a, b = _planar(np.asarray(start) - self.hinge_point), _planar(np.asarray(now) - self.hinge_point)
        turn = np.arctan2(a[0] * b[1] - a[1] * b[0], a @ b)
        return float(turn * np.sign(self.hinge_axis[2]))  # type: ignore[index]


def _planar(v: np.ndarray) -> np.ndarray:
    return np.asarray(v, dtype=float)[:2]


def from_panel(centre: np.ndarray, out: np.ndarray, points: np.ndarray, border: np.ndarray | None = None,
               prior: ArticulationKind = ArticulationKind.DRAWER) -> ArticulationModel:
    """The kinematic model of the handle at ``centre`` (``out``: the panel's normal, toward the robot),
    from the points seen around it (N×3).

    The panel is the run of points in the handle's plane behind it, in a band at the handle's height;
    a handle near one end of a run that extends far the other way is on a door hinged at that far end;
    otherwise it is on a drawer that slides out along the normal. ``border`` (N×3) are the points seen in the
    image's outermost columns: a near end that reaches one of them, with nothing seen past it, may be where the
    view ends, not the panel; there ``prior`` (what the handle's class suggests) decides. A far end that does
    so puts the hinge beyond the view: it is taken ``BEYOND_VIEW`` times as far, and no nearer than a door of
    ``NARROWEST_DOOR`` puts it; where ``prior`` says door, an end so cut does, however short the run seen, and
    even when it is the nearer end (a door seen turned, its handle at the image's edge).
    """
    out = np.asarray(out, dtype=float)
    drawer = ArticulationModel(ArticulationKind.DRAWER, axis=out.copy())
    lateral = np.cross(UP, out)
    if np.linalg.norm(lateral) < 1e-6 or len(points) == 0:
        drawer.evidence = "no panel seen: a drawer along the handle's normal"
        return drawer
    lateral /= np.linalg.norm(lateral)
    rel = np.asarray(points, dtype=float) - centre
    band = rel[np.abs(rel[:, 2]) < 0.06]
    depth = band @ out
    behind = band[(depth < -0.015) & (depth > -0.15) & (np.abs(band @ lateral) < 0.12)]
    if len(behind) < 20:
        drawer.evidence = "no panel behind the handle: a drawer along the handle's normal"
        return drawer
    plane = float(np.median(behind @ out))
    side = np.sort(band[np.abs(depth - plane) < PLANE_TOLERANCE] @ lateral)
    low, high = _run_around(side)
    near, far = (high, low) if high < -low else (low, high)
    if (prior == ArticulationKind.DRAWER and abs(near) < NEAR_EDGE
            and _cut_by_border(near, centre, out, lateral, plane, band, border)):
        drawer.evidence = (f"panel {-low:.2f} m and {high:.2f} m to either side, running out of view {abs(near):.2f} m "
                           "to one: a drawer along its normal, as the handle's kind suggests")
        return drawer
    far_cut = _cut_by_border(far, centre, out, lateral, plane, band, border)
    if (prior == ArticulationKind.DOOR and abs(far) < NEAR_EDGE and not far_cut
            and _cut_by_border(near, centre, out, lateral, plane, band, border)):
        near, far, far_cut = far, near, True  # the shorter end is where the view cuts it: the other is the free edge
    # a run cut short by the view says nothing of how far it goes on: a handle a door's (as its kind suggests) near
    # the other end of it is on a door hinged beyond, however little of the panel the view shows past the handle
    beyond = prior == ArticulationKind.DOOR and far_cut
    if abs(near) < NEAR_EDGE and (abs(far) > 2.5 * max(abs(near), 0.02) or beyond):
        axis = UP if np.cross(UP, -far * lateral) @ out > 0 else -UP
        seen = f"panel {abs(near):.2f} m to one side of the handle, {abs(far):.2f} m to the other"
        if far_cut:  # the hinge lies beyond the view
            reach = float(np.sign(far)) * max(BEYOND_VIEW * abs(far), NARROWEST_DOOR - abs(near))
            evidence = (f"{seen}, running out of view: a door hinged beyond, taken {abs(reach):.2f} m off "
                        f"({BEYOND_VIEW:g} times what is seen, and no narrower than a door is)")
        else:
            reach, evidence = far, f"{seen}: a door hinged there"
        return ArticulationModel(ArticulationKind.DOOR, hinge_point=centre + plane * out + reach * lateral,
                                 hinge_axis=axis.copy(), radius=abs(reach), evidence=evidence)
    drawer.evidence = f"panel {-low:.2f} m and {high:.2f} m to either side: a drawer along its normal"
    return drawer


def misestimated(model: ArticulationModel, centre: np.ndarray, hinge_error: float, axis_error: float,
                 rng: np.random.Generator) -> ArticulationModel:
    """``model`` made wrong on purpose (the ``hinge_error`` and ``axis_error`` faults): a door's hinge moved by
    N(0, ``hinge_error``) m in each horizontal axis (its radius to the handle at ``centre`` following) and its
    axis tilted by N(0, ``axis_error``) rad about a horizontal direction drawn at random; a drawer's axis turned
    about the vertical by N(0, ``axis_error``) rad. Draws only for the errors that are set."""
    if model.kind == ArticulationKind.DRAWER:
        if axis_error <= 0:
            return model
        assert model.axis is not None
        turn = rng.normal(0.0, axis_error)
        c, s = np.cos(turn), np.sin(turn)
        axis = np.array([c * model.axis[0] - s * model.axis[1], s * model.axis[0] + c * model.axis[1], model.axis[2]])
        return dataclasses.replace(model, axis=axis, evidence=f"{model.evidence}; its axis "
                                                              f"{np.degrees(turn):+.0f} deg off (injected)")
    assert model.hinge_point is not None and model.hinge_axis is not None
    hinge, hinge_axis, notes = model.hinge_point, model.hinge_axis, []
    if hinge_error > 0:
        shift = np.array([*rng.normal(0.0, hinge_error, 2), 0.0])
        hinge = hinge + shift
        notes.append(f"its hinge {100 * np.linalg.norm(shift):.0f} cm off")
    if axis_error > 0:
        heading, tilt = rng.uniform(0.0, 2 * np.pi), rng.normal(0.0, axis_error)
        about = np.array([np.cos(heading), np.sin(heading), 0.0])  # Rodrigues' rotation of the axis about it
        hinge_axis = (hinge_axis * np.cos(tilt) + np.cross(about, hinge_axis) * np.sin(tilt)
                      + about * (about @ hinge_axis) * (1 - np.cos(tilt)))
        notes.append(f"its axis tilted {np.degrees(abs(tilt)):.0f} deg")
    if not notes:
        return model
    radius = float(np.linalg.norm((np.asarray(centre) - hinge)[:2]))
    return dataclasses.replace(model, hinge_point=hinge, hinge_axis=hinge_axis, radius=radius,
                               evidence=f"{model.evidence}; {', '.join(notes)} (injected)")


def _cut_by_border(end: float, centre: np.ndarray, out: np.ndarray, lateral: np.ndarray, plane: float,
                   band: np.ndarray, border: np.ndarray | None) -> bool:
    """Whether the panel's run ends at ``end`` (m along ``lateral`` from ``centre``) because the image does: a point
    seen in its outermost columns lies in the panel's plane, at the handle's height, within ``AT_BORDER`` of the
    end, and of what the band shows (``band``: points relative to ``centre``) nothing lies past the end."""
    if border is None or len(border) == 0:
        return False
    rel = np.asarray(border, dtype=float) - centre
    on_panel = (np.abs(rel[:, 2]) < 0.06) & (np.abs(rel @ out - plane) < PLANE_TOLERANCE)
    if not np.any(np.abs(rel[on_panel] @ lateral - end) < AT_BORDER):
        return False
    past = (band @ lateral - end) * (1.0 if end > 0 else -1.0)
    return not np.any((past > 0.005) & (past < EDGE_LOOK))


def _run_around(values: np.ndarray) -> tuple[float, float]:
    """The contiguous run of sorted ``values`` (no gap over ``GAP``) that reaches nearest to 0."""
    if len(values) == 0:
        return 0.0, 0.0
    breaks = np.nonzero(np.diff(values) > GAP)[0]
    starts = np.concatenate([[0], breaks + 1])
    ends = np.concatenate([breaks, [len(values) - 1]])
    distance = [0.0 if values[s] <= 0 <= values[e] else min(abs(values[s]), abs(values[e]))
                for s, e in zip(starts, ends, strict=True)]
    best = int(np.argmin(distance))
    return float(min(values[starts[best]], 0.0)), float(max(values[ends[best]], 0.0))


@dataclass
class PathFit:
    """The better of a line and a circle through a hand's path, with both residuals (m, RMS)."""

    model: ArticulationModel
    line_residual: float
    circle_residual: float


def fit_path(points: np.ndarray) -> PathFit | None:
    """Fit a line and a circle (horizontal plane) to a hand's positions; keep the circle only when it
    explains the path clearly better than the line. None when the hand barely moved."""
    xy = np.asarray(points, dtype=float)[:, :2]
    if len(xy) < 10 or np.linalg.norm(xy[-1] - xy[0]) < 0.03:
        return None
    centred = xy - xy.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    direction = vt[0] * np.sign(vt[0] @ (xy[-1] - xy[0]))
    line_residual = float(np.sqrt(np.mean((centred @ vt[1]) ** 2)))
    # algebraic circle fit (Kasa): x² + y² + D x + E y + F = 0
    a = np.column_stack([xy, np.ones(len(xy))])
    b = -(xy ** 2).sum(axis=1)
    (d, e, f), *_ = np.linalg.lstsq(a, b, rcond=None)
    centre = np.array([-d / 2, -e / 2])
    radius_sq = centre @ centre - f
    circle_residual = np.inf
    if radius_sq > 0:
        radius = float(np.sqrt(radius_sq))
        circle_residual = float(np.sqrt(np.mean((np.linalg.norm(xy - centre, axis=1) - radius) ** 2)))
    z = float(np.mean(np.asarray(points)[:, 2]))
    if circle_residual < 0.5 * line_residual and 0.1 < np.sqrt(max(radius_sq, 0)) < 3.0:
        swept = np.cross(np.append(xy[0] - centre, 0), np.append(xy[-1] - centre, 0))[2]
        model = ArticulationModel(ArticulationKind.DOOR, hinge_point=np.array([*centre, z]),
                                  hinge_axis=np.array([0.0, 0.0, np.sign(swept) or 1.0]),
                                  radius=float(np.sqrt(radius_sq)),
                                  evidence=f"the hand's path is a circle of radius {np.sqrt(radius_sq):.2f} m")
    else:
        model = ArticulationModel(ArticulationKind.DRAWER, axis=np.array([*direction, 0.0]),
                                  evidence="the hand's path is a line")
    return PathFit(model, line_residual, circle_residual)
