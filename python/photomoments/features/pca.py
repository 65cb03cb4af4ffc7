"""PCA-VS (E. Marchand, "Subspace-based direct visual servoing", IEEE RA-L 2019), as ViSP
3.6's `vpLuminancePCA` computes it: images of the scene near the desired pose are learnt once,
x_i their interiors (all but `border` pixels on each side, row by row, d pixels), x̄ their
mean and U_k the first k principal directions of the x_i − x̄ (the left singular vectors of
the d x n matrix of centred views, k x d with orthonormal rows); then

    s = U_k (x − x̄),   L_s = U_k L_I,

L_I the luminance interaction matrix of the same pixels (eq. 11 of the moments paper), as for
every luminance mapping (`mapping.py`). The per-pixel products are in Rust (rust/pca.rs); the
learning is one symmetric eigen-decomposition in NumPy (LAPACK).

Learning: ViSP's `learn` takes the SVD of the d x n matrix of centred views. Ours takes the
eigen-decomposition of their n x n Gram matrix G = X_c X_cᵀ = V Σ² Vᵀ and U_k = Σ_k⁻¹ V_kᵀ X_c:
the same directions (tested against `numpy.linalg.svd`), from one n x d array and an n x n
one (ViSP's example holds a 66 000 x 2000 matrix and its SVD; at 640x480 and 2000 views the
views alone are 4.6 GB). Each direction's sign is fixed so that its largest entry is positive
(an SVD's signs depend on the LAPACK build; a flip changes s and L_s together and not the
law, but it would change the recorded s).
"""

from __future__ import annotations

import os
from collections.abc import Iterable

import numpy as np

from .. import _core, checks
from ..camera import Camera
from ..checks import Plane
from ..image import as_image, describe_non_finite
from .base import Dof, Measurement
from .dense import Stencil, _guarded, check_border
from .mapping import LuminanceMapping, MappingMeasurement


class PCAFeature(LuminanceMapping):
    """The projections of the image's interior on `basis` (k, d), the principal directions
    of learnt views, after subtracting their `mean` (d,); d = (W − 2 border)(H − 2 border).
    Build it with `learn` from views (`sim.learning_views` renders them), or from a basis of
    your own. `border`, `dof`, `depth`, `stencil`: as DCTFeature. `explained`: the fraction
    of the views' variance along each direction (σ_i² / Σσ², not ViSP's σ_i / Σσ), when
    learnt.

    >>> cam = Camera(width=64, height=48, px=80.0, py=80.0, u0=32.0, v0=24.0)
    >>> rng = np.random.default_rng(0)
    >>> views = rng.uniform(0, 1, (12, 48, 64))
    >>> f = PCAFeature.learn(cam, views, components=4, border=4)
    >>> f, f.basis.shape
    (PCAFeature(components=4, border=4, dof=6, depth=1), (4, 2240))
    >>> bool(np.allclose(f.basis @ f.basis.T, np.eye(4)))
    True
    """

    #: Measured on the photograph (docs/methods.md): L̂ at the current image reaches the pose
    #: from 12 of 12 starts, at the desired image from 6 of 12.
    default_interaction = "current"

    def __init__(
        self,
        camera: Camera,
        basis: np.ndarray,
        mean: np.ndarray,
        *,
        border: int = 10,
        dof: Dof = 6,
        depth: float = 1.0,
        stencil: Stencil = "5-point",
        explained: np.ndarray | None = None,
    ) -> None:
        self._configure(camera, border, dof, depth, stencil)
        d = self.pixels
        u = np.asarray(basis, dtype=np.float64)
        if u.ndim != 2 or u.shape[1] != d or u.shape[0] < 1:
            raise ValueError(
                f"basis must have shape (k, {d}) (one row of interior pixels per component), got {u.shape}"
            )
        m = np.asarray(mean, dtype=np.float64).ravel()
        if m.shape != (d,):
            raise ValueError(f"mean must hold the {d} interior pixels, got shape {np.shape(mean)}")
        if not (np.isfinite(u).all() and np.isfinite(m).all()):
            raise ValueError("basis and mean must be finite")
        self.basis = np.ascontiguousarray(u)
        self.mean = m
        self.components = u.shape[0]
        self.explained = None if explained is None else np.asarray(explained, dtype=np.float64)
        c = camera
        self._pca = _core.Pca(c.width, c.height, c.px, c.py, c.u0, c.v0, self.border, self.basis, m, self.stencil)
        self._core = self._pca
        self.names = tuple(f"pc{i}" for i in range(self.components))

    def __repr__(self) -> str:
        return f"PCAFeature({self._options_repr()})"

    def measure_at(self, image: np.ndarray, plane: Plane | None, *, reference: Measurement) -> MappingMeasurement:
        """s and L_s at `plane` (None: default_plane) in one read of the basis (rust/pca.rs);
        `interaction` of the result at that plane returns the L_s summed here."""
        img = as_image(image, self.camera)
        pl = self.default_plane if plane is None else checks.plane(plane)
        s, L = _guarded(lambda: self._pca.coefficients_and_interaction(img, pl), img)
        return MappingMeasurement(s, img, (pl, L))

    @classmethod
    def learn(
        cls,
        camera: Camera,
        images: Iterable[np.ndarray] | np.ndarray,
        *,
        components: int = 32,
        border: int = 10,
        dof: Dof = 6,
        depth: float = 1.0,
        stencil: Stencil = "5-point",
    ) -> PCAFeature:
        """The first `components` principal directions of `images` (a stack (n, H, W) or any
        iterable of the camera's images, any supported dtype; n > components). A ValueError if
        the views span fewer than `components` directions (identical views, say)."""
        k = checks.integer("components", components, minimum=1)
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a photomoments.Camera, got {type(camera).__name__}")
        b = check_border(camera, border, stencil)
        rows = _interiors(camera, images, b)
        n = rows.shape[0]
        if n <= k:
            raise ValueError(f"images must hold more views than components ({k}), got {n}")
        scale = float(np.einsum("ij,ij->", rows, rows))
        mean = rows.mean(axis=0)
        rows -= mean
        # The n x n Gram matrix and its eigen-decomposition (ascending), largest first.
        gram = rows @ rows.T
        lam, v = np.linalg.eigh(gram)
        lam, v = lam[::-1], v[:, ::-1]
        total = float(lam.clip(min=0.0).sum())
        # A variance at the rounding level of the views' own sum of squares is no direction.
        span = int(np.count_nonzero(lam > n * np.finfo(np.float64).eps * scale))
        if span < k:
            raise ValueError(
                f"the {n} views span only {span} directions, fewer than components ({k}): "
                "give more, or more varied, views"
            )
        sigma = np.sqrt(lam[:k])
        basis = (v[:, :k].T @ rows) / sigma[:, None]
        # Sign: the largest entry of each direction positive (reproducible across LAPACKs).
        flip = np.sign(basis[np.arange(k), np.abs(basis).argmax(axis=1)])
        basis *= flip[:, None]
        return cls(
            camera,
            basis,
            mean,
            border=b,
            dof=dof,
            depth=depth,
            stencil=stencil,
            explained=lam[:k] / total,
        )

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the basis, the mean and the options to a NumPy .npz file (`load` reads it)."""
        np.savez(
            path,
            basis=self.basis,
            mean=self.mean,
            explained=np.array([]) if self.explained is None else self.explained,
            border=self.border,
            shape=np.array(self.camera.shape),
        )

    @classmethod
    def load(
        cls,
        camera: Camera,
        path: str | os.PathLike[str],
        *,
        dof: Dof = 6,
        depth: float = 1.0,
        stencil: Stencil = "5-point",
    ) -> PCAFeature:
        """A feature from a file of `save`, for a camera of the same image size."""
        with np.load(path) as f:
            shape = tuple(int(v) for v in f["shape"])
            if shape != camera.shape:
                raise ValueError(
                    f"the basis in {os.fspath(path)!r} was learnt on {shape} images, the camera's are {camera.shape}"
                )
            explained = f["explained"]
            return cls(
                camera,
                f["basis"],
                f["mean"],
                border=int(f["border"]),
                dof=dof,
                depth=depth,
                stencil=stencil,
                explained=explained if explained.size else None,
            )


def _interiors(camera: Camera, images: Iterable[np.ndarray] | np.ndarray, border: int) -> np.ndarray:
    """The interiors of the views as the rows of one (n, d) float64 array, each view checked."""
    views = list(images) if not isinstance(images, np.ndarray) else images
    if isinstance(views, np.ndarray) and views.ndim != 3:
        raise ValueError(
            f"images must be a stack (n, H, W) or a sequence of images, got an array of shape {views.shape}"
        )
    n = len(views)
    if n == 0:
        raise ValueError("images must hold at least one view")
    b = border
    h, w = camera.height - 2 * b, camera.width - 2 * b
    rows = np.empty((n, h * w))
    for i, view in enumerate(views):
        img = as_image(view, camera, name=f"images[{i}]")
        if msg := describe_non_finite(img):
            raise ValueError(f"images[{i}]: {msg}")
        rows[i] = img[b : b + h, b : b + w].ravel()
    return rows
