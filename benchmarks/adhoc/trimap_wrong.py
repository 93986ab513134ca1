"""Where one scene's automatic trimap is wrong: for a scene set of
trimap_scenes.py (bench|tuning|holdout), a scene name (GT01 ... GT16, noise,
hair) and TrimapOptions as JSON (default {}), the wrong pixels called
foreground (alpha_gt < 0.95) and background (alpha_gt > 0.05): how many, their
alpha_gt (10/50/90th percentiles), their distance to the unknown region
(median, max), and the windowed cues there against the correctly called
pixels of the same class (median |I_P - I_F|^2, the background cue, and
|I_P - I_B (x) disk(r_p)|^2, the foreground cue; Gaussian window sigma 2).  The camera's
pinhole blur is passed on as `pull` does."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import numpy as np  # noqa: E402
from scipy import ndimage  # noqa: E402

import trimap_search  # noqa: E402
from defocusmatte import metrics  # noqa: E402
from defocusmatte import trimap as T  # noqa: E402


def main():
    scenes, rf, rb, camera = trimap_search.SETS[sys.argv[1]]()
    sensors, alpha = scenes[trimap_search.SCENE_NAMES.index(sys.argv[2])]
    alpha = metrics._as_alpha(alpha, "alpha_gt")
    options = trimap_search.trimap_options(camera, json.loads(sys.argv[3] if len(sys.argv) > 3 else "{}"))
    tri = T.trimap_from_defocus(*sensors, rf, rb, options)
    P, F, B = (np.asarray(s, np.float64) for s in sensors)
    B_as_pinhole = T._disk(B, options.pinhole_bg_radius) if options.pinhole_bg_radius else B  # as the fg cue
    cues = {"bg cue": T._blur(T._sq(P - F), 2.0), "fg cue": T._blur(T._sq(P - B_as_pinhole), 2.0)}
    to_unknown = ndimage.distance_transform_edt(tri != T.UNKNOWN)
    for label, code, wrong_alpha in (("foreground", T.FOREGROUND, alpha < 0.95), ("background", T.BACKGROUND, alpha > 0.05)):
        called = tri == code
        wrong, right = called & wrong_alpha, called & ~wrong_alpha
        line = f"{label}: {np.count_nonzero(wrong)} wrong of {np.count_nonzero(called)}"
        if wrong.any():
            p10, p50, p90 = np.percentile(alpha[wrong], [10, 50, 90])
            line += (f" | alpha {p10:.3f} / {p50:.3f} / {p90:.3f} | to unknown {np.median(to_unknown[wrong]):.1f} / "
                     f"{to_unknown[wrong].max():.1f} px")
            for name, cue in cues.items():
                line += f" | {name} wrong {np.median(cue[wrong]):.2e}, right {np.median(cue[right]):.2e}"
        print(line)


if __name__ == "__main__":
    main()
