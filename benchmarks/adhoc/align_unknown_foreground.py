"""Tuning scenes only (issue 15 / 19): how much of the opaque foreground (alpha_gt >= 0.99) the automatic trimap
leaves unknown on the ideal rig and on `bench_calibrate.rig_faults`'s misregistered rig (`pull --align`, the
camera given), and what the registered rig's raw solve makes of those unknown opaque pixels: their count, mean
raw alpha and how many end below 0.9.  Run at a commit, and with
docs/experiments/pyramid_antialias_coarse_discrimination.patch applied and the core rebuilt, to see where the
registered rocket's loss with it lies (session 29).

    .venv/bin/python benchmarks/adhoc/align_unknown_foreground.py 7

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import aligned_pull, misregistered_scenes  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402


def main(argv):
    for spec, scene, sensors, camera, faulty in misregistered_scenes(argv[0]):
        opaque = scene.alpha >= 0.99
        ideal = pipeline.pull(*sensors, camera=camera.to_dict())
        aligned = aligned_pull(faulty, camera)
        unknown = opaque & (aligned.trimap == 128)
        raw = aligned.raw_alpha[unknown]
        print(f"{spec.label:30s} opaque unknown: ideal {np.mean(ideal.trimap[opaque] == 128):.2f}, registered "
              f"{np.mean(aligned.trimap[opaque] == 128):.2f} | registered SAD {metrics.sad(aligned.alpha, scene.alpha):.3f} "
              f"(ideal {metrics.sad(ideal.alpha, scene.alpha):.3f}); its unknown opaque pixels {unknown.sum()}, raw "
              f"alpha mean {raw.mean():.3f}, below 0.9: {int(np.sum(raw < 0.9))}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
