"""The second pass: a tighter trimap from the alpha of a first solve."""
from __future__ import annotations

import numpy as np

from .helpers import distance_to
from .labels import _border_unknown, _compose
from .options import TrimapOptions
from .regions import _drop_small


def refine_trimap(alpha, options=None, radius=None):
    """Re-derive a trimap from the alpha matte of a first solve.

    Pixels well inside the ``alpha < options.refine_low`` region become
    background, pixels well inside the ``alpha > options.refine_high`` region
    become foreground, and everything within ``options.refine_margin`` pixels
    of a fractional alpha (or of the other class) is unknown.  This is the
    second pass of an iterative trimap, and also the paper's forward
    propagation of a trimap from one video frame to the next (Section 8.3,
    "at least 10 pixels in": pass ``refine_margin=10``).

    Parameters
    ----------
    alpha : array_like
        H x W alpha matte in [0, 1].
    options : TrimapOptions, optional
        Uses ``refine_low``, ``refine_high``, ``refine_margin``,
        ``min_region`` and ``border``.
    radius : float, optional
        The larger PSF radius.  Unless ``options.border`` says otherwise, a
        strip of this width along the image border is unknown (the first
        solve is least reliable there); ``None``: no strip.

    Returns
    -------
    numpy.ndarray
        ``uint8`` H x W trimap (0 / 128 / 255).
    """
    opts = TrimapOptions() if options is None else options
    opts.check()
    alpha = np.asarray(alpha, np.float64)
    if alpha.ndim != 2:
        raise ValueError(f"alpha must be H x W, got shape {alpha.shape}")
    alpha = np.nan_to_num(alpha, nan=0.5)
    low = alpha < opts.refine_low
    high = alpha > opts.refine_high
    margin = opts.refine_margin
    # Distance to the nearest pixel that is not background-ish / foreground-ish.
    bg = distance_to(~low) > margin
    fg = distance_to(~high) > margin
    bg = _drop_small(bg, opts.min_region)
    fg = _drop_small(fg, opts.min_region)
    border = opts.border if opts.border is not None else (radius or 0.0)
    return _border_unknown(_compose(fg, bg), float(border))
