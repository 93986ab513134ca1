"""The automatic trimap on the video benchmark's noise-free clip (bench_video's
first frames, filter renderer), for TrimapOptions given as JSON: per option
set, the mean over the frames of the share of wrong pixels among those called
background (alpha_gt > 0.05), of wrong known pixels, and the share of the true
background (alpha_gt = 0) called background.  The camera's pinhole blur is
passed on as `pull` does.  Arguments: number of frames, then JSON objects."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import numpy as np  # noqa: E402

import bench_video
import trimap_search  # noqa: E402
from defocusmatte import metrics, synth  # noqa: E402
from defocusmatte import trimap as T  # noqa: E402


def main():
    camera = synth.Camera()
    rf, rb = camera.radii()
    frames = bench_video._clip(int(sys.argv[1]), camera)
    for arg in sys.argv[2:]:
        options = trimap_search.trimap_options(camera, json.loads(arg))
        rows = []
        for frame in frames:
            alpha = frame.scene.alpha
            tri = T.trimap_from_defocus(*frame.sensors, rf, rb, options)
            errors = metrics.trimap_errors(tri, alpha)
            rows.append((100 * errors["bg_wrong"], 100 * errors["known_wrong"],
                         100 * np.count_nonzero((tri == T.BACKGROUND) & (alpha <= 0)) / np.count_nonzero(alpha <= 0)))
        bg_wrong, known_wrong, covered = np.mean(rows, axis=0)
        print(f"{arg} | bg wrong {bg_wrong:.2f} % | known wrong {known_wrong:.2f} % | true background called background {covered:.1f} %",
              flush=True)


if __name__ == "__main__":
    main()
