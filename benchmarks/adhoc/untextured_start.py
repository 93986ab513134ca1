"""Tuning scenes only (issue 19 §4): which alpha start over texture-less
background (`solver.solve(untextured_alpha=...)`) serves `pull` best.  Variants:
``colour`` (the trimap's colour model's P(foreground), the default), ``cf``
(pymatting closed form on the sRGB pinhole image given the automatic trimap),
``cfcolour`` (their mean).  Per scene: shipped and raw frame SAD over closed form
given the user trimap, and the closed-form-on-auto-trimap alpha's own ratio.

    .venv/bin/python benchmarks/adhoc/untextured_start.py t0,t1,...|smooth colour cf
"""
from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import peers  # noqa: E402
import pull_options_tuning as tuning  # noqa: E402
from defocusmatte import metrics, pipeline, trimap as trimap_module  # noqa: E402

_colour = trimap_module.colour_foreground_probability


def closed_form(pinhole, tri):
    alpha, _ = peers.PEERS["closed_form"](pinhole, tri)
    return np.clip(alpha, 0, 1).astype(np.float32)


def start_for(variant):
    def start(pinhole, tri):
        if variant == "colour":
            return _colour(pinhole, tri)
        cf = closed_form(pinhole, tri)
        if variant == "cf":
            return cf
        colour = _colour(pinhole, tri)
        return cf if colour is None else 0.5 * (cf + colour)
    return start


def main(argv):
    names = tuning.scene_names(argv[0])
    variants = argv[1:] or ["colour", "cf"]
    ratios = {v: [] for v in variants}
    for name in names:
        label, sensors, camera, gt, user = tuning.load(name)
        peer = metrics.sad(np.clip(closed_form(sensors[0], user), 0, 1), gt)
        line = f"{name:4s} {label:30s} cf(user) {peer:6.3f}"
        for v in variants:
            pipeline.trimap_module.colour_foreground_probability = start_for(v)
            try:
                result = pipeline.pull(*sensors, camera=camera)
            finally:
                pipeline.trimap_module.colour_foreground_probability = _colour
            shipped, raw = metrics.sad(result.alpha, gt) / peer, metrics.sad(result.raw_alpha, gt) / peer
            ratios[v].append(shipped)
            line += f" | {v}: shipped {shipped:6.2f} raw {raw:6.2f}"
            if v == variants[-1]:
                line += f" | cf(auto) {metrics.sad(closed_form(sensors[0], result.trimap), gt) / peer:6.2f}"
        print(line, flush=True)
    for v, r in ratios.items():
        r = np.array(r)
        print(f"{v}: mean {r.mean():.2f} median {np.median(r):.2f} worst {r.max():.2f} "
              f"wins {int(np.sum(r < 1))} of {len(r)}")


if __name__ == "__main__":
    main(sys.argv[1:])
