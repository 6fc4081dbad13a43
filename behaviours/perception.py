"""Perception skills: find handles in the head camera's RGB-D frame, and choose one.

``detect_handle`` renders a frame, runs a detector for 2D boxes and turns each into a 3D box in the
handle frame from depth; ``select_handle`` picks the detection a tree acts on, by a stated policy.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np
from py_trees.common import Status

from handlebt.behaviours.handles import lever_frame, perceived_handles
from handlebt.behaviours.motions import JointMove, MotionState
from handlebt.behaviours.robot import CameraFrame, Oracle
from handlebt.behaviours.sensing import FRAME_WAIT, fresh_frame
from handlebt.behaviours.skill import Skill
from handlebt.executive.core.behaviour import FailureReason
from handlebt.executive.core.context import EpisodeContext
from handlebt.executive.core.diagnostics import InputError
from handlebt.executive.core.params import Param
from handlebt.executive.core.registry import node
from handlebt.models.articulation import from_panel, misestimated
from handlebt.models.geometry import OrientedBox, handle_box_from_points, split_roi, subsample
from handlebt.models.handle import Handle
from handlebt.models.task import OPENED_KEY, ArticulationKind

MIN_PIXELS = 30  # fewer handle pixels than this is too little to place a box from
CNN_MIN_SCORE = 0.25  # weaker CNN peaks are mostly doors' edges (measured on the robot's scenes)
ROI_PAD = 12  # pixels around a 2D box searched for the panel behind the handle
ON_DOORS = {"vertical_bar": ArticulationKind.DOOR, "knob": ArticulationKind.DOOR, "lever": ArticulationKind.DOOR}
"""What a handle's class suggests it opens, where the panel around it is cut by the image's border (``from_panel``):
a lever, a knob or an upright bar is on a door; a horizontal bar on a drawer."""
BORDER_COLUMNS = 2  # the image's outermost pixel columns on each side: where the view cuts what runs on beyond it


Detector = Callable[[CameraFrame], list[dict[str, Any]]]
"""A 2D handle detector: a camera frame in, the handles it shows out (class, score, ``box2d``, ``pixels``,
``mask`` where it knows each pixel)."""


def oracle_detector(frame: CameraFrame, truth: Oracle | None) -> list[dict[str, Any]]:
    """2D detections from the simulator's segmentation (ground truth): the perfect detector, for tests and
    ablations, and the only reader of the world's truth (``truth``, its ``Oracle``)
    among the skills."""
    if truth is None:
        raise InputError.at("detector: oracle", "this world has no ground truth to read; use detector: cnn",
                            line=0)
    found = []
    for handle_class, mask in truth.handle_pixels():
        pixels = int(mask.sum())
        if pixels < MIN_PIXELS:
            continue
        rows, cols = np.nonzero(mask)
        found.append({"class": handle_class, "score": 1.0, "mask": mask, "pixels": pixels,
                      "box2d": [int(cols.min()), int(rows.min()), int(cols.max()) + 1, int(rows.max()) + 1]})
    return found


_networks: dict[str, Any] = {}


def cnn_detector(frame: CameraFrame, zoom: bool = False) -> list[dict[str, Any]]:
    """2D detections from the trained CNN (``models/params/handle_detector.pt``, and its second stage
    ``handle_refiner.pt`` where one is trained): boxes, classes, scores,
    one class per handle (the best-scoring where the network gives one handle two). Sees the RGB-D image only.
    ``zoom`` also looks at each quarter of the frame enlarged (``detector.detect_zoomed``): handles a few metres
    away.
    """
    from handlebt.models import detector
    from handlebt.models.refiner import OtherDenseWeightsError

    if "cnn" not in _networks:
        try:
            _networks["cnn"] = detector.load_detector(detector.WEIGHTS)
        except OtherDenseWeightsError:
            raise InputError.at(str(detector.REFINER_WEIGHTS), "the CNN's second stage was trained over other dense "
                                f"weights than {detector.WEIGHTS.name}: train it again with `handlebt detector "
                                "train --stage refiner`, or remove it to look with the dense network alone",
                                line=0) from None
        except (OSError, ValueError) as exc:
            raise InputError.at(str(detector.WEIGHTS), f"cannot load the CNN detector: {exc}; train it with "
                                              "`handlebt detector train` or use detector: oracle") from None
    net, refiner = _networks["cnn"]
    found = []
    look = detector.detect_zoomed if zoom else detector.detect
    for d in detector.one_per_handle(look(net, frame.rgb, frame.depth, threshold=CNN_MIN_SCORE, refiner=refiner)):
        box = detector.pixel_box(d["box2d"], frame.depth.shape)
        if box is not None:
            found.append({"class": detector.CLASSES[d["class"]], "score": d["score"], "mask": None,
                          "pixels": (box[2] - box[0]) * (box[3] - box[1]), "box2d": box})
    return found


DETECTORS = ("cnn", "oracle")


def detector_for(name: str, ctx: EpisodeContext, zoom: bool = False) -> Detector:
    """The detector a tree names (``detector: cnn``): the learned one sees the frame alone (``zoom``: its
    quarters enlarged too); only the oracle, an ablation, is handed the world's ground truth."""
    if name == "oracle":
        return functools.partial(oracle_detector, truth=ctx.ground_truth)
    return functools.partial(cnn_detector, zoom=zoom)


def locate(frame: Any, detection: dict[str, Any], handles_mask: np.ndarray, rng: np.random.Generator) -> Any:
    """The 3D box of one 2D detection, or None.

    With a pixel mask (the oracle) its pixels are the handle and the padded box around it the panel;
    with a box alone (a learned detector) the panel is the padded box's dominant plane and the handle
    what stands in front of it.
    """
    u0, v0, u1, v1 = detection["box2d"]
    height, width = frame.depth.shape
    top, bottom = max(0, v0 - ROI_PAD), min(height, v1 + ROI_PAD)
    left, right = max(0, u0 - ROI_PAD), min(width, u1 + ROI_PAD)
    valid = frame.valid_depth()
    camera = frame.camera_to_world[:3, 3]
    if detection.get("mask") is None:
        seen = valid[top:bottom, left:right]
        grid = np.full((bottom - top, right - left, 3), np.nan)
        grid[seen] = frame.back_project(seen, origin=(top, left))
        inside = np.zeros(grid.shape[:2], dtype=bool)
        inside[max(0, v0) - top:max(0, v1) - top, max(0, u0) - left:max(0, u1) - left] = True
        split = split_roi(grid, inside, camera, rng)
        if split is None:
            return None
        handle, panel = split
        handle = subsample(handle, rng)
    else:
        roi = np.zeros(frame.depth.shape, dtype=bool)
        roi[top:bottom, left:right] = True
        handle = subsample(frame.back_project(detection["mask"] & valid), rng)
        panel = subsample(frame.back_project(roi & ~handles_mask & valid), rng)
    return handle_box_from_points(handle, panel, camera, rng, pixel_angle=1 / frame.intrinsics[0, 0])


def panel_points(frame: Any, box2d: list[int], rows: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """The points seen in the image rows around a 2D box, across the whole width (for the panel's extent), and
    those of them in the image's outermost columns (where a panel seen running on is cut by the view)."""
    top, bottom = max(0, box2d[1] - rows), min(frame.depth.shape[0], box2d[3] + rows)
    seen = frame.valid_depth()[top:bottom]
    outermost = np.zeros_like(seen)
    outermost[:, :BORDER_COLUMNS], outermost[:, -BORDER_COLUMNS:] = seen[:, :BORDER_COLUMNS], seen[:, -BORDER_COLUMNS:]
    return frame.back_project(seen, origin=(top, 0)), frame.back_project(outermost, origin=(top, 0))


def false_detections(frame: Any, count: int, rng: np.random.Generator) -> list[tuple[dict[str, Any], Any]]:
    """Spurious bar detections on surfaces in view (an injected fault): boxes that belong to nothing."""
    height, width = frame.depth.shape
    valid = frame.valid_depth()
    made = []
    for _ in range(count):
        v, u = int(rng.integers(20, height - 20)), int(rng.integers(30, width - 30))
        if not valid[v, u]:
            continue
        mask = np.zeros(frame.depth.shape, dtype=bool)
        mask[v - 2:v + 3, u - 25:u + 26] = True
        points = frame.back_project(mask & valid)
        forward = frame.camera_to_world[:3, 2]
        out = -np.array([forward[0], forward[1], 0.0])
        out /= np.linalg.norm(out)
        up = np.array([0.0, 0.0, 1.0])
        rotation = np.column_stack([out, np.cross(up, out), up])
        box = OrientedBox(points.mean(axis=0) + 0.05 * out, rotation, np.array([0.01, 0.07, 0.01]))
        made.append(({"class": "horizontal_bar", "score": float(rng.uniform(0.5, 1.0)),
                      "box2d": [u - 25, v - 2, u + 26, v + 3], "pixels": int(mask.sum())}, box))
    return made


@node("detect_handle", category="perception", params=(
    Param("detector", "str", "Which detector finds handles in the image: cnn, the shipped network "
                             "(models/params/handle_detector.pt and its second stage handle_refiner.pt, from the "
                             "RGB-D image alone); oracle reads the "
                             "simulator's segmentation mask (exact 2D boxes and pixels, for tests and "
                             "ablations). 3D boxes come from depth either way.",
          "cnn", choices=DETECTORS, blackboard=False),
    Param("stow_arm", "bool", "Raise the arm back, out of the camera's view, before looking.", True),
    Param("zoom", "bool", "Also look at each quarter of the frame enlarged twice over (cnn; five times the "
                          "time): handles two or three metres away, too small for the network in the whole frame, "
                          "are found. For searching a room.", False, blackboard=False),
    Param("output", "str", "Blackboard key the list of detections is written to.", "detections",
          blackboard=False, direction="out", value_type="detections"),
))
class DetectHandle(Skill):
    """Look with the head camera and write every handle found (class, score, 2D box, 3D box) to the blackboard.

    Fails with ``no_detection`` when nothing is found. Detections are ordered top to bottom, then left
    to right, in the image. Each carries what the robot estimates the handle belongs to and how that
    moves (``opens``: a drawer's axis, or a door's hinge at its panel's far edge), from the panel seen
    around it.
    """

    def __init__(self, name: str, params: dict[str, Any], ctx: EpisodeContext):
        super().__init__(name, params, ctx)
        self.stowing: JointMove | None = None
        self.looking_since: float | None = None  # when the look began (the arm stowed): its frame must be newer

    def start(self) -> None:
        self.stowing, self.looking_since = None, None
        if self.param("stow_arm"):
            stow = self.robot.posture("stow")
            if np.max(np.abs(self.robot.arm_positions - stow)) > 0.02:
                self.stowing = JointMove(self.robot, stow)

    def step(self) -> Status:
        if self.stowing is not None:
            state = self.stowing.step()
            if state == MotionState.RUNNING:
                self.feedback_message = "stowing the arm"
                return Status.RUNNING
            self.stowing = None
        if self.looking_since is None:
            self.looking_since = self.ctx.clock.now
        frame = fresh_frame(self.robot, self.looking_since)
        if frame is None:
            if self.ctx.clock.now - self.looking_since >= FRAME_WAIT:
                return self.fail(FailureReason.NO_FRAME, f"no fresh frame came from the head camera in "
                                                         f"{FRAME_WAIT:g} s (frames dropped, or stale ones)")
            self.feedback_message = "waiting for a fresh frame from the head camera"
            return Status.RUNNING
        self.ctx.sensors["head_camera"] = frame
        faults, fault_rng = self.ctx.faults, self.ctx.fault_rng
        found = detector_for(self.params["detector"], self.ctx, self.params["zoom"])(frame)
        if faults.get("detector_miss", 0.0) > 0 and fault_rng.random() < faults["detector_miss"]:
            found = []  # an injected fault: the detector misses this frame
        handles_mask = np.zeros(frame.depth.shape, dtype=bool)
        for detection in found:
            if detection.get("mask") is not None:  # the oracle's pixels; a learned detector gives boxes only
                handles_mask |= detection["mask"]
        camera = frame.camera_to_world[:3, 3]
        boxes = [(detection, locate(frame, detection, handles_mask, self.ctx.rng)) for detection in found]
        if faults.get("false_positives", 0.0) > 0:
            boxes += false_detections(frame, fault_rng.poisson(faults["false_positives"]), fault_rng)
        detections = []
        for detection, box in boxes:
            if box is None:
                continue
            if faults.get("box_noise", 0.0) > 0:
                box.centre = box.centre + fault_rng.normal(0.0, faults["box_noise"], 3)
            opens = from_panel(box.centre, box.rotation[:, 0], *panel_points(frame, detection["box2d"]),
                               prior=ON_DOORS.get(detection["class"], ArticulationKind.DRAWER))
            opens = misestimated(opens, box.centre, faults.get("hinge_error", 0.0),
                                 np.radians(faults.get("axis_error", 0.0)), fault_rng)
            if detection["class"] == "lever":
                box = lever_frame(box, opens)
            detections.append({
                "class": detection["class"], "score": float(detection["score"]), "detector": self.params["detector"],
                "box2d": detection["box2d"], "pixels": detection["pixels"], "box": box.as_dict(),
                "distance": float(np.linalg.norm(box.centre - camera)), "opens": opens.to_json(),
            })
        detections.sort(key=lambda d: ((d["box2d"][1] + d["box2d"][3]) / 2, (d["box2d"][0] + d["box2d"][2]) / 2))
        handles = [Handle.from_json({**detection, "index": index}) for index, detection in enumerate(detections)]
        self.ctx.blackboard.set(self.params["output"], handles)
        if not handles:
            return self.fail(FailureReason.NO_DETECTION, f"the {self.params['detector']} detector found no handle")
        classes = ", ".join(h.handle_class for h in handles)
        self.feedback_message = f"{len(detections)} handle(s): {classes}"
        return Status.SUCCESS


POLICIES = ("nearest", "largest", "highest_score", "highest", "lowest", "leftmost", "rightmost", "class", "index")
OPENED_RADIUS = 0.05  # m: a detection this close to where the robot left a handle it opened is that handle


def _check_select(params: dict[str, Any]) -> str | None:
    if params["policy"] == "class" and params["handle_class"] is None:
        return "policy 'class' needs handle_class (e.g. horizontal_bar, vertical_bar, knob, lever)"
    return None


@node("select_handle", category="perception", check=_check_select, params=(
    Param("policy", "str", "How to choose: nearest (to the camera), largest (most pixels), highest_score, "
                           "highest / lowest (the box centre's height), leftmost / rightmost (as the robot "
                           "faces them), class (the nearest of handle_class), index (the index-th, top to "
                           "bottom, then left to right).", "nearest", choices=POLICIES),
    Param("handle_class", "str", "The class the 'class' policy looks for.", None, nullable=True),
    Param("index", "int", "Which detection the 'index' policy takes (0 is the top one).", 0, minimum=0,
          maximum=1000),
    Param("skip_open", "bool", "Pass over handles whose drawer or door the robot has already opened in this "
                               "episode (its own record: where each pull that opened something left the hand).",
          True),
    Param("detections", "any", "The detections to choose from.", "{detections}", value_type="detections"),
    Param("output", "str", "Blackboard key the chosen detection is written to.", "handle", blackboard=False,
          direction="out", value_type="handle"),
))
class SelectHandle(Skill):
    """Choose one detection by a stated policy and write it to the blackboard (``handle`` by default)."""

    def step(self) -> Status:
        detections = perceived_handles(self.param("detections"), "detections")
        if not detections:
            return self.fail(FailureReason.MISSING_INPUT, "there are no detections to choose from")
        skipped = 0
        if self.param("skip_open"):
            left = [d for d in detections if not self._already_opened(d)]
            skipped, detections = len(detections) - len(left), left
            if not detections:
                return self.fail(FailureReason.NO_DETECTION, f"every handle seen ({skipped}) is on something "
                                                             "the robot has already opened")
        policy = self.param("policy")
        if policy == "class":
            wanted = self.param("handle_class")
            matching = [d for d in detections if d.handle_class == wanted]
            if not matching:
                seen = ", ".join(sorted({d.handle_class for d in detections}))
                return self.fail(FailureReason.NO_DETECTION, f"no {wanted!r} handle among the detections ({seen})")
            chosen = min(matching, key=lambda d: d.distance)
        elif policy == "index":
            index = self.param("index")
            if index >= len(detections):
                return self.fail(FailureReason.NO_DETECTION,
                                 f"index {index} asked for, but only {len(detections)} detected")
            chosen = detections[index]
        else:
            chosen = max(detections, key=self._score(policy))
        self.ctx.blackboard.set(self.params["output"], chosen)
        passed = f" ({skipped} already open passed over)" if skipped else ""
        index = "?" if chosen.index is None else chosen.index
        self.feedback_message = f"{policy}: {chosen.handle_class} #{index}{passed}"
        return Status.SUCCESS

    def _score(self, policy: str) -> Callable[[Handle], float]:
        """How a policy ranks detections (the highest score is chosen)."""
        if policy in ("leftmost", "rightmost"):
            x, y, yaw = self.robot.base_pose
            side = 1.0 if policy == "leftmost" else -1.0  # the robot's left is +y in its own frame
            return lambda d: side * (np.cos(yaw) * (d.box.centre[1] - y) - np.sin(yaw) * (d.box.centre[0] - x))
        scores: dict[str, Callable[[Handle], float]] = {
            "nearest": lambda d: -d.distance,
            "largest": lambda d: d.pixels,
            "highest_score": lambda d: d.score,
            "highest": lambda d: d.box.centre[2],
            "lowest": lambda d: -d.box.centre[2],
        }
        return scores[policy]

    def _already_opened(self, detection: Handle) -> bool:
        centre = detection.box.centre
        return any(np.linalg.norm(centre - np.asarray(record["handle_end"])) < OPENED_RADIUS
                   for record in self.ctx.blackboard.get(OPENED_KEY, []))
