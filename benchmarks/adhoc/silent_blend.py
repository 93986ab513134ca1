"""Tuning scenes only (issue 19 §4): where the solve's alpha is a guess
(alpha_sigma, the local Gauss-Newton standard deviation), would closed-form
alpha of the pinhole image with the same automatic trimap do better?  Caches
per scene the raw solve, its alpha_sigma and the closed-form alpha, then
prints raw frame SAD over closed form with the user trimap for the solve,
closed form with the automatic trimap, and blends
alpha = w alpha_solve + (1 - w) alpha_cf with w = clip(1 - sigma / s0, 0, 1).

    .venv/bin/python benchmarks/adhoc/silent_blend.py t0,t1,...,t9 [CACHE_DIR]

Scene names as in pull_options_tuning.py.  Never run on the validation split.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import peers  # noqa: E402
import pull_options_tuning as tuning  # noqa: E402
from defocusmatte import metrics, pipeline  # noqa: E402

SCALES = (0.02, 0.05, 0.1, 0.2, 0.4)


def scene_arrays(name, cache):
    path = Path(cache) / f"{name}.npz"
    if path.exists():
        return dict(np.load(path))
    label, sensors, camera, gt, user = tuning.load(name)
    peer, _ = peers.PEERS["closed_form"](sensors[0], user)
    result = pipeline.pull(*sensors, camera=camera, options=pipeline.PullOptions(post_process=False))
    try:
        auto_cf, _ = peers.PEERS["closed_form"](sensors[0], result.trimap)
    except Exception:  # noqa: BLE001  (no known layer)
        auto_cf = np.full(gt.shape, np.nan, np.float32)
    out = {"gt": gt, "peer": peer, "solve": result.raw_alpha, "sigma": result.alpha_sigma,
           "noise": np.float64(result.solve.noise_variance), "cf": auto_cf, "trimap": result.trimap,
           "label": np.array(label)}
    np.savez_compressed(path, **out)
    return out


def main(argv):
    names = tuning.scene_names(argv[0])
    cache = argv[1] if len(argv) > 1 else "/tmp/silent_blend"
    os.makedirs(cache, exist_ok=True)
    rows = []
    for name in names:
        a = scene_arrays(name, cache)
        gt, ref = a["gt"], metrics.sad(a["peer"], a["gt"])
        row = [metrics.sad(a["solve"], gt) / ref, metrics.sad(a["cf"], gt) / ref]
        for s0 in SCALES:
            w = np.clip(1 - a["sigma"] / s0, 0, 1)
            row.append(metrics.sad(w * a["solve"] + (1 - w) * a["cf"], gt) / ref)
        rows.append(row)
        print(f"{name:4s} {str(a['label']):30s} " + " ".join(f"{v:6.2f}" for v in row), flush=True)
    r = np.array(rows)
    print("mean " + " ".join(f"{v:6.2f}" for v in np.nanmean(r, 0)))
    print("worst" + " ".join(f"{v:6.2f}" for v in np.nanmax(r, 0)))
    print("columns: solve, closed form (auto trimap), blend s0 = " + ", ".join(map(str, SCALES)))


if __name__ == "__main__":
    main(sys.argv[1:])
