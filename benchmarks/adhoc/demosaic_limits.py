"""Tuning photographs only (issue 15's Bayer bar, 38 dB): where Malvar-He-Cutler's round-trip error lies, and
whether a residual-interpolation demosaic (Kiku et al. 2013: red and blue from a guided filter on green, the
residual at the recorded sites interpolated bilinearly) could close it.  Per photograph (native size, decoded
to linear, RGGB): Malvar's PSNR per channel and over the frame; red / blue by residual interpolation on
Malvar's green (window radius 2, eps 1e-6), and on the TRUE green (an oracle: no demosaic can do better
than its red and blue from a perfect green).

    .venv/bin/python benchmarks/adhoc/demosaic_limits.py GT01,GT03,GT05,GT10,GT14,GT16

Never run on the validation split.
"""
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from bench_calibrate import _psnr, linear_photograph  # noqa: E402
from defocusmatte import bayer  # noqa: E402


def _box(x, r):
    return cv2.boxFilter(x, -1, (2 * r + 1, 2 * r + 1), normalize=False, borderType=cv2.BORDER_REFLECT)


def guided_from_sites(guide, mosaic, sites, r=2, eps=1e-6):
    """The channel recorded at `sites` predicted as a local linear function of `guide`, fitted on the sites."""
    m = sites.astype(np.float64)
    n = _box(m, r) + 1e-12
    mean_g, mean_v = _box(guide * m, r) / n, _box(mosaic * m, r) / n
    a = (_box(guide * mosaic * m, r) / n - mean_g * mean_v) / (_box(guide * guide * m, r) / n - mean_g ** 2 + eps)
    b = mean_v - a * mean_g
    count = _box(np.ones_like(m), r)
    return _box(a, r) / count * guide + _box(b, r) / count


def _bilinear(values, sites):
    k = np.array([[1, 2, 1], [2, 4, 2], [1, 2, 1]], np.float64)
    m = sites.astype(np.float64)
    return (cv2.filter2D(values * m, -1, k, borderType=cv2.BORDER_REFLECT)
            / cv2.filter2D(m, -1, k, borderType=cv2.BORDER_REFLECT))


def residual_interpolation(mosaic, sites, green):
    """Red or blue from the mosaic's `sites` and a full green plane."""
    tentative = guided_from_sites(green, mosaic, sites)
    out = tentative + _bilinear(np.where(sites, mosaic - tentative, 0.0), sites)
    out[sites] = mosaic[sites]
    return out


def _db(a, b):
    return -10.0 * np.log10(np.mean((a - b) ** 2))


def main(names):
    for name in names.split(","):
        linear = linear_photograph(name).astype(np.float64)
        mosaic = bayer.mosaic(linear, "RGGB")
        red, _, blue = bayer._sites(mosaic.shape, "RGGB")
        malvar = bayer.demosaic(mosaic.astype(np.float32), "RGGB").astype(np.float64)
        line = (f"{name}: Malvar frame {_psnr(malvar, linear):.2f} dB, R / G / B "
                + " / ".join(f"{_db(malvar[..., c], linear[..., c]):.2f}" for c in range(3)))
        for tag, green in (("Malvar's green", malvar[..., 1]), ("true green", linear[..., 1])):
            rgb = np.stack([residual_interpolation(mosaic, red, green), green,
                            residual_interpolation(mosaic, blue, green)], axis=2)
            rgb = np.clip(rgb, 0.0, mosaic.max())
            line += (f" | RI on {tag}: frame {_psnr(rgb, linear):.2f}, R {_db(rgb[..., 0], linear[..., 0]):.2f}"
                     f" B {_db(rgb[..., 2], linear[..., 2]):.2f}")
        print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1])
