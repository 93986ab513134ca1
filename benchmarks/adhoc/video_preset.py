"""Seconds and SAD per frame of the benchmark clip (bench_video's 30-frame
bar clip: render_clip depends on the clip's length) for solver option sets
given as JSON, one thread, frames given by the first argument
(comma-separated numbers below 30).  Each option set is applied
on top of pull's (pipeline.REAL_CAMERA_SOLVE); '{}' is pull itself, so
pass video.VIDEO_SOLVE explicitly to measure the video preset."""
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import numpy as np  # noqa: E402

import bench_video  # noqa: E402
from defocusmatte import metrics, pipeline, synth  # noqa: E402


def main():
    numbers = [int(n) for n in sys.argv[1].split(",")]
    camera = synth.Camera()
    rf, rb = camera.radii()
    frames = bench_video._clip(bench_video.BAR_FRAMES, camera)
    for arg in sys.argv[2:]:
        options = {"num_threads": 1, **json.loads(arg)}
        rows = []
        for n in numbers:
            frame = frames[n]
            t = time.perf_counter()
            result = pipeline.pull(*frame.sensors, rf=rf, rb=rb, options=pipeline.PullOptions(solve=options))
            rows.append((time.perf_counter() - t, result.solve.iterations, result.solve.cg_iterations,
                         metrics.sad(result.alpha, frame.scene.alpha)))
        r = np.array(rows)
        print(arg, "frames", numbers, "| mean s %.2f  iterations %.1f  CG %.0f  SAD %.4f" % tuple(r.mean(0)),
              "| SAD per frame", [round(x, 3) for x in r[:, 3]], flush=True)


if __name__ == "__main__":
    main()
