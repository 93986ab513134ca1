"""Tuning scenes only (issue 15): `calibrate.estimate_radii` on the ideal rig of untextured_regions.py's
tuning scenes, the pinhole's background blur against the truth, with and without the noise correction of
its scan (`calibrate.NOISE_CORRECTED_PINHOLE`): per scene the true blur and both estimates (where it came
from when it was not fitted: then both are the same fallback), and over the scenes whose blur is fitted the
median and mean absolute error and how many are off by more than issue 15's 0.3 px.

    .venv/bin/python benchmarks/adhoc/pinhole_blur_tuning.py CACHE all+fine

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions  # noqa: E402
from defocusmatte import calibrate, pipeline  # noqa: E402


def main(argv):
    cache, names = argv[0], untextured_regions.scene_names(argv[1])
    errors = {False: [], True: []}
    for name in names:
        label, sensors, camera, _, _ = untextured_regions.load(name, cache)
        truth = pipeline.pinhole_background_radius(camera)
        found = {}
        for corrected in (False, True):
            calibrate.NOISE_CORRECTED_PINHOLE = corrected
            found[corrected] = calibrate.estimate_radii(*sensors).pinhole_bg
        calibrate.NOISE_CORRECTED_PINHOLE = True
        fitted = found[True].source == "fit"
        if fitted:
            for corrected in (False, True):
                errors[corrected].append(abs(found[corrected].value - truth))
        source = "" if fitted else f"  ({found[True].source[:40]})"
        print(f"{name:4s} {label:30s} true {truth:.2f} | plain {found[False].value:.2f} | noise-corrected "
              f"{found[True].value:.2f}{source}", flush=True)
    for corrected, label in ((False, "plain"), (True, "noise-corrected")):
        e = np.array(errors[corrected])
        print(f"{label}: {len(e)} fitted scenes, |error| median {np.median(e):.3f} mean {e.mean():.3f} px, "
              f"over 0.3 px on {int(np.sum(e > 0.3))}")


if __name__ == "__main__":
    main(sys.argv[1:])
