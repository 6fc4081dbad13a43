"""The demo plugin's node: succeed when the robot has seen at least so many handles.

handlebt imports this module through the ``handlebt.nodes`` entry point of this package's pyproject.toml;
the ``@handlebt.node`` decorator declares the node and its parameters, which validation, ``handlebt nodes``
and the JSON Schema then know.
"""

from __future__ import annotations

from py_trees.common import Status

import handlebt


@handlebt.node("handles_seen", category="demo", writes=("handles_counted",), params=(
    handlebt.Param("detections", "any", "The detections to count (what detect_handle wrote).", "{detections}",
                   value_type="detections"),
    handlebt.Param("at_least", "int", "How many handles must have been seen.", 1, minimum=0, maximum=100),
))
class HandlesSeen(handlebt.Action):
    """Succeed when at least ``at_least`` handles were detected; otherwise fail with ``no_detection``."""

    def step(self) -> Status:
        seen = len(self.param("detections"))
        self.ctx.blackboard.set("handles_counted", seen)
        if seen < self.param("at_least"):
            return self.fail(handlebt.FailureReason.NO_DETECTION,
                             f"saw {seen} handles, fewer than {self.param('at_least')}")
        return Status.SUCCESS
