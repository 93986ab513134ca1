"""Tuning scenes only (issue 15): whether the registered foreground sensor's resampling blur, which the pinhole
image does not share, is what biases `pull --align`'s alpha low over opaque foreground.  One noise draw of the
misregistered rig (`align_pixel_weights.misregistered_tuning_scene`: tuning scene K, noise draw DRAW), its `--align` pull's
trimap given to two pulls of the registered sensors (no registration, so no pixel weights): with the pinhole
as recorded, and with the pinhole as the foreground sensor sees it (`calibrate.pinholes_as_registered`, the
round trip the trimap's cues already use).  Prints each pull's raw and shipped SAD (/1000) and its raw alpha
over the unknown pixels whose truth is opaque.

    .venv/bin/python benchmarks/adhoc/align_pinhole_resampled_solve.py 7 0

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import misregistered_tuning_scene  # noqa: E402
from defocusmatte import calibrate, metrics, pipeline  # noqa: E402


def main(argv):
    k, d = int(argv[0]), int(argv[1])
    spec, scene, _, camera, faulty = misregistered_tuning_scene(k, d)
    cam = camera.to_dict()
    trimap = pipeline.pull(*faulty, camera=cam, options=pipeline.PullOptions(align=True)).trimap
    registered, registration, valid = pipeline.registered_images(
        tuple(pipeline.check_sensor_images(*faulty)), None, None, cam, True)
    seen = calibrate.pinholes_as_registered(registered[0], registration)
    opaque = (trimap == 128) & (scene.alpha > 0.98) & valid
    for name, pinhole in (("pinhole as recorded", registered[0]), ("pinhole as the fg sensor sees it", seen[0])):
        result = pipeline.pull(pinhole, registered[1], registered[2], camera=cam, trimap=trimap)
        alpha = result.raw_alpha[opaque]
        print(f"{spec.label}, draw {d}, {name}: raw SAD {metrics.sad(result.raw_alpha, scene.alpha):.3f}, shipped "
              f"{metrics.sad(result.alpha, scene.alpha):.3f}; raw alpha over the {alpha.size} unknown opaque pixels "
              f"mean {alpha.mean():.3f}, under 0.9 {np.mean(alpha < 0.9):.1%}")


if __name__ == "__main__":
    main(sys.argv[1:])
