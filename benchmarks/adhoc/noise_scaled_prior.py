"""Tuning split only (issue 19 §4): does the solve's prior want a weight in proportion to the sensor noise?

Prints, per scene (untextured_regions.py's names; renders cached in CACHE), the frame's sensor noise as
docs/experiments/noise_scaled_prior.patch measures it (`sensor_noise_sigma` below: the median over the frame
of the pixelwise minimum of the windowed energies of I_P - I_F and I_P - I_B (x) disk(r_p), per channel and
sensor), in %, beside the scene's own noise parameter.  The pulls themselves come from untextured_regions.py:
every prior weight scaled by one factor (`'{"solve": {"matting_laplacian": 0.3 L, "discrimination": 0.03 L,
"alpha_coherence": 0.001 L, "foreground_coherence": 0.001 L, "background_coherence": 0.001 L}}'`), or, with
the patch applied, `'{"pull": {"prior_reference_noise": 0.0075}}'`.

    .venv/bin/python benchmarks/adhoc/noise_scaled_prior.py CACHE all

Never run on the validation split.
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions  # noqa: E402
from defocusmatte import pipeline  # noqa: E402
from defocusmatte.trimap.helpers import _blur, _disk, _sq  # noqa: E402


def sensor_noise_sigma(pinhole, foreground, background, pinhole_bg_radius=0.0, window=2.0):
    P, F, B = (np.asarray(image, np.float64) for image in (pinhole, foreground, background))
    B_as_pinhole = _disk(B, pinhole_bg_radius) if pinhole_bg_radius else B
    energy = np.minimum(_blur(_sq(P - F), window), _blur(_sq(P - B_as_pinhole), window))
    return math.sqrt(float(np.median(energy)) / (2.0 * P.shape[2]))


def main(argv):
    cache, names = argv[0], untextured_regions.scene_names(argv[1])
    for name in names:
        label, sensors, camera, gt, user = untextured_regions.load(name, cache)
        sigma = sensor_noise_sigma(*sensors, pipeline.pinhole_background_radius(camera))
        print(f"{name:4s} {label:30s} sensor noise {100 * sigma:.3f} % (the scene's shot noise at signal 1: "
              f"{100 * untextured_regions.scene_spec(name).noise:.2f} %)", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
