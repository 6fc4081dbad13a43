"""Injected faults: what goes wrong on purpose, to show that trees recover and fail with a reason.

Write a ``faults:`` block in a tree, or ``--inject NAME=VALUE`` on the command line (which overrides
the tree). Perception faults act in ``detect_handle``; the others in the simulated world. Fault draws
come from their own random stream, so an episode without faults is exactly the episode it always was.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from handlebt.executive.core.diagnostics import Diagnostic
from handlebt.executive.core.params import Param, check_assignments, check_block
from handlebt.executive.core.yaml_source import YNode

FAULTS = (
    Param("detector_miss", "float", "Fraction of camera frames in which the detector finds nothing.", 0.0,
          minimum=0.0, maximum=1.0, blackboard=False),
    Param("false_positives", "float", "Spurious handle detections per frame, on average (Poisson), placed on "
                                      "surfaces in view.", 0.0, minimum=0.0, maximum=10.0, blackboard=False),
    Param("box_noise", "float", "Standard deviation of the error added to each 3D handle box's centre.", 0.0,
          unit="m", minimum=0.0, maximum=0.1, blackboard=False),
    Param("slippery", "float", "Set every handle's friction coefficient to this (1: the usual grip).", None,
          minimum=0.01, maximum=2.0, blackboard=False, nullable=True),
    Param("ik_failure", "float", "Fraction of reach targets for which IK reports no solution.", 0.0,
          minimum=0.0, maximum=1.0, blackboard=False),
    Param("stall", "float", "How often the robot's controllers freeze, per second of simulation.", 0.0,
          unit="1/s", minimum=0.0, maximum=10.0, blackboard=False),
    Param("stall_time", "float", "How long each stall lasts.", 1.0, unit="s", minimum=0.0, maximum=30.0,
          blackboard=False),
    Param("odometry_noise", "float", "Error of the base's odometry per metre driven (m/m in x and y, rad/m in "
                                     "yaw); the robot senses and commands in its drifting odometry frame.", 0.0,
          unit="m/m", minimum=0.0, maximum=0.5, blackboard=False),
    Param("ft_noise", "float", "Standard deviation of the wrist force-torque sensor's force readings (torques: "
                               "a tenth of it, in N·m).", 0.0, unit="N", minimum=0.0, maximum=50.0, blackboard=False),
    Param("hinge_error", "float", "Standard deviation of the error added to each estimated door hinge's position "
                                  "(in each horizontal axis; the radius follows), drawn per detection.", 0.0,
          unit="m", minimum=0.0, maximum=0.3, blackboard=False),
    Param("axis_error", "float", "Standard deviation of the error in each estimated drawer axis (turned about the "
                                 "vertical) or door hinge axis (tilted from it), drawn per detection.", 0.0,
          unit="deg", minimum=0.0, maximum=45.0, blackboard=False),
    Param("stale_frame", "float", "Share of camera frames the driver hands over again from an earlier capture (the "
                                  "last frame's image, pose and stamp); a look that checks the stamp waits for a fresh "
                                  "one.", 0.0, minimum=0.0, maximum=0.9, blackboard=False),
    Param("dropped_frame", "float", "Share of camera frames that never arrive: the driver's wait for one times out "
                                    "(NoFrame).", 0.0, minimum=0.0, maximum=0.9, blackboard=False),
    Param("driver_error", "float", "Share of the robot's commands (arm, base, gripper) its driver refuses with its own "
                                   "error (DriverError), as a controller's reflex or a lost packet would (1: a driver "
                                   "that is down).", 0.0, minimum=0.0, maximum=1.0, blackboard=False),
    Param("ft_saturation", "float", "The force at which the wrist sensor clips, on each axis (torques at a tenth of "
                                    "it, in N·m): its range, as its driver states it (null: the sensor does not clip).",
          None, unit="N", minimum=1.0, maximum=1000.0, blackboard=False, nullable=True),
    Param("camera_pose_error", "float", "Standard deviation of a fixed error in the head camera's pose, drawn "
                                        "once per episode: metres in each position axis, radians about each axis.",
          0.0, unit="m, rad", minimum=0.0, maximum=0.1, blackboard=False),
)
FAULTS_BY_NAME = {p.name: p for p in FAULTS}


def no_faults() -> dict[str, Any]:
    return {p.name: p.default for p in FAULTS}


def validate_faults(block: YNode) -> tuple[dict[str, Any], list[Diagnostic]]:
    """The faults a ``faults:`` mapping names (defaults for the rest) and every problem in it, located."""
    if not block.is_map:
        return no_faults(), [Diagnostic(block.loc, "`faults` must map fault names to levels, e.g. "
                                                   "{detector_miss: 0.3}")]
    given, problems = check_block(block, FAULTS_BY_NAME, "fault")
    return {**no_faults(), **given}, problems


def parse_injections(assignments: list[tuple[str, str]], base: dict[str, Any]) -> dict[str, Any]:
    """``--inject NAME=VALUE`` options over the tree's faults; InputError when one is wrong."""
    return {**base, **check_assignments(assignments, FAULTS_BY_NAME, "--inject", "fault")}


def active(faults: dict[str, Any]) -> dict[str, Any]:
    """Only the faults set away from their defaults (what a summary should mention)."""
    return {name: value for name, value in faults.items() if value != FAULTS_BY_NAME[name].default}


def fault_rng(seed: int) -> np.random.Generator:
    """The episode's stream of fault draws, apart from every other random stream."""
    return np.random.default_rng([seed, 0xFA017])
