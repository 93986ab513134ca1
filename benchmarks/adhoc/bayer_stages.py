"""Tuning scenes only (issues 19 / 15, session 20): where the automatic trimap goes wrong on demosaiced input.

Per scene (`untextured_regions.py`'s names and cache), the robust trimap with the sensors as rendered (RGB),
recorded as RGGB mosaics and demosaiced (`bayer.demosaic`, the ``UR_BAYER`` path of untextured_regions.py),
and demosaiced with the pinhole's pattern given (`TrimapOptions.pinhole_mosaic`, only with
docs/experiments/trimap_pinhole_mosaic.patch applied): the share of the frame (%)
labelled foreground where alpha_gt < 0.999 and background where alpha_gt > 0.001, and the unknown share,
after the definite labels (seeds, regions, erosion: `robust._definite_labels`) and after the segmentation of
what is left (the trimap `pull` uses).

    .venv/bin/python benchmarks/adhoc/bayer_stages.py CACHE t4,x15,x19

Never run on the validation split.
"""
import dataclasses
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions as ur  # noqa: E402
from defocusmatte import pipeline  # noqa: E402
from defocusmatte.trimap import FOREGROUND, BACKGROUND, UNKNOWN, robust  # noqa: E402


def _shares(tri, gt):
    n = gt.size / 100.0
    return (np.count_nonzero((tri == FOREGROUND) & (gt < 0.999)) / n,
            np.count_nonzero((tri == BACKGROUND) & (gt > 0.001)) / n, np.count_nonzero(tri == UNKNOWN) / n)


def _definite(sensors, rb, opts):
    """The robust trimap's definite labels, before the segmentation (as `robust._robust_trimap` makes them)."""
    c = robust._cues(*sensors, rb, opts)
    fg_seed, bg_seed = robust._seeds(c, opts)
    wide_ratio = None
    if opts.grow_bg_ratio > 0:
        rs = opts.grow_ratio_sigma
        wide_ratio = robust._blur(c.raw_fg, rs) / np.maximum(robust._blur(c.raw_bg, rs), 1e-30)
    colour_b = bg_seed
    if opts.grow_fg > 0 or opts.grow_bg > 0:
        fg_seed, bg_seed, colour_b = robust._grown_regions(c, fg_seed, bg_seed, wide_ratio, opts)
    fg_seed, like_bg = robust._background_colour_test(c, fg_seed, colour_b, opts)
    return robust._definite_labels(c, fg_seed, bg_seed, like_bg, opts)[0]


def main(argv):
    cache, names = argv[0], argv[1].split(",")
    print("scene | input | definite: wrong fg, wrong bg, unknown | final: wrong fg, wrong bg, unknown (% of frame)")
    for name in names:
        for pattern, mosaic in (("", None), ("RGGB", None), ("RGGB", "RGGB")):
            os.environ["UR_BAYER"] = pattern
            label, sensors, camera, gt, _ = ur.load(name, cache)
            rf, rb = pipeline.radii_from_camera(camera)
            opts = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, camera))
            if mosaic:
                if not hasattr(opts, "pinhole_mosaic"):
                    continue  # (the experiment's patch is not applied)
                opts = dataclasses.replace(opts, pinhole_mosaic=mosaic)
            definite = _shares(_definite(sensors, rb, opts), gt)
            final = _shares(robust._robust_trimap(*sensors, rf, rb, opts)[0], gt)
            tag = "RGB" if not pattern else ("demosaiced, pattern given" if mosaic else "demosaiced")
            print(f"{name:4s} {label:28s} | {tag:26s} | " + " ".join(f"{v:5.2f}" for v in definite[:2])
                  + f" {definite[2]:5.1f} | " + " ".join(f"{v:5.2f}" for v in final[:2]) + f" {final[2]:5.1f}",
                  flush=True)
    os.environ.pop("UR_BAYER", None)


if __name__ == "__main__":
    main(sys.argv[1:])
