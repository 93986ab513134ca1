"""Tuning scenes only (issue 15): how much of `pull --align`'s loss to the ideal rig on one scene is its noise
draw.  Per tuning scene (indices of ``validation_split.scene_specs("tuning")``), align_ratio.py's rig
(`align_pixel_weights.misregistered_tuning_scene`: `bench_calibrate.rig_faults` applied to the ray-traced
images by `synth.degrade`) with its gains, cross-talk and sensor noise drawn from DRAWS seeds (spec.seed + k,
k = 0 .. DRAWS - 1; draw 0 is align_ratio.py's; the fault's geometry and the ray-traced images stay the
same), the ideal rig's noise redrawn with the same seed: `pull --align` (camera given) over `pull --camera` on
the ideal rig of the same draw, with the automatic trimap's wrong known pixels (%), per draw; then the median
and the spread.  An optional JSON object of `TrimapOptions` overrides applies to the `--align` pull only.

    .venv/bin/python benchmarks/adhoc/align_noise_draws.py 0,7 3
    .venv/bin/python benchmarks/adhoc/align_noise_draws.py 0 3 '{"translucency_sigma": 0}'

Never run on the validation split.
"""
import dataclasses
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from bench_calibrate import rig_draw as draw  # noqa: E402  (also imported from here by other adhoc scripts)
import common  # noqa: E402
import validation_split  # noqa: E402
from bench_validation import _render  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402


def main(argv):
    draws = int(argv[1]) if len(argv) > 1 else 3
    overrides = json.loads(argv[2]) if len(argv) > 2 else {}
    options = pipeline.PullOptions(align=True)
    options.trimap = dataclasses.replace(options.trimap, **overrides)
    for k in (int(i) for i in argv[0].split(",")):
        spec = validation_split.scene_specs("tuning")[k]
        scene, _ = validation_split.build_scene(spec)
        _, camera = _render(scene, spec)
        ideal = common.render_thin_lens(scene, camera, seed=spec.seed)
        ratios, cells = [], []
        for d in range(draws):
            sensors, faulty = draw(spec, ideal, spec.seed + d)
            reference = metrics.sad(pipeline.pull(*sensors, camera=camera.to_dict()).alpha, scene.alpha)
            aligned = pipeline.pull(*faulty, camera=camera.to_dict(), options=options)
            ratios.append(metrics.sad(aligned.alpha, scene.alpha) / reference)
            wrong = 100 * metrics.trimap_errors(aligned.trimap, scene.alpha)["known_wrong"]
            cells.append(f"{ratios[-1]:5.2f} ({wrong:.2f} %)")
        print(f"{spec.label:30s} " + " ".join(cells)
              + f" | median {np.median(ratios):.2f}, max / min {max(ratios) / min(ratios):.2f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
