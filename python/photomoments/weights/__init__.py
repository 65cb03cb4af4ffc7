"""Spatial weights w(x, y) of the photometric moments (paper, Section II).

base        Weight (the protocol), BorderLeakWarning, ClosedFormError, BORDER_LEAK_TOLERANCE
polynomial  UniformWeight (UWPM, eq. 23), RadialWeight (WPM, eqs. 25, 28), PolynomialWeight (eq. 24)
map         WeightMap: any per-pixel weight, moments only (no closed form)
"""

from .base import BORDER_LEAK_TOLERANCE, BorderLeakWarning, ClosedFormError, Weight
from .map import WeightMap
from .polynomial import PolynomialWeight, RadialWeight, UniformWeight

__all__ = [
    "BORDER_LEAK_TOLERANCE",
    "BorderLeakWarning",
    "ClosedFormError",
    "PolynomialWeight",
    "RadialWeight",
    "UniformWeight",
    "Weight",
    "WeightMap",
]
