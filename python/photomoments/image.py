"""Images in, validated: the checks every entry point runs before the Rust kernel sees a pixel.

Supported pixel types are uint8, uint16, int16, int32, float32 and float64, any strides.
Non-native byte order is converted; anything else (colour images, integer types the kernel
does not read, empty or mis-sized arrays) raises a TypeError or ValueError that names the
problem. A signed image (int16, int32 or float) may have negative pixels and m00 <= 0: the
moments are then what the definition gives, and the moment features report the target lost
(TargetLost, Servo's status "lost"; docs/features.md).
"""

from __future__ import annotations

import os
from importlib import resources

import numpy as np

from .camera import Camera

SUPPORTED_DTYPES = tuple(np.dtype(t) for t in (np.uint8, np.uint16, np.int16, np.int32, np.float32, np.float64))


def _dtype_ok(a: np.ndarray) -> np.ndarray:
    if a.dtype.newbyteorder("=") in SUPPORTED_DTYPES and not a.dtype.isnative:
        return a.astype(a.dtype.newbyteorder("="))
    if a.dtype not in SUPPORTED_DTYPES:
        raise TypeError(
            f"image dtype {a.dtype} is not supported: use uint8, uint16, int16, int32, float32 or float64 "
            f"(for example image.astype(np.float64))"
        )
    return a


def as_image(image: object, camera: Camera, name: str = "image") -> np.ndarray:
    """`image` as a 2-D array of a supported dtype and of the camera's shape, or an error."""
    if isinstance(image, np.ma.MaskedArray):
        raise TypeError(
            f"{name} is a masked array: its mask would be ignored; pass image.filled(0), or "
            f"express the mask as a WeightMap"
        )
    if not isinstance(image, np.ndarray):
        image = np.asarray(image)
    if image.ndim == 3 and image.shape[-1] in (3, 4):
        raise ValueError(
            f"{name} has shape {image.shape}: a colour image; convert it to grayscale first "
            f"(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY))"
        )
    if image.ndim != 2:
        raise ValueError(f"{name} must be 2-D (height, width), got {image.ndim}-D shape {image.shape}")
    if image.size == 0:
        raise ValueError(f"{name} is empty: shape {image.shape}")
    if image.shape != camera.shape:
        raise ValueError(f"{name} has shape {image.shape} (height, width) but the camera takes {camera.shape} images")
    return _dtype_ok(image)


def as_stack(stack: object, camera: Camera) -> np.ndarray:
    """`stack` as an (N, height, width) array of a supported dtype, or an error."""
    if not isinstance(stack, np.ndarray):
        stack = np.asarray(stack)
    if stack.ndim != 3:
        raise ValueError(f"stack must be 3-D (N, height, width), got {stack.ndim}-D shape {stack.shape}")
    if stack.shape[0] == 0:
        raise ValueError("stack holds no images")
    if stack.shape[1:] != camera.shape:
        raise ValueError(
            f"stack images have shape {stack.shape[1:]} (height, width) but the camera takes {camera.shape} images"
        )
    if stack.shape[1] == 0 or stack.shape[2] == 0:
        raise ValueError(f"stack images are empty: shape {stack.shape}")
    return _dtype_ok(stack)


def describe_non_finite(image: np.ndarray) -> str | None:
    """A message naming the first NaN or infinite pixel, or None if there is none."""
    if image.dtype.kind != "f":
        return None
    bad = ~np.isfinite(image)
    if not bad.any():
        return None
    idx = tuple(int(i) for i in np.argwhere(bad)[0])
    where = "pixel (row {}, column {})".format(*idx[-2:]) if len(idx) == 2 else f"index {idx}"
    return f"image holds {int(bad.sum())} NaN or infinite pixel(s); the first is {where} = {image[idx]}"


def load_image(path: str | os.PathLike[str]) -> np.ndarray:
    """Read an image file as a 2-D grayscale uint8 (or uint16) array, with clear errors."""
    from pathlib import Path

    import cv2

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"image file not found: {path}")
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE | cv2.IMREAD_ANYDEPTH)
    if img is None:
        raise ValueError(f"not a readable image: {path}")
    return img


def bundled_image(name: str = "texture.png") -> np.ndarray:
    """An image shipped with the package (see photomoments/data)."""
    ref = resources.files("photomoments") / "data" / name
    with resources.as_file(ref) as p:
        return load_image(p)
