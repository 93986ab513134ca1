"""How well the model's disk kernel reproduces the ray tracer's pinhole image over pure background
(issue 15 / 19 §4; tuning scenes only).

Over background farther than r_F + r_B + 4 px from any foreground (alpha_gt = 0) and the frame's border,
the pinhole image is the background-focused one blurred by the pinhole's own background blur p:
I_P = I_B (x) disk(p).  Per scene this prints the RMS of I_P - I_B (x) disk(p) (linear units) at the
camera's p (Eq. 2 with its pinhole f-number: the radius `pull --camera` takes, without its rule that a blur
below half a pixel counts as none) and at each p of a scan, and the scan's best p: a kernel that matches
the renderer is best at the camera's p, at the scene's noise floor.  With ``--noise-free`` each scene is
re-rendered without noise first (cached as ``NAME_n0``).

    .venv/bin/python benchmarks/adhoc/pinhole_kernel_residual.py CACHE w10,w1,w5,t4 --noise-free

Scene names as in untextured_regions.py (its cache).  Never run on the validation split.
"""
from __future__ import annotations

import dataclasses
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions  # noqa: E402
from defocusmatte import pipeline  # noqa: E402
from defocusmatte.model import disk_filter, psf_radius  # noqa: E402

SCAN = (0.0, 0.25, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2)


def noise_free(name, cache):
    """The scene `name` rendered again without noise, cached as NAME_n0 (the same render seed)."""
    path = os.path.join(cache, f"{name}_n0.npz")
    if not os.path.exists(path):
        untextured_regions.render_to_cache(dataclasses.replace(untextured_regions.scene_spec(name), noise=0.0), path)
    return f"{name}_n0"


def background_far_from_foreground(gt, reach):
    keep = cv2.erode((gt <= 0).astype(np.uint8), np.ones((2 * reach + 1, 2 * reach + 1), np.uint8)).astype(bool)
    keep[:reach] = keep[-reach:] = False
    keep[:, :reach] = keep[:, -reach:] = False
    return keep


def main(argv):
    cache, names = argv[1], argv[2].split(",")
    os.makedirs(cache, exist_ok=True)
    for name in names:
        if "--noise-free" in argv[3:]:
            name = noise_free(name, cache)
        label, sensors, camera, gt, _ = untextured_regions.load(name, cache)
        c = pipeline.camera_values(camera)
        p = psf_radius(c["focal_mm"], c["pinhole_fnumber"], c["pixel_um"], c["fg_depth_m"], c["bg_depth_m"])
        rf, rb = pipeline.radii_from_camera(camera)
        where = background_far_from_foreground(gt, int(rf + rb + 4))
        P, B = (np.ascontiguousarray(s, np.float32) for s in (sensors[0], sensors[2]))

        def rms(radius):
            return float(np.sqrt(np.mean((P - np.asarray(disk_filter(B, float(radius))))[where] ** 2)))

        scan = [(r, rms(r)) for r in SCAN]
        best = min(scan, key=lambda t: t[1])
        print(f"{name:7s} {label:28s} pixels {int(where.sum()):6d} | camera p {p:.3f}: {rms(p):.5f} | best of scan "
              f"p {best[0]:.2f}: {best[1]:.5f} | " + " ".join(f"{r:.2f}:{e:.4f}" for r, e in scan), flush=True)


if __name__ == "__main__":
    main(sys.argv)
