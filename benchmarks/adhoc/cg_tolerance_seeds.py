"""Ad-hoc measurement quoted in the session notes; arguments: see the command lines in benchmarks/adhoc/README.md."""
import sys
import json
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))
import numpy as np
import test_solver
from defocusmatte import solver, synth, simulate_sensors
kind, r = sys.argv[1], float(sys.argv[2])
cfgs = sys.argv[3:]
for seed in range(1, 7):
    scene = synth.make_scene(kind, *test_solver.SIZE, seed=seed)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, r, r)
    trimap, band = test_solver.true_trimap(scene.alpha)
    out = []
    for cfg in cfgs:
        res = solver.solve(*images, trimap, r, r, json.loads(cfg))
        out.append("%s: %.4f (%d cg)" % (cfg, np.abs(res.alpha - scene.alpha)[band].mean(), res.cg_iterations))
    print(seed, " | ".join(out), flush=True)
