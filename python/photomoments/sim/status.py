"""Why a simulated run ended when the law did not end it: the simulator's own outcomes, beside
the law's step statuses (`photomoments.Status`: ok, lost, singular, non-finite)."""

from __future__ import annotations

from enum import Enum

from ..step import Status


class StopReason(str, Enum):
    """A run stopped by the simulated robot or scene. Compares equal to its string value, as
    `Status` does, so rows and summaries read the same strings."""

    LEFT_SCENE = "left-scene"  # the camera went behind the scene plane
    JOINT_LIMIT = "joint-limit"  # arm: a joint reached its limit (it stops there)
    ARM_SINGULAR = "arm-singular"  # arm: the arm's Jacobian is (near) singular

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)


#: The status of one step of a simulated run: the law's, or the simulator's reason to stop.
RunStatus = Status | StopReason

__all__ = ["RunStatus", "StopReason"]
