"""The solver on the filter model's own noise-free scenes (tests/test_solver.py's own_data, true trimap) for
seeds 1-6: per option set given as JSON, the mean |alpha - gt| over the unknown band, the final / initial cost
and the CG iterations.  Shows how much one seed's figure says (session 22: the spread behind the medians of
test_recovers_alpha_on_own_data).

    .venv/bin/python benchmarks/adhoc/cg_tolerance_seeds.py hair 3 '{}' '{"cg_tolerance":1e-4}'
"""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))
import numpy as np  # noqa: E402
import test_solver  # noqa: E402

from defocusmatte import solver  # noqa: E402

kind, r = sys.argv[1], float(sys.argv[2])
cfgs = sys.argv[3:]
for seed in range(1, 7):
    scene, images, trimap, band = test_solver.own_data(kind, r, seed=seed)
    out = []
    for cfg in cfgs:
        res = solver.solve(*images, trimap, r, r, json.loads(cfg))
        reduction = sum(res.final_costs.values()) / sum(res.initial_costs.values())
        out.append("%s: %.4f cost x %.1e (%d cg)" % (cfg, np.abs(res.alpha - scene.alpha)[band].mean(), reduction,
                                                     res.cg_iterations))
    print(seed, " | ".join(out), flush=True)
