"""Session 16 (issue 19 §4), synthetic only: the background prior of docs/experiments/background_prior.patch
(apply it first: `background_prior` is not an option of HEAD) on a disc of foreground over a background,
the filter model's own images with Gaussian noise, the disc's core known and a ring of opaque foreground
left unknown.  Mean |alpha - alpha_gt| by distance from the centre (px; the edge is at 24.5) and over the
unknown band, per prior weight.

    .venv/bin/python benchmarks/adhoc/background_prior_disc.py 0.015 flat texture

Arguments: noise std, the foreground's kind (``flat`` or a `synth.background_texture` kind), the
background's kind.
"""
import sys

import numpy as np

from defocusmatte import pipeline, solver, synth
from defocusmatte.model import simulate_sensors


def main(argv):
    noise, fg_kind, bg_kind = float(argv[0]), argv[1], argv[2]
    H, W, r = 72, 96, 4.0
    yy, xx = np.mgrid[:H, :W]
    d = np.hypot(yy - 36, xx - 48)
    alpha = np.clip(24.5 - d, 0, 1).astype(np.float32)
    if fg_kind == "flat":
        fg = np.empty((H, W, 3), np.float32)
        fg[:] = (0.8, 0.5, 0.3)
    else:
        fg = (0.3 + 0.5 * synth.background_texture(H, W, seed=5, kind=fg_kind)).astype(np.float32)
    bg = synth.background_texture(H, W, seed=3, kind=bg_kind).astype(np.float32)
    rng = np.random.default_rng(0)
    images = [np.clip(i + rng.normal(0, noise, i.shape), 0, 1).astype(np.float32)
              for i in simulate_sensors(alpha, fg, bg, r, r)]
    trimap = np.full((H, W), 128, np.uint8)
    trimap[d > 32] = 0
    trimap[d < 8] = 255
    band = trimap == 128
    for weight in (0.0, 0.05, 0.1):
        result = solver.solve(*images, trimap, r, r, dict(pipeline.real_camera_solve_options(),
                                                           background_prior=weight))
        error = np.abs(result.alpha - alpha)
        rings = " ".join(f"{lo}-{hi} px {error[band & (d >= lo) & (d < hi)].mean():.4f}"
                         for lo, hi in ((8, 16), (16, 23), (23, 26), (26, 32)))
        print(f"weight {weight}: {rings} | band {error[band].mean():.4f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
