"""Ad-hoc measurement quoted in the session notes; arguments: see the command lines in benchmarks/adhoc/README.md."""
import sys
import time
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import common
import alphamatting
import bench_quality
from defocusmatte import synth, pipeline, metrics
size = (int(sys.argv[1]), int(sys.argv[2]))
rf, rb, camera = common.camera_radii_for(6.7)
copts = {"pinhole_bg_radius": float(camera.pinhole_background_radius())}
for index, name in enumerate(alphamatting.SCENES[:int(sys.argv[3])]):
    loaded = alphamatting.load_scene(name, size)
    backdrop = alphamatting.BACKGROUNDS[index % len(alphamatting.BACKGROUNDS)]
    scene = synth.Scene(name, loaded.alpha_gt, loaded.foreground, alphamatting.background(backdrop, size))
    sensors, _ = bench_quality._render(scene, camera, rf, rb, seed=index)
    out = []
    for second in (False, True):
        t = time.perf_counter()
        res = pipeline.pull(*sensors, rf=rf, rb=rb, options=pipeline.PullOptions(solve=dict(copts), second_pass=second))
        out.append("second=%s SAD %.3f unk %.2f %.1fs" % (second, metrics.sad(res.alpha, loaded.alpha_gt), (res.trimap == 128).mean(), time.perf_counter() - t))
    print(name, " | ".join(out), flush=True)
