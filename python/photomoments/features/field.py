"""The additive light field that `LuminanceFeature(photometric="affine", field=d)` removes:
a polynomial of degree d in the image, b(u, v) = Σ_{i+j<=d} c_ij x^i y^j with x, y the
pixel's column and row scaled to [-1, 1] (the unknown c_ij differ in every image).

Lights that move over a scene add such a smooth field fixed in the image, not in the scene;
no camera motion removes it, and a change of light the same over the image (g I + o, ZN-SSD's
degree 0) is the special case d = 0. The feature reads the image less its least-squares field
over the interior pixels, s = P I / σ with P = 1 - Q Qᵀ (Q an orthonormal basis of the
polynomials on those pixels) and σ = ‖P I‖ / √N, which is invariant to I -> g I + b for any
gain g > 0 and any field b of degree <= d. Its interaction matrix, from İ = L_I v (the motion
of the scene, brightness constancy) and σ̇ = sᵀ İ / (N σ), is exact:

    L = P L_Ĩ - s bᵀ,   L_Ĩ = L_I / σ,   b = L_Ĩᵀ s / N

and since P s = s and sᵀ s = N, H = LᵀL = L_ĨᵀL_Ĩ - (QᵀL_Ĩ)ᵀ(QᵀL_Ĩ) - N b bᵀ. With d = 0,
Q = 1/√N and this is ZN-SSD's L = L_Ĩ - 1 aᵀ - Ĩ bᵀ (luminance.py). L_I is the gradient of
the image as the camera reads it, field included: a Gaussian light of σ 240 px and peak 0.1
has a gradient of 4e-4 a pixel at most, a textured scene's are 1e-2 to 1e-1.
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import legendre

from .. import checks


class FieldBasis:
    """The polynomials of degree <= `degree` on a `width` x `height` image, as products
    P_i(x) P_j(y) of Legendre polynomials (i + j <= degree: the same span as the monomials
    x^i y^j, better conditioned), fitted on the interior (`border` pixels off each side).
    Separable: a fit or a projection is two small matrix products over the image, not a
    (pixels, K) basis read from memory (34 MB at degree 4)."""

    def __init__(self, width: int, height: int, border: int, degree: int) -> None:
        self.degree = d = checks.integer("field", degree, minimum=0)
        self.border = b = border
        self.vx = legendre.legvander(np.linspace(-1.0, 1.0, width), d)  # (W, d + 1)
        self.vy = legendre.legvander(np.linspace(-1.0, 1.0, height), d)  # (H, d + 1)
        self.vx_in, self.vy_in = self.vx[b:-b], self.vy[b:-b]
        self.i = np.array([i for k in range(d + 1) for i in range(k, -1, -1)])  # x's degree
        self.j = np.array([k - i for k in range(d + 1) for i in range(k, -1, -1)])  # y's
        gx, gy = self.vx_in.T @ self.vx_in, self.vy_in.T @ self.vy_in
        self.gram = gx[np.ix_(self.i, self.i)] * gy[np.ix_(self.j, self.j)]  # (K, K), separable
        self.n = len(self.vx_in) * len(self.vy_in)

    def __len__(self) -> int:
        return len(self.i)

    def _coefficients(self, inner: np.ndarray) -> np.ndarray:
        """The least-squares field's coefficients of the image `inner` (h, w), or of each
        column of a stack (k, h, w): (..., d + 1, d + 1), [j, i] the coefficient of
        P_i(x) P_j(y), zero above the degree."""
        sums = self.vy_in.T @ (inner @ self.vx_in)  # (..., j, i): Σ P_j(y) P_i(x) I
        c = np.linalg.solve(self.gram, sums[..., self.j, self.i].reshape(-1, len(self)).T)
        out = np.zeros((*inner.shape[:-2], self.degree + 1, self.degree + 1))
        out[..., self.j, self.i] = c.T.reshape(*inner.shape[:-2], len(self))
        return out

    def residual(self, image: np.ndarray, border: int) -> tuple[np.ndarray, float]:
        """(image less its least-squares field, on every pixel; the residual's σ over the
        interior): the field is fitted on the interior and extended to the border."""
        b = border
        img = np.asarray(image, np.float64)
        out = img - self.vy @ self._coefficients(img[b:-b, b:-b]) @ self.vx.T
        r = out[b:-b, b:-b]  # einsum, not norm: norm copies a strided slice (10x slower)
        return out, float(np.sqrt(np.einsum("ij,ij->", r, r) / self.n))

    def project_out(self, L: np.ndarray) -> np.ndarray:
        """P L for L with one row per interior pixel, row by row (N, k): each column less its
        least-squares field."""
        h, w = len(self.vy_in), len(self.vx_in)
        stack = np.ascontiguousarray(np.moveaxis(L.reshape(h, w, -1), -1, 0))  # (k, h, w)
        fit = self.vy_in @ self._coefficients(stack) @ self.vx_in.T
        out: np.ndarray = L - np.moveaxis(fit, 0, -1).reshape(L.shape)
        return out
