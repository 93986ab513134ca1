"""Image files through the C++ core's OpenImageIO layer.

Values are linear float32.  8-bit files are sRGB-encoded by default, 16-bit and
float files linear; ``encoding="srgb"`` or ``"linear"`` overrides that.
"""
from __future__ import annotations

import numpy as np

from . import _core

__all__ = ["read_image", "write_image", "read_rgb", "read_grey"]


def read_image(path, *, encoding="auto"):
    """Reads `path` as float32 (H, W, C) linear values in [0, 1]."""
    return _core.read_image(str(path), encoding)


def write_image(path, image, *, bits=16, encoding="auto"):
    """Writes float32 (H, W) or (H, W, C) linear values; atomic (temp + rename)."""
    _core.write_image(str(path), np.ascontiguousarray(image, dtype=np.float32), int(bits), encoding)


def read_rgb(path, *, encoding="auto"):
    """Reads an image as (H, W, 3): grey is repeated, an alpha channel dropped."""
    image = read_image(path, encoding=encoding)
    channels = image.shape[2]
    if channels in (1, 2):
        return np.repeat(image[..., :1], 3, axis=2)
    if channels in (3, 4):
        return np.ascontiguousarray(image[..., :3])
    raise ValueError(f"{path}: expected 1-4 channels, got {channels}")


def read_grey(path, *, encoding="linear"):
    """Reads one channel (the first) as (H, W); for mattes and trimaps."""
    return np.ascontiguousarray(read_image(path, encoding=encoding)[..., 0])


def _srgb_to_linear(v):
    """sRGB decoding on [0, 1] (for display values such as trimaps in previews)."""
    v = np.clip(np.asarray(v, np.float32), 0.0, 1.0)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(np.float32)
