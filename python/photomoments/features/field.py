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

from .. import checks


class FieldBasis:
    """The polynomials of degree <= `degree` on a `width` x `height` image: `full` their values
    on every pixel (K, height, width), `q` an orthonormal basis (N, K) of them on the interior
    (`border` pixels off each side), and `coefficients` the map from `q`'s to `full`'s."""

    def __init__(self, width: int, height: int, border: int, degree: int) -> None:
        self.degree = checks.integer("field", degree, minimum=0)
        x = np.linspace(-1.0, 1.0, width)[None, :]
        y = np.linspace(-1.0, 1.0, height)[:, None]
        powers = [(i, k - i) for k in range(degree + 1) for i in range(k, -1, -1)]
        self.full = np.stack([np.broadcast_to(x**i * y**j, (height, width)) for i, j in powers])
        b = border
        inner = self.full[:, b:-b, b:-b].reshape(len(powers), -1).T  # (N, K)
        self.q, r = np.linalg.qr(inner)
        self.coefficients = np.linalg.inv(r)  # inner @ inv(r) = q

    def __len__(self) -> int:
        return int(self.q.shape[1])

    def residual(self, image: np.ndarray, border: int) -> tuple[np.ndarray, float]:
        """(image less its least-squares field, on every pixel; the residual's σ over the
        interior): the field is fitted on the interior and extended to the border."""
        b = border
        inner = np.asarray(image, np.float64)[b:-b, b:-b].ravel()
        c = self.q.T @ inner
        fit = np.tensordot(self.coefficients @ c, self.full, axes=1)
        out = np.asarray(image, np.float64) - fit
        return out, float(np.linalg.norm(out[b:-b, b:-b]) / np.sqrt(inner.size))

    def project_out(self, L: np.ndarray) -> np.ndarray:
        """P L = L - Q (Qᵀ L) for L with one row per interior pixel."""
        out: np.ndarray = L - self.q @ (self.q.T @ L)
        return out
