"""Tuning split only (issue 19 §2): the noise-on-noise scene of the tuning
split (`validation_split.noise_scene_spec("tuning")`) under post-processing
clip levels: `pull`'s raw solve (automatic trimap) post-processed at each
(black, white), as the factor closed form (true band trimap, raw) SAD / ours
(bar >= 3).  The levels chosen by post_levels_tuning.py on the matting
scenes cost this figure: it is one of the trade-offs of that choice.

    .venv/bin/python benchmarks/adhoc/post_levels_noise.py
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import bench_validation as bv  # noqa: E402
import common  # noqa: E402
import peers  # noqa: E402
import validation_split as sm  # noqa: E402
from defocusmatte import metrics, pipeline, post  # noqa: E402


def main():
    spec = sm.noise_scene_spec("tuning")
    scene, _ = sm.build_scene(spec, sm.SIZE)
    sensors, camera = bv._render(scene, spec)
    gt = scene.alpha
    band = common.true_trimap(gt, 4)
    res = pipeline.pull(*sensors, camera=camera.to_dict(), options=pipeline.PullOptions(post_process=False))
    peer, _ = peers.PEERS["closed_form"](sensors[0], band)
    ref = metrics.sad(peer, gt)
    for black, white in [(0.2, 0.9), (0.15, 0.9), (0.1, 0.9), (0.15, 0.95), (0.1, 0.95), (0.05, 0.95)]:
        opts = post.PostOptions(clip_black=black, clip_white=white)
        shipped = post.post_process(res.raw_alpha, res.trimap, opts, radius=max(res.rf, res.rb))
        print(f"clip {black} / {white}: factor shipped {ref / metrics.sad(shipped, gt):.2f}", flush=True)


if __name__ == "__main__":
    main()
