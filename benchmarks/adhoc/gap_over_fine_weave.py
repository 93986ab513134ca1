"""A gap between two opaque legs over a fine weave (issue 19 §4; a synthetic scene, no split).

The arch of tests/solver_scenes.py (`arch_over_fine_weave`: two flat legs and a bar over a two-tone weave,
r_F = r_B = 9 px, pinhole f/9.6 so that its own background blur, 1.48 px, leaves about a tenth of a 3.9 px
weave in I_P and none in I_F) with the gap
between the legs GAP px wide and the weave's period PERIOD px, 0.4 % noise.  Where the gap is narrower than
2 r_F no pixel of it is farther than r_F from a leg, so the trimap leaves it unknown and the solver's start
decides.  Per (gap, period):

- ``pull``: the gap's mean alpha, raw and shipped (truth 0), with the solver's 3 pyramid levels and with 1;
- the full-size solve (levels 1) from the solver's own start, from 1/2 in the gap (the start elsewhere), and
  from the truth: the gap's alpha and the final cost, to tell a start that leads to a worse local minimum
  from a model that prefers the wrong answer.

    .venv/bin/python benchmarks/adhoc/gap_over_fine_weave.py 16,24,40 3.9,3.4
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))

from solver_scenes import arch_over_fine_weave  # noqa: E402

from defocusmatte import metrics, pipeline, solver  # noqa: E402


def arch(gap_width, period):
    """(alpha, sensors, CAMERA.json dict, gap mask) of the arch at 0.4 % noise."""
    alpha, sensors, camera, gap = arch_over_fine_weave(0.004, gap_width, period)
    return alpha, [np.ascontiguousarray(s, np.float32) for s in sensors], camera.to_dict(), gap


def main(argv):
    gaps = [int(g) for g in argv[0].split(",")]
    periods = [float(p) for p in argv[1].split(",")]
    for gap_width in gaps:
        for period in periods:
            alpha, sensors, camera, gap = arch(gap_width, period)
            line = f"gap {gap_width:3d} px, period {period:.2f} px |"
            trimaps = {}
            for levels in (3, 1):
                pulled = pipeline.pull(*sensors, camera=camera, options=pipeline.PullOptions(solve={"levels": levels}))
                trimaps[levels] = pulled.trimap
                line += (f" pull levels {levels}: gap alpha raw {pulled.raw_alpha[gap].mean():.3f}"
                         f" shipped {pulled.alpha[gap].mean():.3f} |")
            tri = trimaps[3]  # (the trimap does not depend on the levels)
            line += f" gap unknown {np.mean(tri[gap] == 128):.2f} |"
            rf, rb = pipeline.radii_from_camera(camera)
            options = pipeline.real_camera_solve_options(None, camera)
            untextured = pipeline.solver_untextured_start(sensors, tri, "auto", pipeline.PullOptions())
            start = solver.solve(*sensors, tri, rf, rb, {**options, "max_iterations": 0, "levels": 1},
                                 untextured_alpha=untextured)
            line += f" start there {start.alpha[gap].mean():.3f} |"
            for tag, first in (("own start", start.alpha), ("1/2 in gap", np.where(gap, 0.5, start.alpha)),
                               ("truth", alpha)):
                first = np.where(tri == 128, first, start.alpha).astype(np.float32)
                solved = solver.solve(*sensors, tri, rf, rb, options,
                                      initial=(first, start.foreground, start.background))
                line += (f" from {tag}: gap {solved.alpha[gap].mean():.3f} cost"
                         f" {sum(solved.final_costs.values()):.4f} SAD {metrics.sad(solved.alpha, alpha):.3f} |")
            print(line, flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
