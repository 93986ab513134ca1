"""The trimap's labels (0 / 128 / 255): composing them, a user's trimap read and checked."""
from __future__ import annotations

import math

import numpy as np


BACKGROUND = 0
UNKNOWN = 128
FOREGROUND = 255


def _compose(fg, bg):
    tri = np.full(fg.shape, UNKNOWN, np.uint8)
    tri[bg] = BACKGROUND
    tri[fg] = FOREGROUND
    return tri


def _border_unknown(tri, width):
    w = int(math.ceil(width))
    if w <= 0:
        return tri
    w = min(w, (min(tri.shape) + 1) // 2)
    tri[:w] = UNKNOWN
    tri[-w:] = UNKNOWN
    tri[:, :w] = UNKNOWN
    tri[:, -w:] = UNKNOWN
    return tri


def read_trimap(array):
    """Normalise a user trimap to 0 / 128 / 255: the one rule every reader uses.

    Each value is taken as a share of its type's full scale and rounded to 8
    bits: 0 is background, 255 (full scale) is foreground, anything else is
    unknown.  Files are read this way too (`defocusmatte pull --trimap` and
    `defocusmatte-cli solve`, whose reader in cpp/cli/matte_folder.cc rounds
    the same way).

    Parameters
    ----------
    array : array_like
        H x W, or H x W x C (the first channel is used).  Full scale: 255 for
        ``uint8`` and for other integer types (Python's 0 / 128 / 255),
        65535 for ``uint16`` (16-bit files), True for ``bool``, 1.0 for
        floats (a float array whose maximum exceeds 1 is read on the 0..255
        scale).

    Returns
    -------
    numpy.ndarray
        ``uint8`` H x W trimap with values in {0, 128, 255}.

    Raises
    ------
    ValueError
        For arrays that are not 2-D or 3-D, or hold NaN or infinities.
    """
    a = np.asarray(array)
    if a.ndim == 3:
        a = a[..., 0]
    if a.ndim != 2:
        raise ValueError(f"a trimap must be H x W (or H x W x C), got shape {np.shape(array)}")
    if a.dtype == np.bool_:
        levels = a.astype(np.float64) * 255.0
    elif np.issubdtype(a.dtype, np.integer):
        levels = a.astype(np.float64) * (255.0 / 65535.0 if a.dtype == np.uint16 else 1.0)
    elif np.issubdtype(a.dtype, np.floating):
        if not np.all(np.isfinite(a)):
            raise ValueError("trimap holds NaN or infinite values")
        top = 255.0 if a.size and float(a.max()) > 1.0 else 1.0
        levels = a.astype(np.float64) * (255.0 / top)
    else:
        raise ValueError(f"unsupported trimap dtype {a.dtype}")
    levels = np.rint(levels)
    out = np.full(a.shape, UNKNOWN, np.uint8)
    out[levels == 0] = BACKGROUND
    out[levels == 255] = FOREGROUND
    return out


def validate_trimap(trimap, shape=None):
    """Check that a trimap is usable by the solver.

    Parameters
    ----------
    trimap : array_like
        ``uint8`` H x W array with values in {0, 128, 255} (see `read_trimap`).
    shape : tuple of int, optional
        The expected ``(H, W)``.

    Returns
    -------
    numpy.ndarray
        The trimap as a ``uint8`` array (not a copy when already one).

    Raises
    ------
    ValueError
        ``"trimap must be a 2-D array ..."``, ``"trimap has shape ... but the
        images have ..."``, ``"trimap values must be 0, 128 or 255 ..."``,
        ``"trimap has no unknown pixels"`` or ``"trimap has no known
        pixels"``.
    """
    t = np.asarray(trimap)
    if t.ndim != 2:
        raise ValueError(f"trimap must be a 2-D array, got shape {t.shape}")
    if shape is not None and tuple(t.shape) != tuple(shape)[:2]:
        raise ValueError(f"trimap has shape {t.shape} but the images have {tuple(shape)[:2]}")
    if t.dtype != np.uint8:
        if not np.issubdtype(t.dtype, np.number) or not np.all(np.isin(t, (0, 128, 255))):
            raise ValueError("trimap values must be 0, 128 or 255 (use read_trimap for user files)")
        t = t.astype(np.uint8)
    bad = ~np.isin(t, (BACKGROUND, UNKNOWN, FOREGROUND))
    if bad.any():
        raise ValueError(f"trimap values must be 0, 128 or 255 (use read_trimap for user files); "
                         f"found {sorted(np.unique(t[bad]).tolist())[:5]}")
    if t.size == 0:
        raise ValueError("trimap is empty")
    unknown = t == UNKNOWN
    if not unknown.any():
        raise ValueError("trimap has no unknown pixels")
    if unknown.all():
        raise ValueError("trimap has no known pixels")
    return t
