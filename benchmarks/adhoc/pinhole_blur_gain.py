"""The pinhole's own background blur that `pull` measures on each tuning scene (issue 15 / 19 §4; session
33): `calibrate.pinhole_blur` against the value `pull` would otherwise take (the camera's Eq. 2 with its
pinhole f-number, none below half a pixel), the fit, its gain (error removed over the background windows in
units of their noise variance) and whether `pull` takes it (`PinholeBlur.decisive`).

    .venv/bin/python benchmarks/adhoc/pinhole_blur_gain.py CACHE all+fine+weave

Scene names and groups as in untextured_regions.py (its cache).  Never run on the validation split.
"""
from __future__ import annotations

import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions  # noqa: E402
from defocusmatte import calibrate, pipeline  # noqa: E402


def main(argv):
    cache, which = argv[0], argv[1]
    names = which.split(",") if "," in which else untextured_regions.scene_names(which)
    for name in names:
        label, sensors, camera, _, _ = untextured_regions.load(name, cache)
        _, rb = pipeline.radii_from_camera(camera)
        given = pipeline.pinhole_background_radius(camera)
        started = time.perf_counter()
        found = calibrate.pinhole_blur(*sensors, rb, given)
        seconds = time.perf_counter() - started
        fit = "none" if found.fit is None else f"{found.fit.value:5.3f} (support {found.fit.support:.3f})"
        print(f"{name:5s} {label:30s} r_B {rb:5.2f} | given {given:5.3f} | fit {fit:22s} | gain {found.gain:7.2f} | "
              f"{'taken' if found.decisive else 'kept given'} | {seconds:.2f} s", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
