"""Tuning scenes only (issue 18, sessions 17 and 19): alpha_sigma once the post step has moved alpha.

The post step (`post.snapped` at `post.bound_gap`, then `post.post_process`) moves alpha to 0 / 1 over many unknown
pixels; alpha_sigma is the solver's figure bounded at the *raw* alpha.  Per scene (post_levels_tuning.py's
names; ``noise`` the tuning noise-on-noise scene, automatic trimap here too), `pull`'s raw solve is cached
(CACHE/NAME.npz), the post step run as `pull` runs it, and per candidate rule for the shipped sigma the
Spearman correlation with |shipped alpha - alpha_gt| over the automatic trimap's unknown region is printed,
with min / mean / count at or over 0.3 (issue 18's bar).  Candidates, s the unbounded sigma (recovered from
the shipped figure by inverting the bounding at the raw alpha), a the raw alpha, a' the shipped one:
  raw bound      the present figure: s bounded at a
  shipped bound  s bounded at a'
  rms            the RMS of a' - alpha under N(a, s^2) truncated to [0, 1]: sqrt(var + (mean - a')^2)
  at shipped     the solver's figure (cpp/solver/confidence.h) computed afresh at the shipped point: a', the
                 foreground `post.refit_foreground` gives it, the solve's background
  snap mixture   (session 19) `post.shipped_alpha_sigma`: the RMS about a' of the snap's posterior, a point
                 mass at the bound (weight from `post.bound_gap` and the snap's threshold) against the solve's
                 spread about a
and, with docs/experiments/alpha_sigma_with_prior.patch applied (PRIOR=1), the figure with the regularisation
rows' diagonal added to the data's block (the solver's own posterior, conditional on the neighbours):
  prior raw      at the raw solve
  prior shipped  at the shipped point
and, against the raw alpha's error (what a solve without the post step ships), raw bound and prior raw.

    .venv/bin/python benchmarks/adhoc/snapped_sigma.py t0,t1,t2,t3,t4,t5,t6,t7,t8,t9,x9,x19,x15,x26,x6,x16,x45,x18,noise CACHE

Never run on the validation split.
"""
import json
import os
import sys
from pathlib import Path

import numpy as np
from scipy import special, stats

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import post_levels_tuning  # noqa: E402
from defocusmatte import _core, pipeline, post, solver  # noqa: E402

CAP = 0.5  # kAlphaSigmaCap in cpp/solver/confidence.h


def truncated(alpha, sigma):
    """Mean and standard deviation of N(alpha, sigma^2) truncated to [0, 1] (BoundedSigma's closed form)."""
    sigma = np.maximum(np.asarray(sigma, np.float64), 1e-9)
    alpha = np.asarray(alpha, np.float64)
    lo, hi = -alpha / sigma, (1.0 - alpha) / sigma
    mass = np.maximum(special.ndtr(hi) - special.ndtr(lo), 1e-300)
    p_lo, p_hi = stats.norm.pdf(lo), stats.norm.pdf(hi)
    shift = (p_lo - p_hi) / mass
    variance = 1.0 + (lo * p_lo - hi * p_hi) / mass - shift ** 2
    return alpha + sigma * shift, sigma * np.sqrt(np.maximum(variance, 0.0))


def unbounded(alpha, bounded_sigma):
    """The s with truncated(alpha, s)'s std = bounded_sigma, by bisection on [bounded_sigma, CAP]."""
    lo = np.asarray(bounded_sigma, np.float64).copy()
    hi = np.full_like(lo, CAP)
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        below = truncated(alpha, mid)[1] < bounded_sigma
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def scene(name, cache):
    path = Path(cache) / f"{name}.npz"
    if path.exists():
        return dict(np.load(path))
    label, sensors, camera, gt, _ = post_levels_tuning.load(name)
    r = pipeline.pull(*sensors, camera=camera, options=pipeline.PullOptions(post_process=False))
    out = {"gt": gt, "alpha": r.raw_alpha, "F": r.solve.foreground, "B": r.solve.background,
           "pinhole": sensors[0], "focused": sensors[1], "back": sensors[2], "camera": np.array(json.dumps(camera)),
           "trimap": r.trimap, "sigma": r.alpha_sigma,
           "rf": np.float64(r.rf), "rb": np.float64(r.rb), "label": np.array(label)}
    partial = path.with_suffix(".partial.npz")
    np.savez_compressed(partial, **out)
    partial.replace(path)  # a stopped run leaves no half-written cache
    return out


def main(argv):
    names, cache = argv[0].split(","), argv[1]
    os.makedirs(cache, exist_ok=True)
    opts = pipeline.PullOptions().post
    rows = []
    for name in names:
        a = scene(name, cache)
        tri, raw = a["trimap"], a["alpha"]
        rf, rb = float(a["rf"]), float(a["rb"])
        gap = post.bound_gap(raw, a["F"], a["B"], a["pinhole"], a["focused"], tri, rf, rb)  # as pull does
        shipped = post.post_process(post.snapped(raw, gap, opts.bound_evidence), tri, opts, radius=max(rf, rb))
        u = tri == 128
        error = np.abs(shipped - a["gt"])[u]
        s = unbounded(raw[u], a["sigma"][u])
        mean, std = truncated(raw[u], s)
        options = solver.make_options(pipeline.real_camera_solve_options(None, json.loads(str(a["camera"]))))
        refit = post.refit_foreground(shipped, raw, a["F"], a["B"], a["pinhole"], options.pinhole_bg_radius)
        def figure(alpha, fg, prior):
            extra = {"with_prior": True} if prior else {}
            return _core._testing.alpha_sigma_check(a["pinhole"], a["focused"], a["back"], tri, rf, rb, options,
                                                    alpha, fg, a["B"], **extra)[0][u]

        at_shipped = figure(shipped, refit, False)
        mixture = post.shipped_alpha_sigma(raw, a["sigma"], shipped, gap, opts.bound_evidence)[u]
        candidates = {"raw bound": a["sigma"][u], "shipped bound": truncated(shipped[u], s)[1],
                      "rms": np.sqrt(std ** 2 + (mean - shipped[u]) ** 2), "at shipped": at_shipped,
                      "snap mixture": mixture}
        if os.environ.get("PRIOR"):
            candidates.update({"prior raw": figure(raw, a["F"], True), "prior shipped": figure(shipped, refit, True)})
        rho = {k: stats.spearmanr(v, error).statistic for k, v in candidates.items()}
        raw_error = np.abs(raw - a["gt"])[u]  # what the solver alone ships (post_process off)
        rho["raw bound / raw error"] = stats.spearmanr(candidates["raw bound"], raw_error).statistic
        if "prior raw" in candidates:
            rho["prior raw / raw error"] = stats.spearmanr(candidates["prior raw"], raw_error).statistic
        moved = float(np.mean(np.abs(shipped[u] - raw[u]) > 1e-6))
        print(f"{name:5s} {str(a['label']):28s} moved {moved:5.3f} " +
              " ".join(f"{k} {v:6.3f}" for k, v in rho.items()), flush=True)
        rows.append(rho)
    for k in rows[0]:
        v = np.array([r[k] for r in rows])
        print(f"{k:14s} min {v.min():.3f} mean {v.mean():.3f} at or over 0.3: {int((v >= 0.3).sum())} of {len(v)}")


if __name__ == "__main__":
    main(sys.argv[1:])
