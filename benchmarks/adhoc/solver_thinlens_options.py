"""The solver section's ray-traced scenes (bench_solver._scene at 320x240, thin-lens camera
for r = 6.7, mild noise, true band trimap), solved with pull's camera options plus the JSON
overrides given; prints the frame SAD.  Arguments: kind background seed JSON..."""
import sys
import json
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))
import common
import bench_solver
from defocusmatte import pipeline, solver, metrics
rf, rb, camera = common.camera_radii_for(6.7)
kind, background, seed = sys.argv[1], sys.argv[2], int(sys.argv[3])
scene = bench_solver._scene(kind, 240, 320, background=background)
sensors = common.mild_noise(common.render_thin_lens(scene, camera, seed=seed), seed=seed)
trimap = common.true_trimap(scene.alpha, 4)
for arg in sys.argv[4:]:
    opts = pipeline.real_camera_solve_options({"pinhole_bg_radius": float(camera.pinhole_background_radius()), "num_threads": 1, **json.loads(arg)})
    r = solver.solve(*sensors, trimap, rf, rb, opts)
    print(kind, background, arg, "SAD %.3f" % metrics.sad(r.alpha, scene.alpha), r.iterations, flush=True)
