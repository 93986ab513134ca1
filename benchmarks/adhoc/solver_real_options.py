"""Ad-hoc measurement quoted in the session notes; arguments: see the command lines in benchmarks/adhoc/README.md."""
import sys
import time
import json
sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parents[1]))
import alphamatting
import peers
from defocusmatte import solver, synth, metrics
name = sys.argv[1]; size = (int(sys.argv[2]), int(sys.argv[3]))
sc = alphamatting.load_scene(name, size=size)
bgimg = alphamatting.background("coffee", size=size)
scene = synth.Scene(name, sc.alpha_gt, sc.foreground, bgimg)
cam = synth.camera_for_radius(6.7)
sensors = synth.render_thin_lens(scene, cam, samples=synth.samples_for_radius(6.7), seed=0)
sensors = synth.degrade(sensors, synth.DegradeOptions(shot_noise=0.01, read_noise=0.0025), seed=1)
rf, rb = cam.radii()
print("pinhole bg radius", cam.pinhole_background_radius())
tri = sc.trimap; unk = (tri != 0) & (tri != 255)
a_cf, t = peers.closed_form(sensors[0], tri)
print("closed_form SAD %.3f" % metrics.sad(a_cf, sc.alpha_gt, unk))
for cfg in sys.argv[4:]:
    cfg = json.loads(cfg.replace("RP", str(cam.pinhole_background_radius())))
    t = time.time(); res = solver.solve(*sensors, tri, rf, rb, cfg)
    print(cfg, "SAD %.3f  %.1fs it=%d" % (metrics.sad(res.alpha, sc.alpha_gt, unk), time.time() - t, res.iterations))
