"""Image files through the C++ core's OpenImageIO layer.

Values are linear float32.  8-bit files are sRGB-encoded by default, 16-bit and
float files linear; ``encoding="srgb"`` or ``"linear"`` overrides that.
"""
from __future__ import annotations

import os

import numpy as np

from . import _core

__all__ = ["read_image", "write_image", "read_rgb", "read_grey", "linear_to_srgb", "linear_to_srgb8",
           "srgb_to_linear", "srgb8_to_linear", "write_trimap", "opencv_path"]


def read_image(path, *, encoding="auto"):
    """Reads `path` as float32 (H, W, C) linear values in [0, 1]."""
    return _core.read_image(os.fsencode(os.fspath(path)), encoding)


def write_image(path, image, *, bits=16, encoding="auto"):
    """Writes float32 (H, W) or (H, W, C) linear values; atomic (temp + rename)."""
    _core.write_image(os.fsencode(os.fspath(path)), np.ascontiguousarray(image, dtype=np.float32), int(bits),
                      encoding)


def write_trimap(path, trimap):
    """Writes a trimap (H, W) of 0 / 128 / 255 as an 8-bit grey PNG, values as given."""
    _core.write_image(os.fsencode(os.fspath(path)), np.asarray(trimap, np.float32) / np.float32(255.0), 8,
                      "linear")


def opencv_path(path):
    """`path` as OpenCV's video functions take it; ValueError for a name that
    is not UTF-8 (OpenCV cannot open one)."""
    text = os.fsdecode(os.fspath(path))
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError(f"OpenCV cannot open a path that is not UTF-8: {text}") from None
    return text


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


def _floats(v):
    """`v` as float64 when it is float64 (or a Python list), else float32."""
    a = np.asarray(v)
    return a.astype(np.float64 if a.dtype == np.float64 or a.dtype == object else np.float32)


def linear_to_srgb(v):
    """sRGB encoding (IEC 61966-2-1) on [0, 1], values outside clipped, as the writer applies it.
    The one Python copy of the transfer function (C++: cpp/io/image_io.h); float64 stays float64."""
    v = np.clip(_floats(v), 0.0, 1.0)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * v ** (1 / 2.4) - 0.055).astype(v.dtype)


def linear_to_srgb8(v):
    """`linear_to_srgb` as 8-bit values (rounded), e.g. for previews and OpenCV's 8-bit algorithms."""
    return np.clip(np.rint(linear_to_srgb(v) * 255.0), 0, 255).astype(np.uint8)


def srgb_to_linear(v):
    """sRGB decoding (IEC 61966-2-1) on [0, 1], values outside clipped; float64 stays float64."""
    v = np.clip(_floats(v), 0.0, 1.0)
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4).astype(v.dtype)


_SRGB8_TABLE = None


def srgb8_to_linear(u8):
    """Linear float32 values of 8-bit sRGB codes, by table (`srgb_to_linear` of code / 255)."""
    global _SRGB8_TABLE
    if _SRGB8_TABLE is None:
        _SRGB8_TABLE = srgb_to_linear(np.arange(256, dtype=np.float64) / 255.0).astype(np.float32)
    return _SRGB8_TABLE[np.asarray(u8, np.uint8)]


