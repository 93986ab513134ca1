"""Issue 16: a loop of J^T J products (`Model.normal_times`) for a profiler to read, nothing else.

The solver's rig at 320x240: the pinhole with its own background blur 0.9 px, both focused sensors at r = 6.7;
random scene and direction (`bench_profile.normal_product_setup`); 400 products.  With a build that keeps its symbols:

    .venv/bin/pip install -q --no-build-isolation -Cbuild-dir=build/prof -Ccmake.build-type=RelWithDebInfo \\
        -Ccmake.define.CMAKE_INTERPROCEDURAL_OPTIMIZATION=OFF -e .
    perf record -g -o /tmp/perf.data .venv/bin/python benchmarks/adhoc/normal_product_loop.py
    perf report -i /tmp/perf.data --no-children --sort symbol
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from bench_profile import normal_product_setup  # noqa: E402


def main(products=400):
    m, v = normal_product_setup()
    for _ in range(products):
        m.normal_times(*v)


if __name__ == "__main__":
    main()
