"""Per-scene errors of the automatic trimap for TrimapOptions given as JSON,
on the quality benchmark's scenes ("bench": the six alphamatting mattes and
the two procedural scenes as bench_quality renders them), on the tuning
set of trimap_search.py ("tuning") or on its hold-out set ("holdout").  One line per option set: the share of
wrong known pixels (%) and the unknown share (%) per scene, then the mean and
worst wrong share and the mean unknown share over the six mattes.  The
camera's pinhole blur of the background is passed on as `pull` does
(``{"pinhole_bg_radius": 0}`` in the options turns that off).
Arguments: bench|tuning|holdout, then one JSON object per option set."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import numpy as np  # noqa: E402

import trimap_search  # noqa: E402
from defocusmatte import metrics  # noqa: E402
from defocusmatte import trimap as T  # noqa: E402


def main():
    scenes, rf, rb, camera = trimap_search.SETS[sys.argv[1]]()
    for arg in sys.argv[2:]:
        options = trimap_search.trimap_options(camera, json.loads(arg))
        rows = []
        for sensors, alpha in scenes:
            errors = metrics.trimap_errors(T.trimap_from_defocus(*sensors, rf, rb, options), alpha)
            rows.append((100 * errors["known_wrong"], 100 * errors["unknown_share"]))
        r = np.array(rows)
        print(sys.argv[1], arg, "| wrong known %:", " ".join(f"{n} {w:.2f}" for n, w in zip(trimap_search.SCENE_NAMES, r[:, 0])),
              "| unknown %:", " ".join(f"{u:.0f}" for u in r[:, 1]),
              "| mattes: mean %.2f worst %.2f unknown %.1f" % (r[:6, 0].mean(), r[:6, 0].max(), r[:6, 1].mean()),
              flush=True)


if __name__ == "__main__":
    main()
