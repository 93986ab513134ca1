"""Issue 15 / the model (session 21): how wide the model's disk(r) is against the disk a ray-traced lens draws
on the pixel grid (each pixel's share of the disk's area, 32 x 32 points per pixel).

Per radius: the spread across the rows (sum k dx^2) of `model.disk_kernel(r)` over the exact disk's, the same
along the columns (dy^2), the largest weight difference, and the radius r' whose model disk best matches the
exact disk of radius r as a filter (least squares over a random image, r' in steps of 0.01 px).  No scene is
read; nothing is tuned on it.  It measures the shipped kernel (since session 22 that
of docs/experiments/disk_row_spread.patch; the old one is in git before bd5a561).

    .venv/bin/python benchmarks/adhoc/disk_kernel_width.py 0.6,1,1.5,2.2,3,4.96,6.7,9.3,13
"""
import sys
from pathlib import Path

import numpy as np
from scipy import ndimage

from defocusmatte import model

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))
from test_model import _disk_area_per_pixel as exact_disk  # noqa: E402  (the test's exact disk, 32 x 32 points)


def spread(kernel, axis):
    R = kernel.shape[0] // 2
    d2 = (np.arange(-R, R + 1) ** 2).astype(np.float64)
    return float((kernel * (d2[None, :] if axis == "x" else d2[:, None])).sum())


def main(argv):
    radii = [float(v) for v in argv[0].split(",")]
    image = np.random.default_rng(0).random((96, 96, 1)).astype(np.float32)
    print("r | across rows / exact | along columns / exact | max |k - exact| | best-matching model radius")
    for r in radii:
        k = np.asarray(model.disk_kernel(r), np.float64)
        exact = exact_disk(r)
        target = ndimage.convolve(image[..., 0], exact, mode="nearest")
        candidates = np.arange(max(r - 0.4, 0.5), r + 0.4001, 0.01)
        errors = [np.mean((model.disk_filter(image, q)[..., 0] - target)[20:-20, 20:-20] ** 2) for q in candidates]
        print(f"{r:5.2f} | {spread(k, 'x') / spread(exact, 'x'):.4f} | {spread(k, 'y') / spread(exact, 'y'):.4f} | "
              f"{np.abs(k - exact).max():.4f} | {candidates[int(np.argmin(errors))]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
