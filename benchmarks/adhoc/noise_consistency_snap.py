"""Tuning scenes only (issue 19 §4, session 16): a per-pixel test that the data are consistent with alpha = 0
(or 1) given the noise, as the post step's guide.  Per scene (post_levels_tuning.py's names, ``noise`` the
tuning noise-on-noise scene with the true band), `pull`'s raw solve (automatic trimap) is taken; per unknown
pixel the local cost of the pinhole and foreground-focused rows, in units of each sensor's noise variance
(estimated as the robust spread of the solve's own residuals there), at the solved alpha and at alpha = 0
(its B kept) or 1 (its F kept):
  C(a) = sum_c (I_P - a F - (1 - a) B)^2 / s_P^2 + (I_F - a F - (1 - a) B (x) disk(r_B))^2 / s_F^2.
Alpha is snapped to 0 where alpha < 1/2 and C(0) - C(alpha) < tau (1 likewise), then the default post step
runs.  Frame SAD over closed form given the user trimap (the band for ``noise``), per tau.

    .venv/bin/python benchmarks/adhoc/noise_consistency_snap.py noise,t0,t2,t3,t5,t7,x19 2,4,8

USER_TRIMAP=1 pulls with the benchmark's user trimap instead of the automatic one.  Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import peers  # noqa: E402
import post_levels_tuning  # noqa: E402
from defocusmatte import metrics, pipeline, post, reference, simulate_sensors  # noqa: E402


def local_cost(a, F, B, B_blurred, I_P, I_F, var_P, var_F):
    a = a[..., None]
    return (np.sum((I_P - a * F - (1 - a) * B) ** 2, axis=2) / var_P
            + np.sum((I_F - a * F - (1 - a) * B_blurred) ** 2, axis=2) / var_F)


def main(argv):
    names = argv[0].split(",")
    taus = [float(t) for t in argv[1].split(",")]
    for name in names:
        label, sensors, camera, gt, user = post_levels_tuning.load(name)
        peer, _ = peers.PEERS["closed_form"](sensors[0], user)
        ref = metrics.sad(peer, gt)
        given = user if name == "noise" or os.environ.get("USER_TRIMAP") else None
        result = pipeline.pull(*sensors, camera=camera, trimap=given,
                               options=pipeline.PullOptions(post_process=False))  # the raw solve
        s = result.solve
        alpha, F, B = (np.asarray(x, np.float64) for x in (s.alpha, s.foreground, s.background))
        unknown = result.trimap == 128
        model = simulate_sensors(s.alpha, s.foreground, s.background, result.rf, result.rb)
        spread = [1.4826 * np.median(np.abs(np.asarray(i, np.float64) - m)[unknown]) for i, m in
                  zip(sensors[:2], model[:2])]
        var_P, var_F = (max(v, 1e-4) ** 2 for v in spread)
        B_blurred = reference.convolve(B, result.rb)
        I_P, I_F = (np.asarray(i, np.float64) for i in sensors[:2])
        here = local_cost(alpha, F, B, B_blurred, I_P, I_F, var_P, var_F)
        gain0 = local_cost(np.zeros_like(alpha), F, B, B_blurred, I_P, I_F, var_P, var_F) - here
        gain1 = local_cost(np.ones_like(alpha), F, B, B_blurred, I_P, I_F, var_P, var_F) - here
        radius = max(result.rf, result.rb)
        line = (f"{name:5s} {label:28s} noise P {spread[0]:.4f} F {spread[1]:.4f} | default "
                f"{metrics.sad(post.post_process(s.alpha, result.trimap, post.PostOptions(), radius=radius), gt) / ref:5.2f}")
        for tau in taus:
            snapped = alpha.copy()
            snapped[unknown & (alpha < 0.5) & (gain0 < tau)] = 0.0
            snapped[unknown & (alpha >= 0.5) & (gain1 < tau)] = 1.0
            shipped = post.post_process(snapped.astype(np.float32), result.trimap, post.PostOptions(), radius=radius)
            line += f" | tau {tau:g}: {metrics.sad(shipped, gt) / ref:5.2f}"
        print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
