"""Tuning scenes only (issue 15): does `pull` on a registered rig lose to the ideal rig through the signal the
registration resamples, or through the noise it resamples?  Per tuning scene, the frame SAD /1000 inside the
pixels every warp fills (the border the registration moves in excluded), and the automatic trimap's errors:

- ideal: the ideal rig (the scene's noise, no faults);
- true registration: `bench_calibrate.rig_faults`'s rig (faults, then the sensors' noise, as synth.degrade
  does), `pull` given the TRUE registration in CAMERA.json (it warps and colour-maps the sensors);
- corrected, then noise: the same faults on the noise-free images, corrected by the same true registration
  (calibrate.apply_camera), and only then the scene's noise: the corrected images carry the ideal rig's noise
  statistics, so any loss left is the resampled signal's;
- true registration, ideal trimap: the faulty rig given the TRUE registration and the ideal rig's automatic
  trimap (unknown also outside the warp's valid pixels): what the solve alone loses.

    .venv/bin/python benchmarks/adhoc/align_noise_order.py 1,0

Never run on the validation split.
"""
import dataclasses
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import align_border  # noqa: E402
import bench_calibrate  # noqa: E402
from defocusmatte import calibrate, metrics, pipeline, synth  # noqa: E402
from defocusmatte import trimap as trimap_module  # noqa: E402


def _as_float32(images):
    return tuple(np.ascontiguousarray(s, np.float32) for s in images)


def main(argv):
    for k in (int(a) for a in argv[0].split(",")):
        spec, scene, camera, clean = align_border.tuning_scene(k)
        noise = spec.degrade_options()
        faults = dataclasses.replace(noise, **bench_calibrate.rig_faults(spec))
        truth = synth.sensor_registration(faults, scene.alpha.shape, seed=spec.seed)
        faulty = _as_float32(synth.degrade(tuple(clean), faults, seed=spec.seed))
        *_, valid = calibrate.apply_camera(*faulty, truth)

        def report(label, result):
            err = np.abs(result.alpha - scene.alpha)[valid].sum() / 1000
            errors = metrics.trimap_errors(result.trimap, scene.alpha)
            print(f"{spec.label:30s} {label:34s} SAD {err:7.3f} trimap known wrong {100 * errors['known_wrong']:5.2f} % "
                  f"(fg {100 * errors['fg_wrong']:5.1f} %, bg {100 * errors['bg_wrong']:5.1f} %), unknown "
                  f"{errors['unknown_share']:.2f}", flush=True)

        ideal_sensors = _as_float32(synth.degrade(tuple(clean), noise, seed=spec.seed))
        ideal = pipeline.pull(*ideal_sensors, camera=camera.to_dict())
        report("ideal", ideal)
        report("true registration", pipeline.pull(*faulty, camera={**camera.to_dict(), **truth}))
        noiseless = dataclasses.replace(faults, shot_noise=0.0, read_noise=0.0)
        *corrected, _ = calibrate.apply_camera(*synth.degrade(tuple(clean), noiseless, seed=spec.seed), truth)
        renoised = _as_float32(synth.degrade(tuple(corrected), noise, seed=spec.seed))
        report("corrected, then noise", pipeline.pull(*renoised, camera=camera.to_dict()))
        given = np.where(valid, ideal.trimap, trimap_module.UNKNOWN).astype(np.uint8)
        report("true registration, ideal trimap",
               pipeline.pull(*faulty, camera={**camera.to_dict(), **truth}, trimap=given))


if __name__ == "__main__":
    main(sys.argv[1:])
