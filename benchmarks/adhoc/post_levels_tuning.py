"""Tuning scenes only (issue 19 §2): the post-processing levels re-derived.
Caches per scene the raw solves of `pull` (automatic trimap and the user
trimap) and the closed-form peer, then scores post-processing variants on
them: frame SAD over closed form (user trimap, raw) of `pull`'s
post-processed alpha, both trimaps; mean / median / worst over the scenes.

    .venv/bin/python benchmarks/adhoc/post_levels_tuning.py t0,...,t9,smooth [CACHE_DIR]

Scene names as in pull_options_tuning.py (``smooth`` adds the 30 extended
scenes over procedural backgrounds).  Never run on the validation split.
"""
from __future__ import annotations

import dataclasses
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_validation  # noqa: E402
import common  # noqa: E402
import peers  # noqa: E402
import validation_split  # noqa: E402
import pull_options_tuning as tuning  # noqa: E402
from defocusmatte import metrics, pipeline, post  # noqa: E402

# name -> PostOptions overrides; "raw" is no post step at all
VARIANTS = {
    "raw": None,
    "default": {},
    "no clip": {"clip": False},
    "clip 0.1/0.95": {"clip_black": 0.1, "clip_white": 0.95},
    "clip 0.05/0.95": {"clip_black": 0.05, "clip_white": 0.95},
    "clip 0.1/0.9": {"clip_black": 0.1, "clip_white": 0.9},
    "clip 0.2/0.95": {"clip_black": 0.2, "clip_white": 0.95},
    "no clip, holes 6": {"clip": False, "hole_depth": 6.0},
    "no fill": {"fill_holes": False},
    "no ramp": {"bg_ramp": False},
    "no specks": {"remove_specks": False},
    # "snap": (b, w) sets alpha < b to 0 and alpha > w to 1 and leaves the rest as it is (in place of the clip)
    "snap 0.05/0.95": {"clip": False, "snap": (0.05, 0.95)},
    "snap 0.1/0.9": {"clip": False, "snap": (0.1, 0.9)},
    "snap 0.1/0.95": {"clip": False, "snap": (0.1, 0.95)},
    "snap 0.2/0.9": {"clip": False, "snap": (0.2, 0.9)},
    "clip 0.1/0.95 holes 6": {"clip_black": 0.1, "clip_white": 0.95, "hole_depth": 6.0},
    "clip 0.1/0.95 holes 20": {"clip_black": 0.1, "clip_white": 0.95, "hole_depth": 20.0},
    "clip 0.15/0.95": {"clip_black": 0.15, "clip_white": 0.95},
    "clip 0.1/0.97": {"clip_black": 0.1, "clip_white": 0.97},
    "clip 0.02/0.95": {"clip_black": 0.02, "clip_white": 0.95},
    "clip 0/0.95": {"clip_black": 0.0, "clip_white": 0.95},
    "clip 0.05/0.93": {"clip_black": 0.05, "clip_white": 0.93},
    "clip 0.05/0.97": {"clip_black": 0.05, "clip_white": 0.97},
}


def load(name):
    """A tuning scene as `pull_options_tuning.load` gives it; ``noise`` is the tuning split's noise-on-noise
    scene, whose "user" trimap is the true band (its bar compares with closed form given that band)."""
    if name != "noise":
        return tuning.load(name)
    spec = validation_split.noise_scene_spec("tuning")
    scene, _ = validation_split.build_scene(spec, validation_split.SIZE)
    sensors, camera = bench_validation._render(scene, spec)
    return "noise on noise", sensors, camera.to_dict(), scene.alpha, common.true_trimap(scene.alpha, 4)


def scene_arrays(name, cache):
    path = Path(cache) / f"{name}.npz"
    if path.exists():
        return dict(np.load(path))
    label, sensors, camera, gt, user = load(name)
    peer, _ = peers.PEERS["closed_form"](sensors[0], user)
    raw = pipeline.PullOptions(post_process=False)
    auto = pipeline.pull(*sensors, camera=camera, options=raw)
    given = pipeline.pull(*sensors, camera=camera, trimap=user, options=raw)
    out = {"gt": gt, "peer": peer, "auto": auto.raw_alpha, "auto_trimap": auto.trimap, "user": given.raw_alpha,
           "user_trimap": given.trimap, "auto_sigma": auto.alpha_sigma, "user_sigma": given.alpha_sigma,
           "radius": np.float64(max(auto.rf, auto.rb)), "label": np.array(label)}
    np.savez_compressed(path, **out)
    return out


def main(argv):
    names = [n for part in argv[0].split(",") for n in tuning.scene_names(part)]
    cache = argv[1] if len(argv) > 1 else "/tmp/post_levels"
    os.makedirs(cache, exist_ok=True)
    ratios = {(v, k): [] for v in VARIANTS for k in ("auto", "user")}
    for name in names:
        a = scene_arrays(name, cache)
        ref = metrics.sad(a["peer"], a["gt"])
        line = f"{name:4s} {str(a['label']):30s}"
        for v, overrides in VARIANTS.items():
            for k in ("auto", "user"):
                alpha = a[k]
                if overrides is not None:
                    overrides = dict(overrides)
                    if "snap" in overrides:
                        black, white = overrides.pop("snap")
                        alpha = np.where(alpha < black, 0.0, np.where(alpha > white, 1.0, alpha)).astype(np.float32)
                    opts = dataclasses.replace(post.PostOptions(), **overrides)
                    alpha = post.post_process(alpha, a[f"{k}_trimap"], opts, radius=float(a["radius"]))
                ratios[(v, k)].append(metrics.sad(alpha, a["gt"]) / ref)
        line += " ".join(f"{ratios[(v, 'auto')][-1]:5.2f}" for v in VARIANTS)
        print(line, flush=True)
    print("variant            auto: mean median worst wins | user: mean median worst wins")
    for v in VARIANTS:
        cells = []
        for k in ("auto", "user"):
            r = np.array(ratios[(v, k)])
            cells.append(f"{r.mean():5.2f} {np.median(r):5.2f} {r.max():6.2f} {int(np.sum(r < 1)):2d}/{len(r)}")
        print(f"{v:18s} " + " | ".join(cells))


if __name__ == "__main__":
    main(sys.argv[1:])
