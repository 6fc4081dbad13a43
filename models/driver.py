"""What a robot's driver raises when it fails: the errors a ``Robot`` implementation may raise to the skills.

Raise ``DriverError`` from a command your driver refused, ``NoFrame`` from a camera read that timed out. The
skills catch them and fail with a typed reason (``driver_error``; a look waits for the next frame), which the
tree's recovery branches on; they are never reported as a bug (``internal_error``). Both are exported as
``handlebt.DriverError`` and ``handlebt.NoFrame``.
"""

from __future__ import annotations


class DriverError(Exception):
    """The robot's driver refused or failed a command with its own error (a controller's reflex, a lost packet,
    a busy bus): no bug of the skill's. The skill fails with ``driver_error``, the robot held where it is."""


class NoFrame(DriverError):
    """No frame came from the camera within the driver's wait (a dropped frame); a look tries again on its
    next step, and gives up with ``no_frame`` when none comes for a while."""
