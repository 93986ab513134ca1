"""Frame SAD (/1000) of closed-form matting with the user trimap (Trimap1)
and with the true band trimap on the six alphamatting mattes of the tuning
set of trimap_search.py: the peer the pull bar compares with, on scenes kept
apart from the benchmark.  One line: per-scene SAD and the mean, per trimap."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import numpy as np  # noqa: E402

import alphamatting
import common
import peers
import trimap_search  # noqa: E402
from defocusmatte import metrics  # noqa: E402


def main():
    scenes, _, _, _ = trimap_search.tuning_set()
    out = {}
    for key in ("user", "band"):
        sads = []
        for name, (sensors, alpha) in zip(alphamatting.SCENES, scenes):
            tri = (alphamatting.load_scene(name, trimap_search.SIZE).trimap if key == "user"
                   else common.true_trimap(alpha, 4))
            sads.append(metrics.sad(peers.closed_form(sensors[0], tri)[0], alpha))
        out[key] = {"sad": [round(s, 4) for s in sads], "mean_mattes": round(float(np.mean(sads)), 4)}
    print(json.dumps({"closed_form": out}), flush=True)


if __name__ == "__main__":
    main()
