"""Tuning scenes only (issue 19 §4): does a stronger smoothness prior on F (the regularisation's
foreground_coherence) stop the raw solve's positive alpha over the unknown background at high noise?
Per scene (post_levels_tuning.py's names, ``noise`` for the tuning noise-on-noise scene) and per solver
option set (JSON, as pull_options_tuning.py takes them): `pull`'s raw and shipped frame SAD over closed form
(the user trimap; the true band for ``noise``) and the mean alpha - alpha_gt over the unknown pixels whose
truth is background.

    .venv/bin/python benchmarks/adhoc/foreground_coherence_noise.py noise,t0,t4 '{}' \\
        '{"regularization":{"foreground_coherence":0.01}}' '{"regularization":{"foreground_coherence":0.1}}'

Never run on the validation split.
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import peers  # noqa: E402
import post_levels_tuning  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402


def main(argv):
    names = argv[0].split(",")
    option_sets = [json.loads(a) for a in argv[1:]] or [{}]
    for name in names:
        label, sensors, camera, gt, user = post_levels_tuning.load(name)
        peer, _ = peers.PEERS["closed_form"](sensors[0], user)
        reference = metrics.sad(peer, gt)
        line = f"{name:5s} {label:28s}"
        for option_set in option_sets:
            result = pipeline.pull(*sensors, camera=camera, options=pipeline.PullOptions(solve=option_set or None))
            background = (result.trimap == 128) & (gt == 0)
            bias = float((result.raw_alpha - gt)[background].mean()) if background.any() else float("nan")
            line += (f" | raw {metrics.sad(result.raw_alpha, gt) / reference:5.2f} shipped "
                     f"{metrics.sad(result.alpha, gt) / reference:5.2f} bg-bias {bias:.3f}")
        print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
