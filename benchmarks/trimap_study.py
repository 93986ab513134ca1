"""How many wrong pixels do the automatic trimaps put into their known regions?

Scenes are made from the real ground-truth mattes of the alphamatting.com
training set (``../shared/data/alphamatting``, see its README): the alpha,
a foreground colour layer from the photograph (its own colour where
alpha >= 0.5, elsewhere the colour of nearby opaque pixels, so that the
original background does not leak in), and a textured background from
``skimage.data``; all linear, downscaled to 320 px on the long side.  The
three sensors come from the filter model (`defocusmatte.reference.composite`,
rf = rb = 6.7 by default) plus Gaussian noise (sigma 0.005).

Per scene and method it prints

* ``known_wrong``: the share of known pixels whose ground truth disagrees
  (alpha < 0.95 where called foreground, alpha > 0.05 where called
  background) -- the target is at most 2 %;
* ``fg_wrong`` / ``bg_wrong``: the same within the foreground / background;
* ``unknown``: the share of the frame left unknown (Omega);
* ``mixed``: the share with 0.05 < alpha < 0.95, the least Omega can be.

Run from the repository root::

    PYTHONPATH=python .venv/bin/python benchmarks/trimap_study.py

It exits 0 with a message when the data folder is absent.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

import cv2
import numpy as np

from defocusmatte import reference
from defocusmatte.io import srgb_to_linear
from defocusmatte.trimap import BACKGROUND, FOREGROUND, UNKNOWN, TrimapOptions, trimap_from_defocus

SCENES = [("GT01", "coffee"), ("GT03", "chelsea"), ("GT05", "coffee"),
          ("GT10", "chelsea"), ("GT14", "coffee"), ("GT16", "chelsea")]
DEFAULT_DATA = pathlib.Path(__file__).resolve().parents[1].parent / "shared" / "data" / "alphamatting"


def make_scene(data, name, background, radius, noise, seed, long_side=320):
    """Alpha and the three sensor images of one scene."""
    from skimage import data as skdata

    alpha = cv2.imread(str(data / "GroundTruth" / f"{name}.png"), cv2.IMREAD_GRAYSCALE)
    photo = cv2.imread(str(data / "Images" / f"{name}.png"), cv2.IMREAD_COLOR)
    if alpha is None or photo is None:
        raise FileNotFoundError(f"{name}: ground truth or photograph missing under {data}")
    h, w = alpha.shape
    scale = long_side / max(h, w)
    size = (round(w * scale), round(h * scale))
    alpha = np.clip(cv2.resize(alpha.astype(np.float64) / 255.0, size, interpolation=cv2.INTER_AREA), 0, 1)
    photo = srgb_to_linear(cv2.resize(photo[..., ::-1] / 255.0, size, interpolation=cv2.INTER_AREA))
    opaque = (alpha >= 0.5).astype(np.float64)
    near = cv2.GaussianBlur(photo * opaque[..., None], (0, 0), 4.0)
    near /= np.maximum(cv2.GaussianBlur(opaque, (0, 0), 4.0), 1e-6)[..., None]
    fg = np.where(opaque[..., None] > 0, photo, near)
    bg = srgb_to_linear(cv2.resize(getattr(skdata, background)() / 255.0, size, interpolation=cv2.INTER_AREA))
    images = reference.composite(alpha, fg, bg, reference.three_sensor_rig(radius, radius))
    rng = np.random.default_rng(seed)
    images = [np.clip(i + rng.normal(0.0, noise, i.shape), 0.0, 1.0).astype(np.float32) for i in images]
    return alpha, images


def score(tri, alpha):
    """The study's measures of one trimap against the ground-truth alpha."""
    fg = tri == FOREGROUND
    bg = tri == BACKGROUND
    fg_wrong = np.count_nonzero(fg & (alpha < 0.95))
    bg_wrong = np.count_nonzero(bg & (alpha > 0.05))
    return {
        "known_wrong": (fg_wrong + bg_wrong) / max(np.count_nonzero(fg | bg), 1),
        "fg_wrong": fg_wrong / max(np.count_nonzero(fg), 1),
        "bg_wrong": bg_wrong / max(np.count_nonzero(bg), 1),
        "unknown": float(np.mean(tri == UNKNOWN)),
        "mixed": float(np.mean((alpha > 0.05) & (alpha < 0.95))),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=pathlib.Path, default=DEFAULT_DATA,
                        help="the alphamatting folder")
    parser.add_argument("--radius", type=float, default=6.7, help="rf = rb in pixels")
    parser.add_argument("--noise", type=float, default=0.005, help="sensor noise sigma (linear)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--swap-backgrounds", action="store_true", help="coffee <-> chelsea")
    parser.add_argument("--methods", default="paper,robust")
    args = parser.parse_args(argv)

    if not args.data.is_dir():
        print(f"trimap_study: no data at {args.data}; skipped")
        return 0
    try:
        import skimage  # noqa: F401  (the backgrounds)
    except ImportError:
        print("trimap_study: scikit-image is not installed (pip install scikit-image); skipped")
        return 0

    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    swap = {"coffee": "chelsea", "chelsea": "coffee"}
    print(f"rf = rb = {args.radius} px, noise sigma = {args.noise}, seed = {args.seed}")
    header = f"{'scene':<6} {'background':<10} {'method':<7} {'known_wrong':>11} {'fg_wrong':>9} " \
             f"{'bg_wrong':>9} {'unknown':>8} {'mixed':>6} {'time_s':>7}"
    print(header)
    print("-" * len(header))
    worst = {m: 0.0 for m in methods}
    unknown = {m: [] for m in methods}
    for name, background in SCENES:
        if args.swap_backgrounds:
            background = swap[background]
        alpha, images = make_scene(args.data, name, background, args.radius, args.noise, args.seed)
        for method in methods:
            t0 = time.perf_counter()
            tri = trimap_from_defocus(*images, args.radius, args.radius, TrimapOptions(method=method))
            elapsed = time.perf_counter() - t0
            s = score(tri, alpha)
            worst[method] = max(worst[method], s["known_wrong"])
            unknown[method].append(s["unknown"])
            print(f"{name:<6} {background:<10} {method:<7} {s['known_wrong']:>11.2%} {s['fg_wrong']:>9.2%} "
                  f"{s['bg_wrong']:>9.2%} {s['unknown']:>8.1%} {s['mixed']:>6.1%} {elapsed:>7.3f}")
    print("-" * len(header))
    for method in methods:
        print(f"{method:<7} worst known_wrong {worst[method]:.2%}, "
              f"mean unknown {np.mean(unknown[method]):.1%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
