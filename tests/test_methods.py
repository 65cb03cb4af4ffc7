"""The method grammar of the study and the benchmark (app/methods.py): canonical text, every
method's options, and errors that name what is wrong."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from photomoments.app.methods import METHOD_OPTIONS, MethodSpec, canonical, parse_method


@pytest.mark.parametrize(
    "text,expected",
    [
        ("wpm", "wpm"),
        ("wpm:a=1200", "wpm:a=1200"),
        ("wpm:photometric=affine,a=900", "wpm:a=900,photometric=affine"),
        (" wpm : a = 1200.5 ", "wpm:a=1200.5"),
        ("hybrid:switch=1e-3,a=650", "hybrid:a=650,switch=0.001"),
        ("mi:bins=8/16/32", "mi:bins=8/16/32"),
        ("mi:border=12,bins=16", "mi:bins=16,border=12"),
        ("luminance:stencil=visp-7-tap,mu=0", "luminance:mu=0,stencil=visp-7-tap"),
        ("luminance:field=2,photometric=affine", "luminance:photometric=affine,field=2"),
        ("pca:views=400,range=1.5,components=16", "pca:components=16,views=400,range=1.5"),
    ],
)
def test_canonical_text(text, expected):
    assert canonical(text) == expected
    assert canonical(expected) == expected  # canonical text reads back to itself


def test_options_are_typed():
    spec = parse_method("mi:bins=8/16,border=12")
    assert spec == MethodSpec("mi", (("bins", (8, 16)), ("border", 12)))
    assert spec.get("bins", None) == (8, 16) and spec.get("missing", 3) == 3
    assert parse_method("wpm:a=1200").get("a", None) == 1200.0
    assert isinstance(parse_method("dct:components=32").get("components", None), int)


@pytest.mark.parametrize(
    "text,match",
    [
        ("wmp", "unknown method 'wmp' \\(methods: wpm, uwpm, luminance, hybrid, dct, pca, pgm, mi\\)"),
        ("dct:spread=2", "dct has no option 'spread' \\(its options: components, border\\)"),
        ("uwpm:a=3", "uwpm has no option 'a' \\(its options: photometric, noise, occluders\\)"),
        ("wpm:a", "write each option as key=value, got 'a'"),
        ("wpm:a=", "write each option as key=value"),
        ("wpm:a=1,a=2", "option 'a' is written twice"),
        ("wpm:a=-3", "a must be a positive number, got '-3'"),
        ("wpm:a=nan", "a must be a positive number"),
        ("mi:bins=8/0", "bins must be a positive integer, got '0'"),
        ("dct:components=2.5", "components invalid literal"),
        ("luminance:stencil=3-point", "stencil must be 5-point or visp-7-tap"),
        ("wpm:", "nothing after ':'"),
        ("uwpm:photometric=zn", "photometric must be raw or affine"),
        ("luminance:robust=cauchy", "robust must be tukey or huber"),
        ("hybrid:field=-1", "field must be a non-negative integer, got '-1'"),
        ("luminance:field=2", "field=2 needs photometric=affine"),
        ("hybrid:photometric=affine,robust=tukey", "robust= with photometric=affine is not built"),
    ],
)
def test_errors_name_the_method_and_the_option(text, match):
    with pytest.raises(ValueError, match=match):
        parse_method(text)


def test_not_text():
    with pytest.raises(TypeError, match="written as text"):
        parse_method(3)  # type: ignore[arg-type]


@given(st.sampled_from(sorted(METHOD_OPTIONS)), st.floats(0.001, 1e6), st.integers(1, 512))
def test_every_method_round_trips(name, x, n):
    values = {"a": x, "switch": x, "mu": x, "range": x, "spread": x}
    parts = []
    for key in METHOD_OPTIONS[name]:
        if key == "stencil":
            parts.append("stencil=5-point")
        elif key == "photometric":
            parts.append("photometric=affine" if name not in ("luminance", "hybrid") else "photometric=raw")
        elif key == "robust":
            parts.append("robust=huber")
        elif key == "hand_back":
            parts.append("hand_back=residual")
        elif key == "occluders":
            parts.append("occluders=static")
        elif key == "field":  # with photometric=raw, as robust= needs
            parts.append("field=0")
        elif key == "bins":
            parts.append(f"bins={n}/{n + 1}")
        elif key in values:
            parts.append(f"{key}={values[key]!r}")
        else:
            parts.append(f"{key}={n}")
    spec = parse_method(f"{name}:{','.join(reversed(parts))}" if parts else name)
    assert parse_method(str(spec)) == spec
    assert [k for k, _ in spec.options] == list(METHOD_OPTIONS[name])
