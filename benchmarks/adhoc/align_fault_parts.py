"""Tuning scenes only (issue 15, session 17): which part of `bench_calibrate.rig_faults` breaks `pull` on a
registered rig.  Per scene, `pull` given the TRUE registration (synth.sensor_registration in CAMERA.json) of
the scene's sensors degraded by: the faults' geometry only (shift, rotation, scale); the full faults; the
full faults with the background-focused sensor unmoved; with the foreground-focused one unmoved.  Frame SAD
/1000 and the automatic trimap's errors (`metrics.trimap_errors`).

    .venv/bin/python benchmarks/adhoc/align_fault_parts.py 9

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
from defocusmatte import metrics, pipeline, synth  # noqa: E402


def variants(full):
    unmoved = lambda k: dict(full, shift_px=[v if i != k else (0.0, 0.0) for i, v in enumerate(full["shift_px"])],  # noqa: E731
                             rotation_deg=[v if i != k else 0.0 for i, v in enumerate(full["rotation_deg"])],
                             scale=[v if i != k else 1.0 for i, v in enumerate(full["scale"])])
    return (("geometry only", {k: full[k] for k in ("shift_px", "rotation_deg", "scale")}), ("full", full),
            ("full, background sensor unmoved", unmoved(2)), ("full, foreground sensor unmoved", unmoved(1)))


def main(argv):
    for k in (int(a) for a in argv[0].split(",")):
        spec, scene, camera, ideal = align_border.tuning_scene(k)
        for label, fault in variants(bench_calibrate.rig_faults(spec)):
            options = dataclasses.replace(spec.degrade_options(), **fault)
            sensors = tuple(np.ascontiguousarray(s, np.float32) for s in synth.degrade(tuple(ideal), options, seed=spec.seed))
            truth = synth.sensor_registration(options, scene.alpha.shape, seed=spec.seed)
            result = pipeline.pull(*sensors, camera={**camera.to_dict(), **truth})
            errors = metrics.trimap_errors(result.trimap, scene.alpha)
            print(f"{spec.label:30s} {label:34s} SAD {metrics.sad(result.alpha, scene.alpha):7.3f} trimap known wrong "
                  f"{100 * errors['known_wrong']:5.2f} % (bg {100 * errors['bg_wrong']:5.1f} %), unknown "
                  f"{errors['unknown_share']:.2f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
