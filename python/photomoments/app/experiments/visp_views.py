"""The learning views of ViSP's photometricMappingVisualServoing example (lagadic/visp
efb30f05, `-m pca`), drawn as the example draws them: ViSP's random generator (`vpUniRand`,
PCG32) seeded with 17, five doubles and one integer per view, and `vpMath::lookAt` taken as
cMo. The `visp-mapping` experiment learns its PCA basis from them (rendered by our renderer,
not ViSP's).

Per view: an offset of the object, (U(±w/16), U(±h/16), U(0, Z*/16)) added to (0, 0, Z*), a
look-at point (U(±w/16), U(±h/16), 0) and an up vector turned about z by an integer number of
degrees in [−10, 9] (ViSP's `uniform(int, int)`), with w x h the plane and Z* the desired
distance.
"""

from __future__ import annotations

import numpy as np

from ...camera import Camera
from ...sim.loop import Scene

_MASK64 = (1 << 64) - 1
_MULT = 6364136223846793005
UINT32_MAX = 0xFFFFFFFF


class UniRand:
    """ViSP's `vpUniRand(seed, seq=0x123465789)`: O'Neill's PCG32 (XSH RR).

    >>> r = UniRand(17)
    >>> [r.next() for _ in range(3)]
    [697926895, 2674469199, 3161535348]
    """

    def __init__(self, seed: int, seq: int = 0x123465789) -> None:
        self.state = 0
        self.inc = ((seq << 1) | 1) & _MASK64
        self.next()
        self.state = (self.state + seed) & _MASK64
        self.next()

    def next(self) -> int:
        """The next 32-bit output."""
        old = self.state
        self.state = (old * _MULT + self.inc) & _MASK64
        xorshifted = (((old >> 18) ^ old) >> 27) & UINT32_MAX
        rot = old >> 59
        return ((xorshifted >> rot) | (xorshifted << ((-rot) & 31))) & UINT32_MAX

    def uniform(self, a: float, b: float) -> float:
        """`uniform(double a, double b)`: next() / UINT32_MAX scaled to [a, b] (both ends reachable)."""
        return self.next() * (1.0 / UINT32_MAX) * (b - a) + a

    def uniform_int(self, a: int, b: int) -> int:
        """`uniform(int a, int b)`: in [a, b). ViSP's `boundedRand` threshold evaluates to 0, so
        this is next() % (b − a) + a."""
        return a if a == b else self.next() % (b - a) + a


def look_at(origin: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """`vpMath::lookAt(from, to, up)`: [right | up' | forward | from] with forward =
    (from − to)/‖·‖, right = up × forward (normalized), up' = forward × right."""
    forward = origin - target
    forward = forward / np.linalg.norm(forward)
    right = np.cross(up / np.linalg.norm(up), forward)
    right /= np.linalg.norm(right)
    up2 = np.cross(forward, right)
    up2 /= np.linalg.norm(up2)
    M = np.eye(4)
    M[:3, 0], M[:3, 1], M[:3, 2], M[:3, 3] = right, up2, forward, origin
    return M


def example_view_poses(count: int, plane_w: float, plane_h: float, depth: float, seed: int = 17) -> list[np.ndarray]:
    """The example's `count` learning poses (cMo), in its order of draws.

    >>> p = example_view_poses(2, 0.6, 0.42, 0.8)
    >>> [round(float(v), 6) for v in p[0][:3, 3]]
    [-0.025313, 0.006442, 0.836805]
    """
    rng = UniRand(seed)
    poses = []
    for _ in range(count):
        noise = [rng.uniform(-plane_w / 16, plane_w / 16), rng.uniform(-plane_h / 16, plane_h / 16)]
        noise.append(rng.uniform(0.0, depth / 16))
        target = np.array([rng.uniform(-plane_w / 16, plane_w / 16), rng.uniform(-plane_h / 16, plane_h / 16), 0.0])
        theta = np.radians(rng.uniform_int(-10, 10))
        up = np.array([-np.sin(theta), np.cos(theta), 0.0])  # vpRotationMatrix(0, 0, θ) (0, 1, 0)
        poses.append(look_at(np.array([0.0, 0.0, depth]) + noise, target, up))
    return poses


def example_views(scene: Scene, camera: Camera, count: int, plane_w: float, plane_h: float, depth: float) -> np.ndarray:
    """The example's learning views through our renderer, rounded to 8 bits as ViSP's images
    are (intensities on the scene's [0, 1] scale): a stack (count, H, W)."""
    out = np.empty((count, camera.height, camera.width))
    for i, cMo in enumerate(example_view_poses(count, plane_w, plane_h, depth)):
        out[i] = scene.render(camera, cMo)
    return np.clip(np.round(out * 255.0), 0, 255) / 255.0


__all__ = ["UniRand", "example_view_poses", "example_views", "look_at"]
