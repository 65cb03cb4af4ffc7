"""Argument checks shared by every entry point: clear TypeError / ValueError messages that
name the argument, before anything reaches the Rust core; and where a warning should point."""

from __future__ import annotations

import math
import numbers
import os
import sys
from collections.abc import Mapping
from types import FrameType
from typing import Any, Generic, TypeVar, get_args

from . import _core

Plane = tuple[float, float, float]
T = TypeVar("T")


def real(name: str, value: object, *, positive: bool = False, non_negative: bool = False) -> float:
    """`value` as a finite float (Python or NumPy real, not a bool), or an error naming `name`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    if positive and v <= 0:
        raise ValueError(f"{name} must be > 0, got {v}")
    if non_negative and v < 0:
        raise ValueError(f"{name} must be >= 0, got {v}")
    return v


def fraction(name: str, value: object) -> float:
    """`value` as a fraction in [0, 1), or an error naming `name`."""
    v = real(name, value)
    if not 0 <= v < 1:
        raise ValueError(f"{name} must be a fraction in [0, 1), got {v}")
    return v


#: The depths (m) a feature accepts for Z*: beyond these the interaction matrices overflow or
#: lose every digit, and no camera works there.
DEPTH_RANGE = (1e-6, 1e6)


def depth(name: str, value: object) -> float:
    """`value` as a depth in metres within DEPTH_RANGE, or an error naming `name`."""
    v = real(name, value, positive=True)
    lo, hi = DEPTH_RANGE
    if not lo <= v <= hi:
        raise ValueError(f"{name} must be between {lo:g} and {hi:g} m, got {v:g}")
    return v


def integer(name: str, value: object, *, minimum: int | None = None) -> int:
    """`value` as an int (Python or NumPy integer, not a bool), or an error naming `name`."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {v}")
    return v


def order(name: str, value: object) -> int:
    """A moment order between 0 and the core's MAX_ORDER."""
    v = integer(name, value)
    if not 0 <= v <= _core.MAX_ORDER:
        raise ValueError(f"{name} must be between 0 and {_core.MAX_ORDER}, got {v}")
    return v


def plane(value: object, name: str = "plane") -> Plane:
    """(A, B, C) of a scene plane, 1/Z = A x + B y + C, as three finite floats."""
    try:
        a, b, c = (float(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be three numbers (A, B, C) with 1/Z = A x + B y + C, got {value!r}") from None
    if not all(math.isfinite(v) for v in (a, b, c)):
        raise ValueError(f"{name} (A, B, C) must be finite, got {(a, b, c)}")
    return a, b, c


def key(name: str, value: object, registry: Mapping[str, T]) -> T:
    """The entry `value` of a registry (scenes, sensors, experiments: a dict is the one source
    of their names), or a ValueError naming the option and the choices."""
    if not isinstance(value, str) or value not in registry:
        raise ValueError(f"{name} must be one of {', '.join(registry)}, got {value!r}")
    return registry[value]


class Choice(Generic[T]):
    """The one check of an option whose values are a `Literal` alias: `choices` is derived
    from the alias, and calling the check returns the value, or raises a ValueError naming
    the option and its choices. Nothing is coerced: "Full-Turn" is not "full-turn".

    >>> from typing import Literal
    >>> Orientation = Literal["paper", "full-turn"]
    >>> ORIENTATION: Choice[Orientation] = Choice("orientation", Orientation)
    >>> ORIENTATION.choices
    ('paper', 'full-turn')
    >>> ORIENTATION("fullturn")
    Traceback (most recent call last):
    ...
    ValueError: orientation must be one of paper, full-turn, got 'fullturn'
    """

    def __init__(self, name: str, alias: Any) -> None:
        self.name = name
        self.choices: tuple[T, ...] = get_args(alias)
        if not self.choices:
            raise TypeError(f"{name}: {alias!r} is not a Literal alias")

    def __call__(self, value: object, name: str | None = None) -> T:
        """`value` if it is one of the choices; a ValueError naming the option otherwise. An
        integer choice takes any integer type (a NumPy int too), never a bool or a float."""
        for c in self.choices:
            same_kind = isinstance(value, numbers.Integral) and not isinstance(value, bool)
            if (type(value) is type(c) or (isinstance(c, int) and same_kind)) and value == c:
                return c
        raise ValueError(f"{name or self.name} must be one of {', '.join(map(str, self.choices))}, got {value!r}")


def adaptive_gain(adaptive_gain: object) -> tuple[float, float, float] | None:
    """ViSP's adaptive gain (λ(0), λ(∞), slope λ'(0)) as three floats, or None."""
    if adaptive_gain is None:
        return None
    try:
        lam0, lam_inf, slope = (float(g) for g in adaptive_gain)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise ValueError(f"adaptive_gain must be (λ(0), λ(∞), slope at 0), got {adaptive_gain!r}") from None
    if not (all(math.isfinite(g) for g in (lam0, lam_inf, slope)) and lam0 > lam_inf > 0 and slope > 0):
        raise ValueError(f"adaptive_gain needs finite λ(0) > λ(∞) > 0 and a slope > 0, got {adaptive_gain!r}")
    return lam0, lam_inf, slope


def user_stacklevel() -> int:
    """The stacklevel of the first caller outside this package, so that a warning points at
    the user's line, however deep in the package it is raised."""
    package = os.path.dirname(os.path.abspath(__file__))
    frame: FrameType | None = sys._getframe(1)
    level = 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(package + os.sep):
        frame, level = frame.f_back, level + 1
    return level
