"""Tuning scenes only (issue 16): one `pull` of a tuning scene with its CAMERA.json and automatic trimap, for a
profiler to watch, e.g. with an unstripped build (pybind11 strips Release builds):

    .venv/bin/pip install -q --no-build-isolation -Cbuild-dir=build/prof -Ccmake.build-type=RelWithDebInfo \\
        "-Ccmake.define.CMAKE_CXX_FLAGS_RELWITHDEBINFO=-O3 -g -DNDEBUG" -Cinstall.strip=false -e .
    perf record -g -o /tmp/pull.perf .venv/bin/python benchmarks/adhoc/profile_pull.py CACHE t0
    perf report -i /tmp/pull.perf --no-children --sort sym -g none

Prints the pull's wall seconds, LM steps and CG iterations.  CACHE and the scene name as in
untextured_regions.py.
"""
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions as ur  # noqa: E402
from defocusmatte import pipeline  # noqa: E402


def main(argv):
    _, sensors, camera, _, _ = ur.load(argv[1], argv[0])
    start = time.perf_counter()
    result = pipeline.pull(*sensors, camera=camera)
    print(f"pull {time.perf_counter() - start:.2f} s, {result.solve.iterations} LM steps, "
          f"{result.solve.cg_iterations} CG iterations")


if __name__ == "__main__":
    main(sys.argv[1:])
