"""What the fuzz tests share: hypothesis's settings (the same examples in every ordinary run),
numbers from the ordinary to the absurd, images of any dtype and shape, and the rule that an
error must name an argument of the call."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import photomoments as pm

EXAMPLES = int(os.environ.get("PHOTOMOMENTS_FUZZ_EXAMPLES", "40"))
# The same examples in every ordinary run (CI must not pass or fail by the draw); a longer run
# set by the variable draws new ones each time.
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
    derandomize="PHOTOMOMENTS_FUZZ_EXAMPLES" not in os.environ,
    database=None,
)
CAM = pm.Camera(24, 18, 30.0, 30.0, 11.5, 8.5)  # small: many examples per second

# Numbers from the ordinary to the absurd.
ANY_FLOAT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, 1e-308, 1e300, -1e300, 1.0, -1.0]),
)
ANY_NUMBER = st.one_of(ANY_FLOAT, st.integers(-(2**70), 2**70), st.booleans(), st.none(), st.text(max_size=3))
DTYPES = st.sampled_from(
    [
        np.uint8,
        np.uint16,
        np.int16,
        np.int32,
        np.float32,
        np.float64,
        np.bool_,
        np.int8,
        np.int64,
        np.complex128,
        np.float16,
        object,
        np.dtype(">f8"),
        np.dtype(">u2"),
    ]
)


IMAGE = ("image", "stack", "shape", "dtype", "frame", "texture", "pixel")


def allowed(call, names=()):
    """Run `call`; a ValueError or TypeError is an allowed answer when its message names one
    of `names` (the arguments of the call; any message if none are given)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return call(), None
    except (ValueError, TypeError) as e:
        msg = str(e)
        if not msg or (names and not any(n in msg for n in names)):
            pytest.fail(f"{type(e).__name__} that names none of {names}: {msg!r}")
        return None, e


@st.composite
def images(draw, shape=CAM.shape):
    """Arrays of the camera's shape (mostly) or another, any dtype, any values, maybe strided."""
    dtype = draw(DTYPES)
    shp = shape if draw(st.booleans()) else draw(hnp.array_shapes(min_dims=0, max_dims=4, min_side=0, max_side=30))
    if np.dtype(dtype) == np.dtype(object):
        return np.full(shp, draw(ANY_NUMBER), dtype=object)
    elems = None
    if np.dtype(dtype).kind == "f":
        elems = st.floats(allow_nan=True, allow_infinity=True, width=min(64, 8 * np.dtype(dtype).itemsize))
    arr = draw(hnp.arrays(dtype, shp, elements=elems))
    if arr.ndim == 2 and arr.shape == shape and draw(st.booleans()):  # a strided view of a bigger one
        big = np.zeros((shape[0], 2 * shape[1]), dtype=arr.dtype)
        big[:, ::2] = arr
        arr = big[:, ::2]
    return arr
