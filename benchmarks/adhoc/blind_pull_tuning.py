"""Tuning scenes only (issue 15): `pull` with no lens information against `pull` given the scene's
CAMERA.json, on the ideal rig of untextured_regions.py's tuning scenes (its names: ``t0``..``t9``, the
extended ``x``, ``g`` and ``f`` scenes, ``all``, ``all+fine``): per scene the true and the estimated pinhole
background blur (`calibrate.estimate_radii`, where it came from when it was not fitted), the frame SAD /1000
of both pulls and their ratio; then the ratios' mean, worst and geometric mean.  Run at a commit and with a
change to compare them; a third argument ``plain`` turns the pinhole blur's noise correction off
(`calibrate.NOISE_CORRECTED_PINHOLE`, session 29).

    .venv/bin/python benchmarks/adhoc/blind_pull_tuning.py CACHE x6,x8,x26,x28,x36,f3,f4,x57,t7 plain
    .venv/bin/python benchmarks/adhoc/blind_pull_tuning.py CACHE x6,x8,x26,x28,x36,f3,f4,x57,t7

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions  # noqa: E402
from defocusmatte import calibrate, metrics, pipeline  # noqa: E402


def main(argv):
    cache, names = argv[0], untextured_regions.scene_names(argv[1])
    if len(argv) > 2 and argv[2] == "plain":
        calibrate.NOISE_CORRECTED_PINHOLE = False
    ratios = []
    for name in names:
        label, sensors, camera, gt, _ = untextured_regions.load(name, cache)
        given = metrics.sad(pipeline.pull(*sensors, camera=camera).alpha, gt)
        result = pipeline.pull(*sensors)
        blind = metrics.sad(result.alpha, gt)
        ratios.append(blind / given)
        fit = result.calibration["fit"]["pinhole_bg_radius_px"]
        source = "" if fit["source"] == "fit" else f" ({fit['source'][:24]})"
        print(f"{name:4s} {label:30s} pinhole blur {pipeline.pinhole_background_radius(camera):.2f} est "
              f"{result.calibration['pinhole_bg_radius_px']:.2f}{source} | SAD camera {given:6.3f} no lens info "
              f"{blind:6.3f} ({blind / given:5.2f})", flush=True)
    r = np.array(ratios)
    print(f"ratio mean {r.mean():.3f} worst {r.max():.2f} geometric mean {np.exp(np.log(r).mean()):.3f}")


if __name__ == "__main__":
    main(sys.argv[1:])
