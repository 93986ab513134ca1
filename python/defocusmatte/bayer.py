"""Raw sensor input: single-channel Bayer mosaics to linear RGB (issue 15).

A colour sensor records one channel per pixel through a 2x2 filter pattern
(`PATTERNS`, named by the colours of the pattern's top-left cell read left to
right, top to bottom).  `demosaic` fills in the other two channels with
Malvar, He and Cutler's gradient-corrected linear interpolation (2004, what
the paper's rig used), from the ``colour-demosaicing`` package.  It keeps every
channel on its own pixel grid: a demosaic that shifts red and blue by half a
pixel, with one sensor mirrored by a beam splitter, shifts them in opposite
directions in the two images, and the solver reads the difference as defocus
(the paper's "checkerboard" alpha, §8.3).

Demosaic in the sensor's own pixel grid, before any mirroring or registration:
the pattern belongs to the sensor, not to the scene.
"""
from __future__ import annotations

import warnings

import numpy as np

__all__ = ["PATTERNS", "SENSOR_NAMES", "demosaic", "mosaic", "check_pattern", "check_sensor_patterns",
           "read_mosaic"]

PATTERNS = ("RGGB", "BGGR", "GRBG", "GBRG")
SENSOR_NAMES = ("pinhole", "foreground", "background")  # the keys of a {sensor: pattern} mapping


def check_pattern(pattern):
    """`pattern` upper-cased, or ValueError naming the accepted ones."""
    text = str(pattern).upper()
    if text not in PATTERNS:
        raise ValueError(f"Bayer pattern must be one of {', '.join(PATTERNS)}, got {pattern!r}")
    return text


def check_sensor_patterns(patterns):
    """A {sensor: pattern} mapping (CAMERA.json's ``bayer``, ``VideoOptions.bayer``) with its patterns
    upper-cased, or ValueError naming what is wrong."""
    if not isinstance(patterns, dict) or not set(patterns) <= set(SENSOR_NAMES):
        raise ValueError(f"bayer must map pinhole / foreground / background to a pattern, got {patterns!r}")
    return {sensor: check_pattern(pattern) for sensor, pattern in patterns.items()}


def _single_channel(image, what):
    a = np.asarray(image)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim != 2:
        raise ValueError(f"{what} must be a single-channel mosaic (H x W), got shape {a.shape}")
    if min(a.shape) < 2:
        raise ValueError(f"{what} is too small for a 2x2 Bayer pattern ({a.shape[1]}x{a.shape[0]})")
    return a


def demosaic(image, pattern, *, what="the mosaic"):
    """Linear RGB float32 (H, W, 3) from a single-channel mosaic (H, W) or
    (H, W, 1) of linear values, by Malvar-He-Cutler; the result is clipped to
    the input's range [0, max] (the filters overshoot a little at edges).
    ValueError for a bad shape, pattern or value, or when the
    ``colour-demosaicing`` package is missing (``pip install
    defocusmatte[raw]``)."""
    pattern = check_pattern(pattern)
    a = _single_channel(image, what)
    if not np.issubdtype(a.dtype, np.floating) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must hold finite floating-point linear values")
    with warnings.catch_warnings():
        # (colour-demosaicing 0.2 imports scipy.ndimage.filters, which SciPy deprecates)
        warnings.simplefilter("ignore", DeprecationWarning)
        try:
            from colour_demosaicing import demosaicing_CFA_Bayer_Malvar2004
        except ImportError:  # pragma: no cover - depends on the environment
            raise ValueError("Bayer input needs the colour-demosaicing package "
                             "(pip install 'defocusmatte[raw]')") from None
        # The package's filters reflect the mosaic about its edge pixels' outer sides, which puts a
        # site of the wrong colour next to each edge: the first and last two rows and columns come out
        # with the neighbouring channel's values.  Mirrored about the edge pixels' centres instead, an
        # even margin keeps every site's colour, and the 5 x 5 filters see a valid mosaic everywhere.
        margin = 2
        padded = np.pad(a.astype(np.float64), margin, mode="reflect")
        rgb = demosaicing_CFA_Bayer_Malvar2004(padded, pattern)[margin:-margin, margin:-margin]
    return np.clip(rgb, 0.0, max(float(a.max()), 0.0)).astype(np.float32)


def _sites(shape, pattern):
    """Boolean masks (red, green, blue) of the pattern's pixels."""
    h, w = shape
    masks = {c: np.zeros((h, w), bool) for c in "RGB"}
    for k, colour in enumerate(pattern):
        masks[colour][k // 2::2, k % 2::2] = True
    return masks["R"], masks["G"], masks["B"]


def mosaic(image, pattern):
    """The single-channel mosaic (H, W) a sensor with `pattern` records of an
    RGB image (H, W, 3): each pixel keeps the channel of its filter."""
    pattern = check_pattern(pattern)
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3:
        raise ValueError(f"mosaic needs an H x W x 3 image, got shape {a.shape}")
    out = np.zeros(a.shape[:2], a.dtype)
    for channel, mask in enumerate(_sites(a.shape[:2], pattern)):
        out[mask] = a[..., channel][mask]
    return out


def read_mosaic(path, pattern, *, encoding="auto", what="image"):
    """The single-channel Bayer mosaic in the file `path` (decoded as `encoding`, see
    `defocusmatte.io.read_image`), demosaiced: linear float32 (H, W, 3).  ValueError when the file
    holds more than one channel, or as `demosaic`."""
    from . import io
    image = io.read_image(path, encoding=encoding)
    if image.shape[2] != 1:
        raise ValueError(f"{what} must be a single-channel Bayer mosaic for --bayer {check_pattern(pattern)}, "
                         f"got {image.shape[2]} channels: {path}")
    return demosaic(image, pattern, what=what)
