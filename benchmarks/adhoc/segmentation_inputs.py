"""Tuning scenes only (issue 19, session 20): what the automatic trimap's segmentation is given, and what it makes.

Per scene (`untextured_regions.py`'s names and cache; ``UR_BAYER`` as there), with each TrimapOptions override
set: the definite labels handed to `segmentation._segment_undecided` (foreground, background, % of the frame),
the pixels where both cues are silent and where a background label is allowed (``quiet``: silent, or no
foreground structure near), each also over the true opaque foreground; then the segmentation's foreground and
background labels and its background labels where alpha_gt > 0.001.

    UR_BAYER=RGGB .venv/bin/python benchmarks/adhoc/segmentation_inputs.py CACHE x48 '{}' '{"demosaiced":true}'
    UR_BAYER=RGGB SEG_SEEDS=0,1,2,3 .venv/bin/python benchmarks/adhoc/segmentation_inputs.py CACHE x48 '{}'

With ``SEG_SEEDS``: instead, the whole trimap under each offset of OpenCV's RNG seeds (GrabCut's and the
colour mixtures' k-means starts), its wrong background and foreground labels and unknown share (% of the
frame): whether the segmentation's labels hold when only its random start changes.

Never run on the validation split.
"""
import dataclasses
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions as ur  # noqa: E402
from defocusmatte import pipeline  # noqa: E402
from defocusmatte.trimap import BACKGROUND, FOREGROUND, robust  # noqa: E402


def seeds_main(cache, names, option_sets, offsets):
    import cv2

    real = cv2.setRNGSeed
    try:
        for name in names:
            label, sensors, camera, gt, _ = ur.load(name, cache)
            rf, rb = pipeline.radii_from_camera(camera)
            base = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, camera))
            for overrides in option_sets:
                line = f"{name:4s} {label:26s} {json.dumps(overrides):22s}"
                for offset in offsets:
                    cv2.setRNGSeed = lambda seed, offset=offset: real(seed + offset)
                    tri, _ = robust._robust_trimap(*sensors, rf, rb, dataclasses.replace(base, **overrides))
                    line += (f" | seed +{offset}: wrong bg {100 * ((tri == BACKGROUND) & (gt > 0.001)).mean():5.2f} "
                             f"fg {100 * ((tri == FOREGROUND) & (gt < 0.999)).mean():5.2f} "
                             f"unknown {100 * ((tri != BACKGROUND) & (tri != FOREGROUND)).mean():4.1f}")
                print(line, flush=True)
    finally:
        cv2.setRNGSeed = real


def main(argv):
    cache, names, option_sets = argv[0], argv[1].split(","), [json.loads(a) for a in argv[2:]] or [{}]
    if os.environ.get("SEG_SEEDS"):
        return seeds_main(cache, names, option_sets, [int(k) for k in os.environ["SEG_SEEDS"].split(",")])
    original = robust._segment_undecided
    seen = {}

    def spy(P, tri, silent, r, opts, may_be_bg=None, no_fg_structure=None):
        out = original(P, tri, silent, r, opts, may_be_bg, no_fg_structure)
        quiet = silent if no_fg_structure is None else (silent | no_fg_structure)
        seen.update(tri=tri.copy(), silent=silent.copy(), quiet=quiet, out=out.copy())
        return out

    robust._segment_undecided = spy
    try:
        for name in names:
            label, sensors, camera, gt, _ = ur.load(name, cache)
            rf, rb = pipeline.radii_from_camera(camera)
            base = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, camera))
            opaque, n = gt > 0.999, gt.size / 100.0
            for overrides in option_sets:
                seen.clear()
                robust._robust_trimap(*sensors, rf, rb, dataclasses.replace(base, **overrides))
                if not seen:
                    print(f"{name:4s} {json.dumps(overrides)}: no segmentation")
                    continue
                tri, out = seen["tri"], seen["out"]
                print(f"{name:4s} {label:26s} {json.dumps(overrides):22s} | given fg {(tri == FOREGROUND).sum() / n:5.2f} "
                      f"bg {(tri == BACKGROUND).sum() / n:5.2f} | silent {seen['silent'].sum() / n:5.1f} "
                      f"({(seen['silent'] & opaque).sum() / n:4.1f} over fg) quiet {seen['quiet'].sum() / n:5.1f} "
                      f"({(seen['quiet'] & opaque).sum() / n:4.1f}) | made fg {(out == FOREGROUND).sum() / n:5.1f} "
                      f"bg {(out == BACKGROUND).sum() / n:5.1f}, bg where alpha_gt > 0.001: "
                      f"{((out == BACKGROUND) & (gt > 0.001)).sum() / n:5.2f}", flush=True)
    finally:
        robust._segment_undecided = original


if __name__ == "__main__":
    main(sys.argv[1:])
