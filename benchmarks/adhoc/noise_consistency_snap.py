"""Tuning scenes only (issue 19 §4, session 16): a per-pixel test that the data are consistent with alpha = 0
(or 1) given the noise, as the post step's guide.  Per scene (post_levels_tuning.py's names, ``noise`` the
tuning noise-on-noise scene with the true band), `pull`'s raw solve (automatic trimap) goes through
`post.snap_to_bounds` at each tau (the rule is in its docstring; the session-16 prototype of it was this
script's own copy of the same formula), then the default post step.  Frame SAD over closed form given the user trimap (the band for ``noise``), per tau.

    .venv/bin/python benchmarks/adhoc/noise_consistency_snap.py noise,t0,t2,t3,t5,t7,x19 2,4,8

USER_TRIMAP=1 pulls with the benchmark's user trimap instead of the automatic one.  Never run on the validation split.
"""
import os
import sys


sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import peers  # noqa: E402
import post_levels_tuning  # noqa: E402
from defocusmatte import metrics, pipeline, post  # noqa: E402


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
        radius = max(result.rf, result.rb)
        line = (f"{name:5s} {label:28s} | default "
                f"{metrics.sad(post.post_process(s.alpha, result.trimap, post.PostOptions(), radius=radius), gt) / ref:5.2f}")
        for tau in taus:
            snapped = post.snap_to_bounds(s.alpha, s.foreground, s.background, sensors[0], sensors[1], result.trimap,
                                          result.rf, result.rb, tau)
            shipped = post.post_process(snapped, result.trimap, post.PostOptions(), radius=radius)
            line += f" | tau {tau:g}: {metrics.sad(shipped, gt) / ref:5.2f}"
        print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
