"""Tuning scenes only (issue 15): the automatic trimap of `bench_calibrate.rig_faults`'s misregistered rig
(registered as `pull --align` registers it, the camera given) and of the ideal rig, per TrimapOptions
override set (JSON): wrong background labels (alpha_gt > 0.05), wrong foreground labels (< 0.95) and the
unknown share.  Scenes as align_ratio.py takes them (tuning indices, or untextured_regions.py names).

    .venv/bin/python benchmarks/adhoc/align_trimap_overrides.py x47 '{}' '{"segment": false}' \\
        '{"registration_px": 0.3}' '{"registration_px": 0.1}'

Never run on the validation split.
"""
import dataclasses
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import misregistered_scenes  # noqa: E402
from defocusmatte import pipeline  # noqa: E402


def main(argv):
    for spec, scene, sensors, camera, faulty in misregistered_scenes(argv[0]):
        images, registration, valid = pipeline.registered_images(tuple(faulty), None, None, camera.to_dict(), True)
        rf, rb, given = pipeline.resolve_radii(None, None, camera.to_dict())
        base = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, given))
        truth = scene.alpha
        for overrides in (json.loads(a) for a in argv[1:]):
            options = dataclasses.replace(base, **overrides)
            rigs = (("registered", pipeline.automatic_trimap(images, rf, rb, options, valid, registration)),
                    ("ideal", pipeline.automatic_trimap(tuple(sensors), rf, rb, options,
                                                        np.ones(truth.shape, bool), None)))
            for rig, tri in rigs:
                print(f"{spec.label:30s} {json.dumps(overrides):28s} {rig:10s} wrong background "
                      f"{int(np.sum((tri == 0) & (truth > 0.05))):5d}, wrong foreground "
                      f"{int(np.sum((tri == 255) & (truth < 0.95))):5d}, unknown {np.mean(tri == 128):.3f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
