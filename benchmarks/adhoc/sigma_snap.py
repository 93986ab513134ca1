"""Tuning scenes only (issue 19 §4, session 16): does alpha_sigma tell the post step which alphas are
0 or 1 within the noise?  On post_levels_tuning.py's cache of raw solves (automatic and user trimap,
with the solve's own alpha_sigma), each variant snaps alpha to 0 where alpha < k sigma and to 1 where
1 - alpha < k sigma over the unknown region, then runs the default post step (or none, or the post step
without its clip levels).  Frame SAD over closed form given the user trimap: mean / geometric mean /
worst / wins, both trimaps.

    .venv/bin/python benchmarks/adhoc/sigma_snap.py CACHE t0,...,t9,x9,x19,x15,x26,x6,x16,x45,x18,noise

Never run on the validation split.
"""
from __future__ import annotations

import dataclasses
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import post_levels_tuning  # noqa: E402
from defocusmatte import metrics, post  # noqa: E402

# name -> (k, post options overrides or None for no post step)
VARIANTS = {
    "default post": (0.0, {}),
    "k 1 + post": (1.0, {}),
    "k 2 + post": (2.0, {}),
    "k 3 + post": (3.0, {}),
    "k 2 + post, no clip": (2.0, {"clip": False}),
    "k 3 + post, no clip": (3.0, {"clip": False}),
}


def snapped(alpha, sigma, trimap, k):
    if k <= 0:
        return alpha
    unknown = trimap == 128
    out = alpha.copy()
    out[unknown & (alpha < k * sigma)] = 0.0
    out[unknown & (1.0 - alpha < k * sigma)] = 1.0
    return out


def main(argv):
    cache, names = argv[0], argv[1].split(",")
    ratios = {(v, t): [] for v in VARIANTS for t in ("auto", "user")}
    for name in names:
        a = post_levels_tuning.scene_arrays(name, cache)
        ref = metrics.sad(a["peer"], a["gt"])
        line = f"{name:5s} {str(a['label']):30s}"
        for t in ("auto", "user"):
            for v, (k, overrides) in VARIANTS.items():
                alpha = snapped(a[t], a[f"{t}_sigma"], a[f"{t}_trimap"], k)
                if overrides is not None:
                    opts = dataclasses.replace(post.PostOptions(), **overrides)
                    alpha = post.post_process(alpha, a[f"{t}_trimap"], opts, radius=float(a["radius"]))
                ratios[(v, t)].append(metrics.sad(alpha, a["gt"]) / ref)
            line += " | " + " ".join(f"{ratios[(v, t)][-1]:5.2f}" for v in VARIANTS)
        print(line, flush=True)
    print("variant              auto: mean geo worst wins | user: mean geo worst wins")
    for v in VARIANTS:
        cells = []
        for t in ("auto", "user"):
            r = np.array(ratios[(v, t)])
            cells.append(f"{r.mean():5.2f} {np.exp(np.log(r).mean()):5.2f} {r.max():6.2f} {int(np.sum(r < 1)):2d}/{len(r)}")
        print(f"{v:20s} " + " | ".join(cells))


if __name__ == "__main__":
    main(sys.argv[1:])
