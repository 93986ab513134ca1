"""Tuning scenes only (issue 19 §4): over a texture-less background the data
do not move alpha, so the solver's start decides (an oracle start of 0 on the
unknown background of a gradient scene takes its frame SAD from 3.87 to
0.44 /1000).  Does a start from the colour model do it: alpha0 from the
log-likelihood ratio of the definite pixels' colour mixtures
(trimap._colour_log_likelihood_ratio), the solver's own F0 and B0?  Prints
raw and shipped frame SAD over closed form (user trimap) per variant.

    .venv/bin/python benchmarks/adhoc/colour_alpha_start.py x36,x16,t0 [CACHE_DIR]

CACHE_DIR holds post_levels_tuning.py's per-scene arrays (the automatic
trimap is taken from there).  Never run on the validation split.
"""
from __future__ import annotations

import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import post_levels_tuning  # noqa: E402
import pull_options_tuning as tuning  # noqa: E402
from defocusmatte import metrics, pipeline, post, solver  # noqa: E402
from defocusmatte import trimap as trimap_module  # noqa: E402


def variants(own_alpha, llr, unknown):
    prob = 1.0 / (1.0 + np.exp(-np.clip(llr, -50, 50)))
    out = {"own start": own_alpha}
    out["colour everywhere"] = np.where(unknown, prob, own_alpha)
    for t in (2.0, 8.0):
        decisive = np.where(llr < -t, 0.0, np.where(llr > t, 1.0, own_alpha))
        out[f"colour where |llr| > {t:g}"] = np.where(unknown, decisive, own_alpha)
    out["colour bg only (llr < -2)"] = np.where(unknown & (llr < -2), 0.0, own_alpha)
    return {k: v.astype(np.float32) for k, v in out.items()}


def main(argv):
    names = [n for part in argv[0].split(",") for n in tuning.scene_names(part)]
    cache = argv[1] if len(argv) > 1 else "/tmp/post_levels"
    table = {}
    for name in names:
        a = post_levels_tuning.scene_arrays(name, cache)
        label, sensors, camera, gt, user = tuning.load(name)
        tri = a["auto_trimap"]
        rf, rb = pipeline.radii_from_camera(camera)
        options = pipeline.real_camera_solve_options(None, camera)
        ref = metrics.sad(a["peer"], gt)
        own = solver.solve(*sensors, tri, rf, rb, dict(options, max_iterations=0, levels=1))
        llr = trimap_module._colour_log_likelihood_ratio(trimap_module._srgb8(sensors[0]), tri == 255, tri == 0)
        every_level = solver.make_options(options)
        every_level.start_at_every_level = True
        line = f"{name:4s} {label:30s} pull raw {metrics.sad(a['auto'], gt) / ref:5.2f}"
        for k, alpha0 in variants(own.alpha, llr, tri == 128).items():
            r = solver.solve(*sensors, tri, rf, rb, every_level, initial=(alpha0, own.foreground, own.background))
            shipped = post.post_process(r.alpha, tri, radius=max(rf, rb))
            raw_ratio, shipped_ratio = metrics.sad(r.alpha, gt) / ref, metrics.sad(shipped, gt) / ref
            table.setdefault(k, []).append((raw_ratio, shipped_ratio))
            line += f" | {k}: {raw_ratio:5.2f} / {shipped_ratio:5.2f}"
        print(line, flush=True)
    for k, rows in table.items():
        r = np.array(rows)
        print(f"{k:28s} raw mean {r[:, 0].mean():5.2f} worst {r[:, 0].max():5.2f} | shipped mean "
              f"{r[:, 1].mean():5.2f} median {np.median(r[:, 1]):5.2f} worst {r[:, 1].max():5.2f} "
              f"wins {int(np.sum(r[:, 1] < 1))}/{len(r)}")


if __name__ == "__main__":
    main(sys.argv[1:])
