"""Tuning scenes only (issue 15): `pull --align` on `bench_calibrate.rig_faults`'s misregistered rig with the
trimap comparing each registered sensor with the pinhole sent through the same resampling round trip
(`calibrate.pinhole_as_registered`) and allowing ``registration_px`` of misalignment at edges, against the
trimap as it was (the pinhole itself, no allowance: `pinholes` None).  Per tuning scene, as
bench_calibrate.py renders it (faults before the sensors' noise, the true camera's radii, the registration
`pull --align` finds): frame SAD /1000 of the ideal rig and of each variant, their ratios to it, and the
automatic trimap's unknown share and wrong known pixels; then the mean, median and worst ratio per variant.

    .venv/bin/python benchmarks/adhoc/align_pinhole_round_trip.py 0,1,2,3,4,5,6,7,8,9 0,0.1,0.2,0.3
    .venv/bin/python benchmarks/adhoc/align_pinhole_round_trip.py 0,1,2,3,4,5,6,7,8,9 0.4,0.5,p0.3

An allowance written ``pX`` keeps the pinhole itself (no round trip) and allows X px; one ending in ``-fine``
turns the trimap's `fine_background` stage off as well (``0.2-fine``).  Scenes: indices of the tuning
split, or ``fN`` (untextured_regions.py's fine-weave scenes).  (Session 25's ``+reg`` variants, the stage on
for registered sensors while the product had it off there, are now the plain ones.)

Never run on the validation split.
"""
import dataclasses
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import misregistered_tuning_scene  # noqa: E402
from defocusmatte import calibrate, metrics, pipeline  # noqa: E402
from defocusmatte.trimap import defocus  # noqa: E402


def main(argv):
    scenes = [a if a[0] == "f" else int(a) for a in argv[0].split(",")]
    allowances = argv[1].split(",")
    variants = [("as it was", None)] + [(f"round trip, {a} px" if a[0] != "p" else f"pinhole, {a[1:]} px", a)
                                        for a in allowances]
    ratios = {name: [] for name, _ in variants}
    original = defocus.trimap_from_defocus
    round_trip = calibrate.pinhole_as_registered
    for k in scenes:
        spec, scene, sensors, camera, faulty = misregistered_tuning_scene(k)
        given = metrics.sad(pipeline.pull(*sensors, camera=camera.to_dict()).alpha, scene.alpha)
        registration = None
        line = f"{spec.label:30s} ideal {given:6.3f}"
        for name, allowance in variants:
            if allowance is None:
                defocus_call = lambda *a, pinholes=None, **kw: original(*a, **kw)  # noqa: E731
            else:
                defocus_call = original
            pipeline.trimap_module.trimap_from_defocus = defocus_call
            if allowance is not None and allowance[0] == "p":
                calibrate.pinhole_as_registered = lambda pinhole, to_pinhole: pinhole
            opts = pipeline.PullOptions(align=registration is None)
            if allowance is not None:
                px = float(allowance.lstrip("p").removesuffix("-fine"))
                opts.trimap = dataclasses.replace(opts.trimap, registration_px=px,
                                                  fine_background=not allowance.endswith("-fine"))
            try:
                camera_given = camera.to_dict() if registration is None else {**camera.to_dict(), **registration}
                result = pipeline.pull(*faulty, camera=camera_given, options=opts)
            finally:
                pipeline.trimap_module.trimap_from_defocus = original
                calibrate.pinhole_as_registered = round_trip
            registration = registration or result.registration  # the same registration for every variant
            errors = metrics.trimap_errors(result.trimap, scene.alpha)
            sad = metrics.sad(result.alpha, scene.alpha)
            ratios[name].append(sad / given)
            line += (f" | {name}: {sad:6.3f} ({sad / given:5.2f}; unknown {errors['unknown_share']:.2f}, "
                     f"wrong {100 * errors['known_wrong']:.2f} %)")
        print(line, flush=True)
    for name, r in ratios.items():
        r = np.array(r)
        print(f"{name:22s} ratio mean {r.mean():.2f} median {np.median(r):.2f} worst {r.max():.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
