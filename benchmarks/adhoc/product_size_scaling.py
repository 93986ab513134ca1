"""Issue 16: whether the J^T J product is bound by memory.  The solver's rig (`bench_profile.
normal_product_setup`: the pinhole with its own blur 0.9 px, both focused sensors at r = 6.7) on random
scenes of growing size, one thread and all cores: the median milliseconds of one product and nanoseconds
per pixel.  Work per pixel is the same at every size; a time per pixel that grows once the planes outgrow the
caches says the product waits on memory.

    .venv/bin/python benchmarks/adhoc/product_size_scaling.py 80x60,160x120,320x240,640x480
"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from defocusmatte import model  # noqa: E402


def product_ms(width, height, threads, repeats=15, radius=6.7, pinhole_radius=0.9):
    rng = np.random.default_rng(0)
    m = model.Model([(0.0, pinhole_radius, 1.0), (0.0, radius, 1.0), (radius, 0.0, 1.0)], height, width,
                    num_threads=threads)
    m.set_scene(rng.random((height, width), dtype=np.float32), rng.random((height, width, 3), dtype=np.float32),
                rng.random((height, width, 3), dtype=np.float32))
    v = (rng.random((height, width), dtype=np.float32), rng.random((height, width, 3), dtype=np.float32),
         rng.random((height, width, 3), dtype=np.float32))
    m.normal_times(*v)
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        m.normal_times(*v)
        seconds.append(time.perf_counter() - start)
    return 1000.0 * float(np.median(seconds))


def main(argv):
    for size in argv[0].split(","):
        width, height = (int(v) for v in size.split("x"))
        line = f"{width}x{height}:"
        for threads in (1, 0):
            ms = product_ms(width, height, threads)
            line += f" {'1 thread' if threads == 1 else 'all cores'} {ms:.2f} ms ({1e6 * ms / (width * height):.1f} ns/px)"
        print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
