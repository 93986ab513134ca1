"""Tuning scenes only (issue 19 §4): `untextured_regions.py` with the automatic trimap's untextured start
(`PullOptions.untextured_start`, geodesic by default) handed to the solver for the user's trimap as well
(`pull` gives it none there: 1/2).  Arguments as untextured_regions.py's.

    .venv/bin/python benchmarks/adhoc/user_trimap_start.py pull CACHE all '{"user_trimap":true}'

Never run on the validation split.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions  # noqa: E402
from defocusmatte import pipeline  # noqa: E402

pipeline.solver_untextured_start = (
    lambda images, tri, source, opts: pipeline.untextured_alpha_start(images[0], tri, opts.untextured_start))

if __name__ == "__main__":
    untextured_regions.main(sys.argv[1:])
