"""Tuning scenes only (issue 19 §2): clip levels tied to the matte's own noise
level instead of fixed -- black = max(0.05, c * s) and (unless "black only")
white = min(0.95, 1 - c * s), s the median alpha_sigma over the unknown region
-- scored on post_levels_tuning.py's cache (which also holds the tuning split's
noise-on-noise scene): frame SAD over closed form (user trimap, raw) of the
post-processed alpha, both trimaps, and the noise-on-noise factor (bar >= 3).

    .venv/bin/python benchmarks/adhoc/post_levels_tuning.py noise,t0,t1,t2,t3,t4,t5,t6,t7,t8,t9,smooth CACHE
    .venv/bin/python benchmarks/adhoc/post_levels_sigma.py CACHE

Never run on the validation split.
"""
import glob
import os
import sys

import numpy as np

from defocusmatte import metrics, post


def levels(sigma, trimap, c, white=True):
    unknown = trimap == 128
    s = float(np.median(sigma[unknown])) if unknown.any() else 0.0
    black = min(0.45, max(0.05, c * s))
    top = min(0.95, 1.0 - c * s) if white else 0.95
    return black, min(1.0, max(top, black + 0.05))


def main(cache):
    names = sorted(os.path.basename(p)[:-4] for p in glob.glob(os.path.join(cache, "*.npz")))
    variants = {"fixed 0.05 / 0.95": None}
    for c in (0.5, 1.0, 1.5, 2.0, 2.5, 3.0):
        variants[f"c {c}"] = (c, True)
        variants[f"c {c} black only"] = (c, False)
    ratios = {(v, k): [] for v in variants for k in ("auto", "user")}
    noise = {}
    for name in names:
        a = dict(np.load(os.path.join(cache, f"{name}.npz")))
        ref = metrics.sad(a["peer"], a["gt"])
        for k in ("auto", "user"):
            for v, spec in variants.items():
                black, white = (0.05, 0.95) if spec is None else levels(a[f"{k}_sigma"], a[f"{k}_trimap"], *spec)
                alpha = post.post_process(a[k], a[f"{k}_trimap"], post.PostOptions(clip_black=black, clip_white=white),
                                          radius=float(a["radius"]))
                ratio = metrics.sad(alpha, a["gt"]) / ref
                if name == "noise":
                    noise[(v, k)] = 1.0 / ratio
                else:
                    ratios[(v, k)].append(ratio)
    print(f"{'variant':20s} auto: mean median worst wins | user: mean median worst wins | noise-on-noise factor")
    for v in variants:
        cells = []
        for k in ("auto", "user"):
            r = np.array(ratios[(v, k)])
            cells.append(f"{r.mean():5.2f} {np.median(r):5.2f} {r.max():6.2f} {int(np.sum(r < 1)):2d}/{len(r)}")
        print(f"{v:20s} " + " | ".join(cells) + f" | {noise.get((v, 'auto'), float('nan')):.2f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "/tmp/post_levels")
