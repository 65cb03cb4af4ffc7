"""The one method grammar of the study and the benchmark: a method is a name and its options,
written `name` or `name:key=value,key=value` (for example `wpm:a=1200`, `mi:bins=8/16/32`,
`luminance:mu=0`), parsed and checked here, and echoed in canonical form (options sorted,
numbers as Python writes them) in every row, so that two spellings of one method are one
method.

    >>> parse_method("wpm:a=1200")
    MethodSpec('wpm:a=1200')
    >>> str(parse_method("mi:bins=8/16, border=12"))
    'mi:bins=8/16,border=12'
    >>> parse_method("dct:spread=2")
    Traceback (most recent call last):
    ...
    ValueError: method 'dct:spread=2': dct has no option 'spread' (its options: components, border)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


def _positive_float(text: str) -> float:
    v = float(text)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"must be a positive number, got {text!r}")
    return v


def _non_negative_float(text: str) -> float:
    v = float(text)
    if not (math.isfinite(v) and v >= 0):
        raise ValueError(f"must be a non-negative number, got {text!r}")
    return v


def _positive_int(text: str) -> int:
    v = int(text)
    if v < 1:
        raise ValueError(f"must be a positive integer, got {text!r}")
    return v


def _non_negative_int(text: str) -> int:
    v = int(text)
    if v < 0:
        raise ValueError(f"must be a non-negative integer, got {text!r}")
    return v


def _int_stages(text: str) -> tuple[int, ...]:
    """One or more positive integers separated by '/': the stages of a coarse-to-fine law."""
    return tuple(_positive_int(t) for t in text.split("/"))


def _one_of(*choices: str) -> Callable[[str], str]:
    """The parser of an option that takes one of `choices`."""

    def parse(text: str) -> str:
        if text not in choices:
            raise ValueError(f"must be {' or '.join(choices)}, got {text!r}")
        return text

    return parse


_stencil = _one_of("5-point", "visp-7-tap")
_photometric = _one_of("raw", "affine")
_robust = _one_of("tukey", "huber")
_hand_back = _one_of("moments", "residual")
_occluders = _one_of("none", "static")


Parser = Callable[[str], Any]

#: Each method's options, in the order they are written, and how each is read. The study's
#: and the benchmark's defaults apply to an option not written.
METHOD_OPTIONS: dict[str, dict[str, Parser]] = {
    "wpm": {"a": _positive_float, "photometric": _photometric, "noise": _non_negative_float, "occluders": _occluders},
    "uwpm": {"photometric": _photometric, "noise": _non_negative_float, "occluders": _occluders},
    "luminance": {
        "mu": _non_negative_float,
        "border": _positive_int,
        "stencil": _stencil,
        "photometric": _photometric,
        "field": _non_negative_int,
        "robust": _robust,
    },
    "hybrid": {
        "a": _positive_float,
        "switch": _positive_float,
        "photometric": _photometric,
        "field": _non_negative_int,
        "robust": _robust,
        "hand_back": _hand_back,
        "noise": _non_negative_float,
        "occluders": _occluders,
    },
    "dct": {"components": _positive_int, "border": _positive_int},
    "pca": {"components": _positive_int, "views": _positive_int, "range": _positive_float},
    "pgm": {"spread": _positive_float, "border": _positive_int},
    "mi": {"bins": _int_stages, "border": _positive_int},
}


def _written(value: Any) -> str:
    if isinstance(value, tuple):
        return "/".join(_written(v) for v in value)
    if isinstance(value, float):
        return str(int(value)) if value.is_integer() and abs(value) < 1e15 else repr(value)
    return str(value)


@dataclass(frozen=True)
class MethodSpec:
    """A method and its options (key, value) in METHOD_OPTIONS' order; `str` is the
    canonical text, what the rows hold."""

    name: str
    options: tuple[tuple[str, Any], ...] = ()

    def get(self, key: str, default: Any) -> Any:
        """The option `key` if written, else `default`."""
        return dict(self.options).get(key, default)

    def __str__(self) -> str:
        if not self.options:
            return self.name
        return f"{self.name}:" + ",".join(f"{k}={_written(v)}" for k, v in self.options)

    def __repr__(self) -> str:
        return f"MethodSpec({str(self)!r})"


def parse_method(text: str) -> MethodSpec:
    """The MethodSpec of `text` (`name` or `name:key=value,...`); a ValueError naming the
    method and the option for an unknown name, an unknown or repeated option, or a bad value."""
    if not isinstance(text, str):
        raise TypeError(f"a method is written as text, got {type(text).__name__}")
    name, _, rest = text.strip().partition(":")
    name = name.strip()
    if name not in METHOD_OPTIONS:
        raise ValueError(f"method {text!r}: unknown method {name!r} (methods: {', '.join(METHOD_OPTIONS)})")
    allowed = METHOD_OPTIONS[name]
    given: dict[str, Any] = {}
    for item in filter(None, (p.strip() for p in rest.split(","))) if rest.strip() else ():
        key, eq, value = (s.strip() for s in item.partition("="))
        if not eq or not value:
            raise ValueError(f"method {text!r}: write each option as key=value, got {item!r}")
        if key not in allowed:
            choices = ", ".join(allowed) or "none"
            raise ValueError(f"method {text!r}: {name} has no option {key!r} (its options: {choices})")
        if key in given:
            raise ValueError(f"method {text!r}: option {key!r} is written twice")
        try:
            given[key] = allowed[key](value)
        except ValueError as err:
            raise ValueError(f"method {text!r}: {key} {err}") from None
    if rest.strip() == "" and text.strip().endswith(":"):
        raise ValueError(f"method {text!r}: nothing after ':' (write the name alone, or key=value options)")
    # What LuminanceFeature refuses, refused here, before a study or a benchmark starts.
    affine = given.get("photometric", "raw") == "affine"
    if given.get("field", 0) and not affine:
        raise ValueError(f"method {text!r}: field={given['field']} needs photometric=affine (it removes the gain too)")
    if "robust" in given and affine:
        raise ValueError(f"method {text!r}: robust= with photometric=affine is not built: choose one")
    return MethodSpec(name, tuple((k, given[k]) for k in allowed if k in given))


def canonical(text: str) -> str:
    """The canonical text of the method `text` (parse_method's str)."""
    return str(parse_method(text))
