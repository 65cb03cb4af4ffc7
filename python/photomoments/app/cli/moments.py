"""`photomoments moments [IMAGE]`: the moments of an image under three weights, and their
border leaks."""

from __future__ import annotations

import argparse
from typing import Any

from ... import simd_level
from ...camera import Camera
from ...image import bundled_image, load_image
from ...moments import MomentEngine, moment_indices
from ...weights import RadialWeight, UniformWeight


def add_moments_parser(sub: Any) -> None:
    p = sub.add_parser("moments", help="print the weighted photometric moments of an image")
    p.add_argument("image", nargs="?", help="image file (default: the bundled texture)")
    p.add_argument("--order", type=int, default=3, help="highest moment order (default 3)")
    p.add_argument("--a", type=float, default=650.0, help="radial weight parameter a (default 650)")


def moments_command(args: argparse.Namespace) -> int:
    img = load_image(args.image) if args.image else bundled_image()
    h, w = img.shape
    cam = Camera.default() if (w, h) == (640, 480) else Camera(w, h, 800.0 * w / 640, 800.0 * w / 640, w / 2, h / 2)
    weights = [UniformWeight(), RadialWeight(a=args.a), RadialWeight.vanishing_on(cam, 1e-6)]
    print(f"image: {args.image or 'bundled texture.png'}  {w}x{h} {img.dtype}")
    print(
        f"camera: px={cam.px:g} py={cam.py:g} u0={cam.u0:g} v0={cam.v0:g}  "
        f"normalized extent x [{cam.extent()[0]:.3f}, {cam.extent()[1]:.3f}] "
        f"y [{cam.extent()[2]:.3f}, {cam.extent()[3]:.3f}]  kernel: {simd_level()}"
    )
    print()
    print(f"{'weight':<30} {'border max':>11} {'w>0.5':>7} {'w>0.01':>7}")
    for wt in weights:
        print(
            f"{wt!r:<30} {wt.border_max(cam, warn=False):>11.3g} "
            f"{100 * wt.coverage(cam, 0.5):>6.1f}% {100 * wt.coverage(cam, 0.01):>6.1f}%"
        )
    print()
    idx = moment_indices(args.order)
    header = f"{'m_pq':<6}" + "".join(f"{wt!r:>30}" for wt in weights)
    print(header)
    cols = []
    for wt in weights:  # the leaks are the table's subject: no warning
        cols.append(MomentEngine(cam, args.order, wt, warn_border=False).moments(img))
    for p, q in idx:
        print(f"m{p}{q:<4}" + "".join(f"{m[p, q]:>30.10g}" for m in cols))
    leak = weights[1].border_leak(cam)
    print()
    print(
        f"{weights[1]!r} leaves {leak:.2g} of its peak on the border: its closed-form "
        f"interaction matrix (eq. 28) assumes 0 there. {weights[2]!r} leaves 1e-06."
    )
    return 0
