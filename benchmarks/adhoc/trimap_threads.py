"""Tuning scenes only (issue 16): the automatic trimap with its OpenCV work (the two colour mixtures, the
GrabCut runs) on one core and on all, per scene (untextured_regions.py's names; renders cached in CACHE):
whether the trimaps are identical, and report.json's trimap seconds each way.

    .venv/bin/python benchmarks/adhoc/trimap_threads.py CACHE t0,t1,t2,t3,t4,t5,t6,t7,t8,t9
    .venv/bin/python benchmarks/adhoc/trimap_threads.py --profile CACHE t0

``--profile``: instead, one core only, cProfile's seconds of the trimap's OpenCV calls (grabCut, trainEM)
and of the whole trimap, per scene.

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions  # noqa: E402
from defocusmatte import pipeline  # noqa: E402
from defocusmatte.video import executors  # noqa: E402


def profile(cache, names):
    import cProfile
    import pstats

    for name in names:
        label, sensors, camera, _, _ = untextured_regions.load(name, cache)
        real = executors.available_cores
        executors.available_cores = lambda: 1
        profiler = cProfile.Profile()
        try:
            profiler.enable()
            result = pipeline.pull(*sensors, camera=camera, options=pipeline.PullOptions(solve={"max_iterations": 0}))
            profiler.disable()
        finally:
            executors.available_cores = real
        stats = pstats.Stats(profiler).stats
        own = {}
        for (_, _, function), (calls, _, total, _, _) in stats.items():
            for wanted in ("grabCut", "trainEM"):
                if wanted in function:
                    own[wanted] = (own.get(wanted, (0, 0.0))[0] + calls, own.get(wanted, (0, 0.0))[1] + total)
        parts = ", ".join(f"{k} x{c} {t:.2f} s" for k, (c, t) in sorted(own.items()))
        print(f"{name:4s} {label:30s} trimap {result.seconds['trimap']:.2f} s: {parts}", flush=True)
    return 0


def main(argv):
    if argv and argv[0] == "--profile":
        return profile(argv[1], untextured_regions.scene_names(argv[2]))
    cache, names = argv[0], untextured_regions.scene_names(argv[1])
    os.makedirs(cache, exist_ok=True)
    real = executors.available_cores
    ratios = []
    for name in names:
        label, sensors, camera, _, _ = untextured_regions.load(name, cache)
        runs = []
        for cpus in (lambda: 1, real):
            executors.available_cores = cpus
            try:
                result = pipeline.pull(*sensors, camera=camera,
                                       options=pipeline.PullOptions(solve={"max_iterations": 0}))
            finally:
                executors.available_cores = real
            runs.append((result.trimap, result.seconds["trimap"]))
        ratios.append(runs[1][1] / runs[0][1])
        same = "identical" if np.array_equal(runs[0][0], runs[1][0]) else "DIFFERENT"
        print(f"{name:4s} {label:30s} {same}  trimap {runs[0][1]:.2f} s on one core, {runs[1][1]:.2f} s on all",
              flush=True)
    print(f"median time on all cores over one: {np.median(ratios):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
