"""Tuning scenes only (issue 16): how much of the frame a CG step of `pull`'s solve touches, to size the
gain of filtering only there.  Per scene, as shares of the frame: the automatic trimap's unknown pixels; the
pixels with a free entry (unknown, plus known pixels within the largest blur radius + 1 of the other label:
B behind the foreground, and B of the background where the pinhole blurs it, as cpp/solver/initial.cc
frees them); their support under the blur (dilated by the same radius: where J v can be non-zero); and the
share the filters would still visit row by row (each row from its first to its last support pixel).

    .venv/bin/python benchmarks/adhoc/step_support.py CACHE t0,t1,t2,t3,t4

CACHE and the scene names as in untextured_regions.py.  Never run on the validation split.
"""
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions as ur  # noqa: E402
from defocusmatte import pipeline  # noqa: E402


def main(argv):
    cache, names = argv[0], ur.scene_names(argv[1])
    for name in names:
        label, sensors, camera, _, _ = ur.load(name, cache)
        rf, rb = pipeline.radii_from_camera(camera)
        tri = ur.automatic_trimap(sensors, camera, {})
        grow = int(np.ceil(max(rf, rb))) + 1
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * grow + 1, 2 * grow + 1))
        near = lambda mask: cv2.dilate(mask.astype(np.uint8), kernel) > 0  # noqa: E731
        unknown = tri == 128
        free = unknown | ((tri == 255) & near(tri != 255)) | ((tri == 0) & near(tri != 0))
        support = near(free)
        spans = sum(int(idx[-1] - idx[0] + 1) for idx in (np.flatnonzero(row) for row in support) if idx.size)
        print(f"{name:4s} {label:30s} radius + 1 {grow:2d}: unknown {unknown.mean():.2f} free {free.mean():.2f} "
              f"support {support.mean():.2f} row spans {spans / tri.size:.2f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
