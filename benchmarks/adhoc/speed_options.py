"""Tuning split only (issue 16): solver options that cut the CG work, SAD against seconds.  Per scene
(pull_options_tuning.py's names) and option set (JSON overrides of pull's solver options): `pull`'s shipped
frame SAD over closed form (user trimap) and its seconds, CG iterations; then per set the mean ratio and the
median time over the first set's.

    .venv/bin/python benchmarks/adhoc/speed_options.py t0,t1,t2,t3,t4,t5,t6,t7,t8,t9 '{}' '{"adaptive_cg":true}'

Never run on the validation split.
"""
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import peers  # noqa: E402
import pull_options_tuning as tuning  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402


def main(argv):
    names = [n for part in argv[0].split(",") for n in tuning.scene_names(part)]
    sets = [json.loads(a) for a in argv[1:]] or [{}]
    ratios = [[] for _ in sets]
    seconds = [[] for _ in sets]
    for name in names:
        label, sensors, camera, gt, user = tuning.load(name)
        peer, _ = peers.PEERS["closed_form"](sensors[0], user)
        reference = metrics.sad(peer, gt)
        line = f"{name:4s} {label:30s}"
        for k, overrides in enumerate(sets):
            start = time.perf_counter()
            result = pipeline.pull(*sensors, camera=camera, options=pipeline.PullOptions(solve=overrides or None))
            seconds[k].append(time.perf_counter() - start)
            ratios[k].append(metrics.sad(result.alpha, gt) / reference)
            line += f" | set {k}: {ratios[k][-1]:5.2f} {seconds[k][-1]:5.1f} s cg {result.solve.cg_iterations} steps {result.solve.iterations}"
        print(line, flush=True)
    for k, overrides in enumerate(sets):
        speed = np.median(np.array(seconds[k]) / np.array(seconds[0]))
        print(f"set {k} {json.dumps(overrides)}: mean ratio {np.mean(ratios[k]):.3f}, worst {np.max(ratios[k]):.2f}, "
              f"median time over set 0 {speed:.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
