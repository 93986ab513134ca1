"""Frame SAD of `pull` (automatic trimap, post-processed) on the tuning set of
trimap_search.py (the alphamatting mattes over other backgrounds and noise
seeds than the quality benchmark's, and the two procedural scenes), for the
option sets given as JSON: {"trimap": {...TrimapOptions}, "solve": {...},
"post": [{...PostOptions}, ...]} (each post variant re-runs only the
post-processing on the same solve).  One line per (option set, post variant):
per-scene frame SAD (/1000), the mean over the six mattes, noise and hair.
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import numpy as np  # noqa: E402

import trimap_search  # noqa: E402
from defocusmatte import metrics, pipeline, post  # noqa: E402
from defocusmatte import trimap as T  # noqa: E402


def main():
    scenes, rf, rb, camera = trimap_search.tuning_set()
    # as the quality benchmark's pull: the camera's pinhole blur of the background
    camera_solve = {"pinhole_bg_radius": float(camera.pinhole_background_radius())}
    for arg in sys.argv[1:]:
        spec = json.loads(arg)
        solves = []
        for sensors, alpha in scenes:
            opts = pipeline.PullOptions(trimap=T.TrimapOptions(**spec.get("trimap", {})),
                                        solve={**camera_solve, **spec.get("solve", {})}, post_process=False)
            solves.append((pipeline.pull(*sensors, rf=rf, rb=rb, options=opts), alpha))
        for variant in spec.get("post", [{}]):
            sads = [metrics.sad(post.post_process(res.raw_alpha, res.trimap, post.PostOptions(**variant),
                                                  radius=max(rf, rb)), alpha) for res, alpha in solves]
            print(json.dumps({"options": spec, "post": variant, "sad": [round(s, 4) for s in sads],
                              "mean_mattes": round(float(np.mean(sads[:6])), 4), "noise": round(sads[6], 4),
                              "hair": round(sads[7], 4)}), flush=True)


if __name__ == "__main__":
    main()
