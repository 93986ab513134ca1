"""Issue 16: a loop of J^T J products (`Model.normal_times`) for a profiler to read, nothing else.

The solver's rig at 320x240: the pinhole with its own background blur 0.9 px, both focused sensors at r = 6.7;
random scene and direction; 400 products.  With a build that keeps its symbols:

    .venv/bin/pip install -q --no-build-isolation -Cbuild-dir=build/prof -Ccmake.build-type=RelWithDebInfo \\
        -Ccmake.define.CMAKE_INTERPROCEDURAL_OPTIMIZATION=OFF -e .
    perf record -g -o /tmp/perf.data .venv/bin/python benchmarks/adhoc/normal_product_loop.py
    perf report -i /tmp/perf.data --no-children --sort symbol
"""
import numpy as np

from defocusmatte import model


def main(height=240, width=320, radius=6.7, pinhole_radius=0.9, products=400):
    rng = np.random.default_rng(0)
    m = model.Model([(0.0, pinhole_radius, 1.0), (0.0, radius, 1.0), (radius, 0.0, 1.0)], height, width)
    m.set_scene(rng.random((height, width), dtype=np.float32), rng.random((height, width, 3), dtype=np.float32),
                rng.random((height, width, 3), dtype=np.float32))
    v = (rng.random((height, width), dtype=np.float32), rng.random((height, width, 3), dtype=np.float32),
         rng.random((height, width, 3), dtype=np.float32))
    for _ in range(products):
        m.normal_times(*v)


if __name__ == "__main__":
    main()
