"""Tuning scenes only (issue 15's alignment bar): does the background sensor's registration get better when
that sensor is first blurred by the pinhole's own background blur p, the TRUE p of the scene's camera (the
filter model: over background I_P = I_B (x) disk(p))?  `calibrate.register` as it is, and with its
refinement of the background sensor (its fourth ECC run: foreground, background, then each refined) fed
I_B (x) disk(p); RMS px over the frame per sensor, as registration_tuning.py prints it.

    .venv/bin/python benchmarks/adhoc/registration_pinhole_blur.py 4,f0,f3

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_calibrate  # noqa: E402
import untextured_regions  # noqa: E402
import validation_split  # noqa: E402
from defocusmatte import calibrate  # noqa: E402
from defocusmatte.model import disk_filter  # noqa: E402

_affine = calibrate._affine


def _spec(key):
    return untextured_regions.scene_spec(key) if key[0] == "f" else validation_split.scene_specs("tuning")[int(key)]


def main(argv):
    for key in argv[0].split(","):
        spec = _spec(key)
        scene, _ = validation_split.build_scene(spec)
        p = bench_calibrate._render(scene, spec)[1].pinhole_background_radius()
        line = f"{spec.label:30s} p {p:.2f} px"
        for tag in ("as it is", "I_B (x) disk(p)"):
            calls = []

            def affine(reference, moving, start=None):
                calls.append(1)
                if tag != "as it is" and len(calls) == 4:  # the background sensor's refinement
                    moving = disk_filter(np.ascontiguousarray(moving[..., None], np.float32), p)[..., 0]
                return _affine(reference, moving, start)

            calibrate._affine = affine
            try:
                reg = bench_calibrate.measure_scene(spec, pull=False)["registration"]
            finally:
                calibrate._affine = _affine
            line += f" | {tag}: fg {reg['foreground'][0]:.3f} bg {reg['background'][0]:.3f}"
        print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
