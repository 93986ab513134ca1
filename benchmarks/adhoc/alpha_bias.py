"""Tuning scenes only (issue 19 §4): how `pull`'s raw alpha errs given the benchmark's user trimap, against
pymatting's closed form given the same trimap.  Per scene (untextured_regions.py's names; renders cached in
CACHE) and per option set (JSON as pull_options_tuning.py: ``{"solve": {...}, "pull": {...}}``): frame SAD
(/1000) and, over the unknown region, the signed sums (/1000) of alpha - alpha_gt where it is too high (+) and
too low (-), for the solve and for closed form.

    .venv/bin/python benchmarks/adhoc/alpha_bias.py CACHE x16,g1,x17 '{}' '{"solve":{"matting_laplacian":1}}'

Never run on the validation split.
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import peers  # noqa: E402
import untextured_regions  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402


def split(alpha, gt, unknown):
    d = (alpha.astype(np.float64) - gt)[unknown]
    return f"SAD {metrics.sad(alpha, gt):.3f} (+{d[d > 0].sum() / 1000:.3f} / {d[d < 0].sum() / 1000:.3f})"


def main(argv):
    cache, names = argv[0], untextured_regions.scene_names(argv[1])
    option_sets = [json.loads(a) for a in argv[2:]] or [{}]
    os.makedirs(cache, exist_ok=True)
    for name in names:
        label, sensors, camera, gt, user = untextured_regions.load(name, cache)
        unknown = user == 128
        closed_form, _ = peers.PEERS["closed_form"](sensors[0], user)
        line = f"{name:4s} {label:30s} closed form {split(closed_form, gt, unknown)}"
        for k, option_set in enumerate(option_sets):
            opts = pipeline.PullOptions(solve=option_set.get("solve") or None, **option_set.get("pull", {}))
            result = pipeline.pull(*sensors, camera=camera, trimap=user, options=opts)
            line += f" | set {k}: raw {split(result.raw_alpha, gt, unknown)}"
        print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
