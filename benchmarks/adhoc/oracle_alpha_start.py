"""Tuning scenes only (issue 19 §4): does alpha's start decide over a
texture-less background?  On one scene's automatic trimap (from
post_levels_tuning.py's cache), the solve as pull does it, the solver's own
start, and the solve from that start with alpha = 0 on the unknown pixels
whose ground truth is background (an oracle), with and without seeding every
level; frame SAD /1000 per class of unknown pixel (bg / fg / mixed).

    .venv/bin/python benchmarks/adhoc/oracle_alpha_start.py x36 [CACHE_DIR]

Never run on the validation split.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402
import post_levels_tuning  # noqa: E402
import pull_options_tuning as tuning  # noqa: E402
from defocusmatte import pipeline, solver  # noqa: E402
name = sys.argv[1]
label, sensors, camera, gt, user = tuning.load(name)
a = post_levels_tuning.scene_arrays(name, sys.argv[2] if len(sys.argv) > 2 else "/tmp/post_levels")
tri = a['auto_trimap']
rf, rb = pipeline.radii_from_camera(camera)
u = tri == 128
cats = {'bg': (gt < 0.02) & u, 'fg': (gt > 0.98) & u, 'mix': (gt >= 0.02) & (gt <= 0.98) & u}
opts = pipeline.real_camera_solve_options(None, camera)
def show(tag, r):
    e = np.abs(r.alpha - gt)
    print(tag, f"it {r.iterations}", " ".join(f"{k} {e[m].sum()/1000:5.2f} (mean {e[m].mean():.3f})" for k, m in cats.items()), f"total {e.sum()/1000:5.2f}", flush=True)
plain = solver.solve(*sensors, tri, rf, rb, opts); show("plain", plain)
start = solver.solve(*sensors, tri, rf, rb, dict(opts, max_iterations=0, levels=1))
show("start only", start)
a0 = start.alpha.copy(); a0[cats['bg']] = 0.0
o2 = solver.make_options(opts); o2.start_at_every_level = True
r = solver.solve(*sensors, tri, rf, rb, o2, initial=(a0, start.foreground, start.background)); show("oracle bg=0 start, every level", r)
o3 = solver.make_options(opts)
r = solver.solve(*sensors, tri, rf, rb, o3, initial=(a0, start.foreground, start.background)); show("oracle bg=0 start, full size only", r)
r = solver.solve(*sensors, tri, rf, rb, o3, initial=(start.alpha, start.foreground, start.background)); show("own start, full size only", r)
