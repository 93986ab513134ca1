"""Tuning scenes only (issue 15): `pull --align` on `bench_calibrate.rig_faults`'s misregistered rig (the camera
given), its frame SAD /1000 split by the automatic trimap's label and the truth: known foreground that is not
(alpha_gt < 0.95), known background that is not (> 0.05), and unknown pixels that are background (< 0.02),
opaque (> 0.98) or mixed; each part's pixel count and SAD.  Run at a commit and with a patch of
docs/experiments applied (session 29: `registration_noise_gain.patch`, whose prototype skips its gains with
DM_NOGAIN=1 in the environment).

    .venv/bin/python benchmarks/adhoc/align_error_split.py 0

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import aligned_pull, misregistered_scenes  # noqa: E402
from defocusmatte import metrics  # noqa: E402


def main(argv):
    for spec, scene, _, camera, faulty in misregistered_scenes(argv[0]):
        result = aligned_pull(faulty, camera)
        truth, tri = scene.alpha, result.trimap
        error = np.abs(result.alpha - truth)
        parts = {"known fg wrong": (tri == 255) & (truth < 0.95), "known bg wrong": (tri == 0) & (truth > 0.05),
                 "unknown bg": (tri == 128) & (truth < 0.02), "unknown opaque": (tri == 128) & (truth > 0.98),
                 "unknown mixed": (tri == 128) & (truth >= 0.02) & (truth <= 0.98)}
        split = ", ".join(f"{name} {int(mask.sum())} px {error[mask].sum() / 1000:.3f}" for name, mask in parts.items())
        print(f"{spec.label:30s} SAD {metrics.sad(result.alpha, truth):.3f}: {split}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
