"""Ad-hoc measurement quoted in the session notes; arguments: see the command lines in benchmarks/adhoc/README.md."""
import sys
import time
import json
sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parents[1]))
import alphamatting
from defocusmatte import pipeline, synth, metrics
name = sys.argv[1]; size = (int(sys.argv[2]), int(sys.argv[3]))
sc = alphamatting.load_scene(name, size=size)
scene = synth.Scene(name, sc.alpha_gt, sc.foreground, alphamatting.background("coffee", size=size))
cam = synth.camera_for_radius(6.7)
sensors = synth.render_thin_lens(scene, cam, samples=synth.samples_for_radius(6.7), seed=0)
sensors = synth.degrade(sensors, synth.DegradeOptions(shot_noise=0.01, read_noise=0.0025), seed=1)
for cfg in sys.argv[4:]:
    t = time.time()
    r = pipeline.pull(*sensors, camera=cam.to_dict(), options=pipeline.PullOptions(solve=json.loads(cfg)))
    print(name, cfg, "frame SAD %.3f raw %.3f  %.1fs" % (metrics.sad(r.alpha, sc.alpha_gt), metrics.sad(r.raw_alpha, sc.alpha_gt), time.time() - t))
