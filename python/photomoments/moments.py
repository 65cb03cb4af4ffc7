"""The moment engine: weighted photometric moments m_pq = Σ x^p y^q w(x, y) I(x, y) dA (eq. 1).

`MomentEngine(camera, order, weight)` precomputes what depends only on the camera, the order
and the weight (power tables, the weight map) in the Rust core; `engine.moments(image)` then
makes one SIMD pass over the pixels, with the GIL released. `engine.moments_of_points(xy)`
and `engine.interaction_of_points(xy, plane)` treat a point set as an image of Diracs
(`photomoments.points`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from . import _core, checks, points
from .camera import Camera
from .checks import Plane
from .image import as_image, as_stack, describe_non_finite
from .weights import UniformWeight, Weight


def moment_indices(order: int) -> list[tuple[int, int]]:
    """(p, q) with p + q <= order, by total order then p descending:
    [(0,0), (1,0), (0,1), (2,0), (1,1), (0,2), ...]: the rows of `interaction_matrix`."""
    return [(int(p), int(q)) for p, q in _core.moment_indices(checks.order("order", order))]


class MomentEngine:
    """Computes all moments m[p, q], p + q <= order, of images taken by `camera`.

    >>> import numpy as np, photomoments as pm
    >>> cam = pm.Camera.default()
    >>> engine = pm.MomentEngine(cam, order=8, weight=pm.RadialWeight(a=2500))
    >>> m = engine.moments(np.full(cam.shape, 128, np.uint8))
    >>> m.shape
    (9, 9)

    A `weight` given here warns (BorderLeakWarning) if it does not vanish on the image border;
    the default, uniform, weight does not. `warn_border` True or False decides either way.
    """

    def __init__(
        self, camera: Camera, order: int, weight: Weight | None = None, *, warn_border: bool | None = None
    ) -> None:
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a photomoments.Camera, got {type(camera).__name__}")
        if warn_border is None:
            warn_border = weight is not None
        if weight is None:
            weight = UniformWeight()
        if not isinstance(weight, Weight):
            raise TypeError(f"weight must be a photomoments weight (UniformWeight, RadialWeight, ...), got {weight!r}")
        self.camera = camera
        self.order = checks.order("order", order)
        self.weight = weight
        wmap = weight.weight_map(camera)
        #: Largest weight on the image border (see Weight.border_max).
        self.border_max = weight.border_max(camera, warn=False)
        if warn_border:
            weight.warn_if_leaking(camera)
        self._kernel = _core.MomentKernel(
            camera.width, camera.height, camera.px, camera.py, camera.u0, camera.v0, self.order, wmap
        )

    def __repr__(self) -> str:
        return f"MomentEngine({self.camera!r}, order={self.order}, weight={self.weight!r})"

    @property
    def interaction_order(self) -> int:
        """Highest order whose interaction matrix these moments allow (order - 1 for the
        uniform weight, order - 5 for the radial one); -1 if none."""
        if not self.weight.closed_form:
            return -1
        return max(-1, self.order - _core.required_order(0, self.weight.polynomial_terms()))

    def moments(self, image: ArrayLike) -> np.ndarray:
        """Moments of one image: a float64 array m of shape (order+1, order+1),
        m[p, q] = Σ x^p y^q w I dA, zero where p + q > order."""
        img = as_image(image, self.camera)
        try:
            return self._kernel.moments(img)
        except ValueError:
            msg = describe_non_finite(img)
            if msg:
                raise ValueError(msg) from None
            raise

    def moments_batch(self, stack: ArrayLike) -> np.ndarray:
        """Moments of an (N, height, width) stack, computed on all cores:
        float64 array (N, order+1, order+1)."""
        arr = as_stack(stack, self.camera)
        try:
            return self._kernel.moments_batch(arr)
        except ValueError:
            msg = describe_non_finite(arr)
            if msg:
                raise ValueError(msg) from None
            raise

    def moments_of_points(self, xy: ArrayLike, masses: ArrayLike | None = None) -> np.ndarray:
        """Moments of a point set, in the layout of `moments`: m[p, q] = Σ μ_k w(x_k, y_k)
        x_k^p y_k^q for the points `xy` (N, 2) in normalized coordinates, `masses` μ (N,)
        >= 0 (None: 1 each), and this engine's weight w (the image of Diracs Σ μ_k δ_k;
        with the uniform weight, ViSP's DISCRETE moments). The camera plays no part: points
        outside its view count as well.

        >>> import photomoments as pm
        >>> e = pm.MomentEngine(pm.Camera.default(), order=2)
        >>> e.moments_of_points([[1.0, 1.0], [2.0, 2.0]])[0]
        array([2., 3., 5.])
        """
        return points.point_moments(xy, self.order, self.weight, masses)

    def interaction_of_points(self, xy: ArrayLike, plane: Plane, masses: ArrayLike | None = None) -> np.ndarray:
        """Interaction matrix (n, 6) of every moment of `moments_of_points(xy, masses)`,
        rows in `moment_indices(order)` order, the points lying on `plane` (A, B, C),
        1/Z = A x + B y + C. Not the dense formula (`interaction_matrix`): a point keeps its
        mass as it moves, so L[m00] = 0 for the uniform weight (`photomoments.points`). Raises
        ClosedFormError for a WeightMap."""
        return points.point_interaction_matrix(xy, self.order, plane, self.weight, masses)
