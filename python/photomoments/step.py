"""What one step of a control law returns: the velocity, the error, the status (`Step`,
`Status`); kept apart from the law (servo.py) so that every law and the simulator share them."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum, EnumMeta
from typing import Any

import numpy as np

from . import _deprecation

#: Statuses that moved to the simulator (sim.StopReason); Status.LEFT_SCENE still reads them.
_MOVED_TO_SIM = ("LEFT_SCENE", "JOINT_LIMIT", "ARM_SINGULAR")


class _StatusType(EnumMeta):
    def __getattr__(cls, name: str) -> Any:
        if name in _MOVED_TO_SIM:
            return _deprecation.moved_attribute(f"photomoments.Status.{name}", "photomoments.sim", f"StopReason.{name}")
        return super().__getattr__(name)  # type: ignore[misc]


class Status(str, Enum, metaclass=_StatusType):
    """How a control step ended. Compares equal to its string value. (Why a simulated run
    ended, when the law did not end it, is `sim.StopReason`.)"""

    OK = "ok"
    LOST = "lost"  # nothing in view to measure
    SINGULAR = "singular"  # L̂ (or the damped H) not invertible
    NON_FINITE = "non-finite"  # a NaN or infinite value on the way

    def __str__(self) -> str:
        return str(self.value)

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)


@dataclass(frozen=True)
class Step:
    """One control step: the camera velocity (6,) in the camera frame (m/s, rad/s), the
    feature error e = s - s* (a dense feature reports the one-element ‖e‖; a cost feature
    the one-element Newton decrement δ), its norm, the status, and the feature values s (for
    a dense feature, ‖e‖ again; for a cost feature, the one-element cost c)."""

    velocity: np.ndarray
    error: np.ndarray
    error_norm: float
    status: Status
    features: np.ndarray
