"""Ad-hoc measurement quoted in the session notes; arguments: see the command lines in benchmarks/adhoc/README.md."""
import sys
import time
import json
import numpy as np
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import common
import defocusmatte as dm
from defocusmatte import solver, synth
H, W = int(sys.argv[3]), int(sys.argv[4]); r = float(sys.argv[2])
scene = synth.make_scene(sys.argv[1], H, W, seed=1)
alpha, fg, bg = scene.alpha, scene.foreground, scene.background
images = dm.simulate_sensors(alpha, fg, bg, r, r)
trimap = common.true_trimap(alpha, 4)
band = common.unknown_of(trimap)
for cfg in sys.argv[5:]:
    t = time.time()
    res = solver.solve(*images, trimap, r, r, json.loads(cfg))
    print(cfg, "band %.4f %.1fs it=%d cg=%d %s %s" % (np.abs(res.alpha - alpha)[band].mean(), time.time() - t, res.iterations, res.cg_iterations, res.termination[:60], res.level_paths))
