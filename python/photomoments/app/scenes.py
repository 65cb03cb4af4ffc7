"""Procedural, seeded scene textures (nothing is downloaded at run time), intensities in
[0, 1] as float32 unless noted.

* `dense_texture`: a smooth random texture (Gaussian blobs at several scales), a stand-in for
  the paper's dense photograph of Fig. 11; the image bundled as `data/texture.png` (uint8,
  regenerate with `python -m photomoments.app.scenes`).
* `polygon_blocks`: grey polygonal blocks sprinkled on a black plane, like Fig. 10, so that
  blocks enter and leave the view during a servo.
* `target_on_black`: a textured target fading to a black surround, for UWPM (Section IV-A).
* `photograph`: a real photograph that an installed dependency ships (matplotlib's sample
  image of Grace Hopper, a public-domain U.S. Navy portrait), as grey levels.
* `visp_klimt`: the Klimt image of ViSP's photometric servoing example, read from Debian's
  `visp-images-data` (not bundled; `apt-get install visp-images-data`).
* `SCENES` maps the names the command line knows to a `SceneSpec` (texture and plane width).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import checks
from ..sim import PlanarScene, Quad, Renderer, Scene3D, box


def dense_texture(width: int = 640, height: int = 480, seed: int = 7) -> np.ndarray:
    """A smooth grayscale texture, uint8, with structure at several scales."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    img = np.zeros((height, width))
    scale = max(width, height)
    for n, sigma, amp in ((12, 0.12, 1.0), (60, 0.04, 0.6), (200, 0.015, 0.35)):
        cx = rng.uniform(0, width, n)
        cy = rng.uniform(0, height, n)
        a = rng.uniform(-1, 1, n) * amp
        s = sigma * scale * rng.uniform(0.6, 1.4, n)
        for i in range(n):
            img += a[i] * np.exp(-((xx - cx[i]) ** 2 + (yy - cy[i]) ** 2) / (2 * s[i] ** 2))
    img -= img.min()
    img /= img.max()
    return np.round(20 + 215 * img).astype(np.uint8)


def polygon_blocks(size: int = 1024, seed: int = 10, blocks: int = 60) -> np.ndarray:
    """Convex grey polygons (3 to 7 vertices) of random size, grey level and orientation,
    sprinkled over a black square, slightly smoothed (so the warp interpolates well)."""
    import cv2

    rng = np.random.default_rng(seed)
    img = np.zeros((size, size), np.float32)
    for _ in range(blocks):
        k = int(rng.integers(3, 8))
        r = rng.uniform(0.02, 0.07) * size
        c = rng.uniform(0.05, 0.95, 2) * size
        ang = rng.uniform(0, 2 * np.pi) + np.arange(k) * 2 * np.pi / k + rng.uniform(-0.3, 0.3, k) * np.pi / k
        pts = np.stack([c[0] + r * np.cos(ang), c[1] + r * np.sin(ang)], axis=1).astype(np.int32)
        cv2.fillConvexPoly(img, pts, float(rng.uniform(0.25, 1.0)), lineType=cv2.LINE_AA)
    return cv2.GaussianBlur(img, (0, 0), 1.5)


def target_on_black(size: int = 400) -> np.ndarray:
    """A crop of the bundled texture inside a smooth super-elliptic window (0.84 x 0.6 of the
    square), with a bright off-centre spot so that the orientation and the r invariants are
    well defined, and exactly 0 outside the window (Section IV-A's black surround)."""
    yy, xx = np.mgrid[0:size, 0:size] / size - 0.5
    win = np.exp(-(((xx / 0.42) ** 2 + (yy / 0.3) ** 2) ** 2))
    tex = bundled_texture()[:size, :size] * win
    tex += (150 / 255) * np.exp(-(((xx - 0.15) / 0.06) ** 2 + ((yy + 0.1) / 0.08) ** 2))
    tex[win < 1e-6] = 0.0
    out: np.ndarray = tex.astype(np.float32)
    return out


#: Where Debian's visp-images-data puts ViSP's images; PHOTOMOMENTS_VISP_IMAGES overrides it.
VISP_IMAGES = Path("/usr/share/visp-images-data/ViSP-images")


def visp_klimt() -> np.ndarray:
    """ViSP's `Klimt/Klimt.pgm` (558 x 560), float32 in [0, 1], from visp-images-data."""
    from ..image import load_image

    path = Path(os.environ.get("PHOTOMOMENTS_VISP_IMAGES", VISP_IMAGES)) / "Klimt" / "Klimt.pgm"
    if not path.is_file():
        raise FileNotFoundError(
            f"ViSP's Klimt image is not at {path}: install it with `apt-get install visp-images-data` "
            "(Debian, Ubuntu), or set PHOTOMOMENTS_VISP_IMAGES to a folder that holds Klimt/Klimt.pgm"
        )
    return load_image(path).astype(np.float32) / 255


def photograph() -> np.ndarray:
    """matplotlib's sample photograph `grace_hopper.jpg` (600 x 512) in grey, float32 in
    [0, 1]. Decoded by OpenCV, so the same installed versions give the same pixels."""
    import cv2
    from matplotlib import cbook

    try:
        path = cbook.get_sample_data("grace_hopper.jpg", asfileobj=False)
    except (OSError, ValueError) as e:  # pragma: no cover - a matplotlib without sample data
        raise ValueError(f"matplotlib's sample photograph is not installed: {e}") from None
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if img is None:  # pragma: no cover
        raise ValueError(f"cannot decode matplotlib's sample photograph {path}")
    return img.astype(np.float32) / 255.0


def bundled_texture() -> np.ndarray:
    """The bundled dense texture, float32 in [0, 1]."""
    from ..image import bundled_image

    return bundled_image().astype(np.float32) / 255.0


def table_with_objects() -> Scene3D:
    """Section V-D's scene: five boxes of different shapes, sizes and intensities on a
    textured table 1.2 m x 0.9 m (the object frame's z_o = 0; up is -z_o)."""
    table = Quad(0.25 + 0.5 * bundled_texture(), 1.2)
    objects = [  # (centre x, y), (size x, y, height) in metres, intensity
        ((-0.06, -0.03), (0.14, 0.04, 0.04), 0.95),
        ((0.07, 0.04), (0.05, 0.05, 0.06), 0.10),
        ((0.16, -0.07), (0.06, 0.04, 0.05), 0.80),
        ((-0.16, 0.09), (0.05, 0.07, 0.03), 0.65),
        ((0.00, -0.13), (0.12, 0.03, 0.02), 0.30),
    ]
    quads = [table]
    for centre, size, intensity in objects:
        quads += box(centre, size, intensity)
    return Scene3D(quads)


@dataclass(frozen=True)
class SceneSpec:
    """A bundled scene: its texture (a factory, intensities in [0, 1]) and the width of its
    plane in metres, chosen so that the plane fills the view from every start of the V-C
    study (2.2 m away, turned by 25 degrees), except `target`, a target on black, and
    `target-dark` (a photograph on a dark grey surround). `table` is a 3-D scene."""

    name: str
    texture: Callable[[], np.ndarray]
    width_m: float
    description: str
    background: float = 0.0
    builder: Callable[[], Scene3D] | None = None
    height_m: float | None = None  # None: from the texture's aspect

    def build(
        self,
        *,
        width_m: float | None = None,
        height_m: float | None = None,
        blur: float = 0.0,
        renderer: Renderer = "exact",
    ) -> PlanarScene | Scene3D:
        """The scene (`width_m` overrides the bundled width of a plane, `height_m` with it the
        height; None: from the texture's aspect)."""
        if self.builder is not None:
            if renderer != "exact" or width_m is not None or height_m is not None:
                raise ValueError(f"the 3-D scene {self.name!r} renders exactly, at its own size")
            scene = self.builder()
            scene.blur = blur
            return scene
        width, height = (self.width_m, self.height_m) if width_m is None else (width_m, height_m)
        return PlanarScene(
            self.texture(), width, height_m=height, background=self.background, blur=blur, renderer=renderer
        )


#: The bundled scenes by the names the command line knows: the one source of their widths.
SCENES: dict[str, SceneSpec] = {
    s.name: s
    for s in (
        SceneSpec("blocks", polygon_blocks, 3.0, "60 grey polygons on a black plane (the paper's Fig. 10)"),
        SceneSpec("photo", photograph, 3.2, "matplotlib's sample photograph (Grace Hopper)"),
        SceneSpec("texture", bundled_texture, 3.2, "the bundled procedural texture (smooth random blobs)"),
        SceneSpec("target", target_on_black, 0.8, "a textured target on a black surround (Section IV-A)"),
        SceneSpec("target-dark", photograph, 0.25, "the photograph on a dark grey surround (Section IV-B1)", 0.12),
        SceneSpec(
            "klimt",
            visp_klimt,
            0.6,
            "ViSP's Klimt image on a 0.6 m x 0.43 m plane, as in ViSP's photometric example (visp-images-data)",
            height_m=0.43,
        ),
        SceneSpec(
            "table",
            bundled_texture,
            1.2,
            "five boxes on a textured table, 3-D (Section V-D)",
            builder=table_with_objects,
        ),
    )
}


def scene(
    name: str,
    *,
    width_m: float | None = None,
    height_m: float | None = None,
    blur: float = 0.0,
    renderer: Renderer = "exact",
) -> PlanarScene | Scene3D:
    """The bundled scene `name` (a key of SCENES); `width_m`, `height_m`: see SceneSpec.build."""
    return checks.key("scene", name, SCENES).build(width_m=width_m, height_m=height_m, blur=blur, renderer=renderer)


if __name__ == "__main__":  # pragma: no cover - regenerates the bundled image
    import sys
    from pathlib import Path

    import cv2

    out = Path(__file__).parent / "data" / "texture.png"
    cv2.imwrite(str(out), dense_texture())
    print(f"wrote {out}", file=sys.stderr)
