"""Tuning scenes only (issue 15): `pull --align` on `bench_calibrate.rig_faults`'s misregistered rig, the
product's path (the registration it finds, defaults), against `pull` on the ideal rig: per tuning scene the
frame SAD /1000 of each, their ratio, the automatic trimap's unknown share and wrong known pixels; then the
mean, median, worst and geometric mean of the ratio.  Run at a commit and with a patch of docs/experiments
applied to compare them (session 28: `per_sensor_pixel_weights.patch`, `registration_noise_gain.patch`,
whose prototype skips its gains with DM_NOGAIN=1 in the environment).

    .venv/bin/python benchmarks/adhoc/align_ratio.py 0,1,2,3,4,5,6,7,8,9
    .venv/bin/python benchmarks/adhoc/align_ratio.py 0,1,2,3,4,5,6,7,8,9 blind

With ``blind`` the misregistered rig is pulled with no lens information (bench_calibrate's
``aligned_blind_ratio``, issue 15's 1.3x bar) and its estimated radii are printed beside the true ones.

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import misregistered_scenes  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402


def main(argv):
    ratios = []
    blind = len(argv) > 1 and argv[1] == "blind"
    for spec, scene, sensors, camera, faulty in misregistered_scenes(argv[0]):
        ideal = metrics.sad(pipeline.pull(*sensors, camera=camera.to_dict()).alpha, scene.alpha)
        given = None if blind else camera.to_dict()
        result = pipeline.pull(*faulty, camera=given, options=pipeline.PullOptions(align=True))
        sad = metrics.sad(result.alpha, scene.alpha)
        if blind:
            found = result.calibration or {}
            rf, rb = camera.radii()
            print(f"{'':30s} radii true {rf:.2f} / {rb:.2f} / {camera.pinhole_background_radius():.2f}, "
                  f"found {found.get('rf_px', float('nan')):.2f} / {found.get('rb_px', float('nan')):.2f} / "
                  f"{found.get('pinhole_bg_radius_px', float('nan')):.2f}", flush=True)
        errors = metrics.trimap_errors(result.trimap, scene.alpha)
        ratios.append(sad / ideal)
        print(f"{spec.label:30s} ideal {ideal:6.3f} | --align {sad:6.3f} ({sad / ideal:5.2f}; unknown "
              f"{errors['unknown_share']:.2f}, wrong {100 * errors['known_wrong']:.2f} %)", flush=True)
    r = np.array(ratios)
    print(f"ratio mean {r.mean():.2f} median {np.median(r):.2f} worst {r.max():.2f} "
          f"geometric mean {np.exp(np.log(r).mean()):.3f}")


if __name__ == "__main__":
    main(sys.argv[1:])
