"""Tuning split only (issue 19 §4, session 16): what limits `pull` on the tuning noise-on-noise scene?
The scene (validation_split.noise_scene_spec("tuning")) given the true band trimap, rendered four ways:
ray-traced with the split's noise (the benchmark's case), ray-traced noise-free, and by the filter model
itself (`simulate_sensors`, the solver's own model, exact radii, no pinhole blur) with and without that
noise.  Per solver option set (JSON): closed form's SAD (/1000) and ours, raw; the factor closed form /
ours raw and shipped (> 1: ours better); the raw SAD split by the truth over the band (alpha 0, 1, mixed).

    WHICH=traced+noise,traced,filter+noise,filter .venv/bin/python benchmarks/adhoc/noise_scene_floor.py \\
        '{}' '{"matting_laplacian":0,"discrimination":0.001}'

DIST=1 adds the raw error by distance (px) from the true matte's mixed pixels.  Never run on the
validation split.
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import common  # noqa: E402
import peers  # noqa: E402
import validation_split  # noqa: E402
from defocusmatte import metrics, model, pipeline, synth  # noqa: E402


def main(argv):
    spec = validation_split.noise_scene_spec("tuning")
    scene, _ = validation_split.build_scene(spec, validation_split.SIZE)
    camera = spec.camera()
    rf, rb = camera.radii()
    gt = scene.alpha
    band = common.true_trimap(gt, 4)
    traced = common.render_thin_lens(scene, camera, seed=spec.seed)
    filtered = model.simulate_sensors(*(np.asarray(a, np.float32) for a in (scene.alpha, scene.foreground,
                                                                            scene.background)), rf, rb)

    def noisy(sensors):
        return synth.degrade(tuple(sensors), spec.degrade_options(), seed=spec.seed)

    data = {"traced+noise": lambda: noisy(traced), "traced": lambda: traced,
            "filter+noise": lambda: noisy(filtered), "filter": lambda: filtered}
    option_sets = [json.loads(a) for a in argv] or [{}]
    for name in os.environ.get("WHICH", ",".join(data)).split(","):
        sensors = tuple(np.ascontiguousarray(s, np.float32) for s in data[name]())
        peer, _ = peers.PEERS["closed_form"](sensors[0], band)
        reference = metrics.sad(peer, gt)
        cam = camera.to_dict() if name.startswith("traced") else {"rf_px": rf, "rb_px": rb,
                                                                   "pinhole_bg_radius_px": 0.0}
        for option_set in option_sets:
            result = pipeline.pull(*sensors, camera=cam, trimap=band,
                                   options=pipeline.PullOptions(solve=option_set or None))
            alpha, unknown = result.raw_alpha, band == 128
            error = np.abs(alpha - gt)
            parts = " ".join(f"{k} {error[unknown & m].sum() / 1000:.3f}" for k, m in
                             (("bg", gt == 0), ("fg", gt == 1), ("mixed", (gt > 0) & (gt < 1))))
            ours = metrics.sad(alpha, gt)
            print(f"{name:13s} {json.dumps(option_set):40s} closed form {reference:.3f} ours {ours:.3f} "
                  f"factor raw {reference / ours:.2f} shipped {reference / metrics.sad(result.alpha, gt):.2f} "
                  f"| {parts}", flush=True)
            if os.environ.get("DIST"):
                import cv2

                mixed = ((gt > 0.02) & (gt < 0.98)).astype(np.uint8)
                distance = cv2.distanceTransform(1 - mixed, cv2.DIST_L2, 5)
                for lo, hi in ((0, 1), (1, 2), (2, 3), (3, 5), (5, 8)):
                    m = unknown & (distance >= lo) & (distance < hi)
                    print(f"    distance [{lo}, {hi}) px: {m.sum():5d} px, |error| {error[m].sum() / 1000:.3f}")


if __name__ == "__main__":
    main(sys.argv[1:])
