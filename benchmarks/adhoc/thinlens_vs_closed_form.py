"""Ad-hoc measurement quoted in the session notes; arguments: see the command lines in benchmarks/adhoc/README.md."""
import sys
import time
import json
sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parents[1]))
import numpy as np
import cv2
import peers
from defocusmatte import solver, synth, metrics
kind = sys.argv[1]
sc = synth.make_scene(kind, 120, 160, seed=1)
cam = synth.camera_for_radius(6.7)
sensors = synth.render_thin_lens(sc, cam, samples=synth.samples_for_radius(6.7), seed=0)
sensors = synth.degrade(sensors, synth.DegradeOptions(shot_noise=0.01, read_noise=0.0025), seed=1)
rf, rb = cam.radii(); rp = cam.pinhole_background_radius()
a = sc.alpha
mixed = (a > 0.004) & (a < 0.996)
band = cv2.dilate(mixed.astype(np.uint8), np.ones((9, 9), np.uint8)) > 0
tri = np.where(band, 128, np.where(a > 0.5, 255, 0)).astype(np.uint8)
a_cf, _ = peers.closed_form(sensors[0], tri)
print(kind, "closed_form SAD %.3f" % metrics.sad(a_cf, a, band))
for cfg in sys.argv[2:]:
    cfg = json.loads(cfg.replace("RP", str(rp)))
    t = time.time(); res = solver.solve(*sensors, tri, rf, rb, cfg)
    print(cfg, "SAD %.3f  %.1fs" % (metrics.sad(res.alpha, a, band), time.time() - t))
