"""Issue 16: whether the J^T J product is bound by memory.  The solver's rig (`bench_profile.
normal_product_setup`: the pinhole with its own blur 0.9 px, both focused sensors at r = 6.7) on random
scenes of growing size, one thread and all cores: the median milliseconds of one product and nanoseconds
per pixel.  Work per pixel is the same at every size; a time per pixel that grows once the planes outgrow the
caches says the product waits on memory.

    .venv/bin/python benchmarks/adhoc/product_size_scaling.py 80x60,160x120,320x240,640x480
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from bench_profile import normal_product_ms  # noqa: E402


def main(argv):
    for size in argv[0].split(","):
        width, height = (int(v) for v in size.split("x"))
        line = f"{width}x{height}:"
        for threads in (1, 0):
            ms = normal_product_ms(width, height, repeats=15, num_threads=threads)
            line += f" {'1 thread' if threads == 1 else 'all cores'} {ms:.2f} ms ({1e6 * ms / (width * height):.1f} ns/px)"
        print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
