"""Tuning scenes only (issue 18): does bounding alpha_sigma by alpha's range rank the real errors better?

Reads the raw solves that post_levels_tuning.py cached (its CACHE_DIR: each scene's raw alpha, alpha_sigma,
automatic trimap and truth), post-processes alpha as `pull` does, and prints per scene the Spearman
correlation with |alpha - alpha_gt| over the unknown region of: the solver's sigma as that cache holds it;
the standard deviation of N(alpha, sigma^2) truncated to [0, 1] at the raw alpha ("bounded raw", what
cpp/solver/confidence.h now ships) and at the shipped alpha ("bounded shipped").  Run it on a cache made
before the bounding landed (the sigma there is unbounded).

    .venv/bin/python benchmarks/adhoc/post_levels_tuning.py t0,...,t9,x9,x19,x15,x26,x6,x16,x45,x18,noise CACHE
    .venv/bin/python benchmarks/adhoc/sigma_bounding.py CACHE

Never run on the validation split.
"""
import glob
import os
import sys

import numpy as np
from scipy import stats

from defocusmatte import post


def bounded(alpha, sigma):
    sigma = np.maximum(np.asarray(sigma, np.float64), 1e-9)
    alpha = np.asarray(alpha, np.float64)
    return stats.truncnorm.std(-alpha / sigma, (1.0 - alpha) / sigma, loc=alpha, scale=sigma)


def main(argv):
    rows = []
    for path in sorted(glob.glob(os.path.join(argv[0], "*.npz"))):
        a = dict(np.load(path))
        unknown = a["auto_trimap"] == 128
        shipped = post.post_process(a["auto"], a["auto_trimap"], post.PostOptions(), radius=float(a["radius"]))
        error = np.abs(shipped - a["gt"])[unknown]
        sigma = a["auto_sigma"][unknown]
        candidates = {"sigma": sigma, "bounded raw": bounded(a["auto"][unknown], sigma),
                      "bounded shipped": bounded(shipped[unknown], sigma)}
        rows.append((os.path.basename(path)[:-4], {k: stats.spearmanr(v, error).statistic
                                                    for k, v in candidates.items()}))
    names = list(rows[0][1])
    print("scene " + " ".join(f"{n:>16s}" for n in names))
    for scene, r in rows:
        print(f"{scene:5s} " + " ".join(f"{r[n]:16.3f}" for n in names))
    for n in names:
        v = np.array([r[n] for _, r in rows])
        print(f"{n:16s} min {v.min():.3f} mean {v.mean():.3f} at or over 0.3: {int((v >= 0.3).sum())} of {len(v)}")


if __name__ == "__main__":
    main(sys.argv[1:])
