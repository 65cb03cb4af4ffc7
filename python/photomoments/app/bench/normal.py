"""The standard normal quantile, for the benchmark's intervals (scipy is no dependency):
Acklam's rational approximation refined by one Halley step.

>>> round(normal_quantile(0.975), 12)
1.95996398454
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from ... import checks

# Acklam's rational approximation of the normal quantile (relative error below 1.15e-9),
# https://web.archive.org/web/20151030215612/http://home.online.no/~pjacklam/notes/invnorm/
# fmt: off
_A = (-3.969683028665376e01, 2.209460984245205e02, -2.759285104469687e02, 1.383577518672690e02,
      -3.066479806614716e01, 2.506628277459239e00)
_B = (-5.447609879822406e01, 1.615858368580409e02, -1.556989798598866e02, 6.680131188771972e01,
      -1.328068155288572e01, 1.0)
_C = (-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e00, -2.549732539343734e00,
      4.374664141464968e00, 2.938163982698783e00)
_D = (7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e00, 3.754408661907416e00, 1.0)
# fmt: on
_P_LOW = 0.02425
_ROOT2 = math.sqrt(2.0)


def _horner(coefficients: Sequence[float], x: float) -> float:
    """c0 x^n + c1 x^(n-1) + ... + cn."""
    out = 0.0
    for c in coefficients:
        out = out * x + c
    return out


def normal_quantile(p: float) -> float:
    """The standard normal quantile Φ⁻¹(p), to double precision.

    Acklam's rational approximation, then one Halley step on Φ(x) − p, written
    erfc(−x/√2)/2 − p for p ≤ 1/4 and erf(x/√2)/2 − (p − 1/2) above (math.erfc, math.erf),
    each where it keeps its precision; for p > 1/2, −Φ⁻¹(1 − p) (1 − p is exact there).

    Parameters
    ----------
    p : float
        A probability, 0 < p < 1.

    Returns
    -------
    float
        x with Φ(x) = p.

    Examples
    --------
    >>> normal_quantile(0.975)
    1.959963984540054
    >>> normal_quantile(0.5)
    0.0
    """
    p = checks.real("p", p)
    if not 0.0 < p < 1.0:
        raise ValueError(f"p must be a probability strictly between 0 and 1, got {p}")
    if p > 0.5:
        return -normal_quantile(1.0 - p)
    if p == 0.5:
        return 0.0
    if p < _P_LOW:
        q = math.sqrt(-2.0 * math.log(p))
        x = _horner(_C, q) / _horner(_D, q)
    else:
        q = p - 0.5
        r = q * q
        x = _horner(_A, r) * q / _horner(_B, r)
    # Φ(x) − p: through erf and p − 1/2 (exact) near the centre, through erfc in the tail
    e = 0.5 * math.erf(x / _ROOT2) - (p - 0.5) if p > 0.25 else 0.5 * math.erfc(-x / _ROOT2) - p
    u = e * math.sqrt(2.0 * math.pi) * math.exp(x * x / 2.0)
    return x - u / (1.0 + x * u / 2.0)
