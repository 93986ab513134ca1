"""Tuning scenes only (issue 15): why `pull --align` on `bench_calibrate.rig_faults`'s misregistered rig
loses to the ideal rig.  `pull` given the TRUE registration (synth.sensor_registration in CAMERA.json) of the
scene's sensors degraded by: the faults' gains and cross-talk only; the full faults (shift, rotation, scale:
synth.degrade's bilinear warp); the full faults with a Lanczos warp in synth.degrade instead.  Frame SAD /1000, and its part in the border
the registration moves in (left unknown by `pull`); first the ideal rig (the same noise, no faults).

    .venv/bin/python benchmarks/adhoc/align_border.py 1
"""
import dataclasses
import importlib
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import bench_calibrate  # noqa: E402
import common  # noqa: E402
import validation_split  # noqa: E402
from defocusmatte import calibrate, metrics, pipeline, synth  # noqa: E402

degrade_module = importlib.import_module("defocusmatte.synth.degrade")
_warp_affine = cv2.warpAffine


def _lanczos(image, matrix, size, flags=None, borderMode=None):
    return _warp_affine(image, matrix, size, flags=cv2.INTER_LANCZOS4, borderMode=borderMode)


def tuning_scene(k):
    """(spec, scene, camera, the ideal rig's noise-free ray-traced images) of tuning scene k."""
    spec = validation_split.scene_specs("tuning")[k]
    scene, _ = validation_split.build_scene(spec)
    camera = spec.camera()
    return spec, scene, camera, common.render_thin_lens(scene, camera, seed=spec.seed)


def main(argv):
    for k in (int(a) for a in argv[0].split(",")):
        spec, scene, camera, ideal = tuning_scene(k)
        faults = bench_calibrate.rig_faults(spec)
        noisy_ideal = [np.ascontiguousarray(s, np.float32)
                       for s in synth.degrade(tuple(ideal), spec.degrade_options(), seed=spec.seed)]
        result = pipeline.pull(*noisy_ideal, camera=camera.to_dict())
        print(f"{spec.label:30s} {'ideal rig':28s} SAD {metrics.sad(result.alpha, scene.alpha):.3f}", flush=True)
        variants = (("gains and cross-talk only", {n: faults[n] for n in ("random_gain", "random_colour")}, False),
                    ("full faults, bilinear warp", faults, False), ("full faults, Lanczos warp", faults, True))
        for name, fault, lanczos in variants:
            options = dataclasses.replace(spec.degrade_options(), **fault)
            degrade_module.cv2.warpAffine = _lanczos if lanczos else _warp_affine
            try:
                sensors = synth.degrade(tuple(ideal), options, seed=spec.seed)
            finally:
                degrade_module.cv2.warpAffine = _warp_affine
            truth = synth.sensor_registration(options, scene.alpha.shape, seed=spec.seed)
            sensors = [np.ascontiguousarray(s, np.float32) for s in sensors]
            result = pipeline.pull(*sensors, camera={**camera.to_dict(), **truth})
            *_, valid = calibrate.apply_camera(*sensors, truth)
            error = np.abs(result.alpha - scene.alpha)
            print(f"{spec.label:30s} {name:28s} SAD {metrics.sad(result.alpha, scene.alpha):.3f} "
                  f"(in the warped-in border, {100 * (1 - valid.mean()):.0f} % of the frame: "
                  f"{error[~valid].sum() / 1000:.3f})", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
