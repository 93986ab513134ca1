"""Tuning scenes only (issue 19 §4): where `pull`'s shipped error lies, per scene (``--user``: given the benchmark's user trimap).

For each scene (untextured_regions.py's names; renders cached in CACHE), `pull` with the automatic trimap and
the product defaults; prints the trimap's wrong known share and unknown share, the raw and shipped frame SAD
(/1000), and the shipped error split by where it falls: the trimap's known pixels, and within its unknown
region the truly clear (alpha_gt = 0), truly opaque (alpha_gt >= 0.999) and mixed pixels.

    .venv/bin/python benchmarks/adhoc/error_breakdown.py CACHE x19,x9
    .venv/bin/python benchmarks/adhoc/error_breakdown.py --user CACHE x19,x9   # the benchmark's user trimap

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402


def main(argv):
    user_trimap = argv[0] == "--user"
    if user_trimap:
        argv = argv[1:]
    cache, names = argv[0], untextured_regions.scene_names(argv[1])
    os.makedirs(cache, exist_ok=True)
    for name in names:
        label, sensors, camera, gt, user = untextured_regions.load(name, cache)
        result = pipeline.pull(*sensors, camera=camera, trimap=user if user_trimap else None)
        errors = metrics.trimap_errors(result.trimap, gt)
        unknown = result.trimap == 128
        error = np.abs(result.alpha - gt)
        parts = {"known": error[~unknown].sum(), "unknown clear": error[unknown & (gt == 0)].sum(),
                 "unknown opaque": error[unknown & (gt >= 0.999)].sum(),
                 "unknown mixed": error[unknown & (gt > 0) & (gt < 0.999)].sum()}
        print(f"{name:4s} {label:30s} known wrong {100 * errors['known_wrong']:.2f} % unknown "
              f"{100 * errors['unknown_share']:.1f} % | SAD raw {metrics.sad(result.raw_alpha, gt):.3f} shipped "
              f"{metrics.sad(result.alpha, gt):.3f} | " + " ".join(f"{k} {v / 1000:.3f}" for k, v in parts.items()),
              flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
