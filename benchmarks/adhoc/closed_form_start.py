"""Tuning split only: does a closed-form start (matting Laplacian on the
pinhole image, with the automatic trimap) help `pull`'s solve where the
background is smooth?  Prints per scene the raw frame SAD of: the solve as
`pull` does it, the closed-form alpha alone, and the solve started from it.

    .venv/bin/python benchmarks/adhoc/closed_form_start.py [SCENE_INDEX ...]
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import bench_validation as bv  # noqa: E402
import validation_split as split_module  # noqa: E402
from defocusmatte import io, metrics, pipeline, solver, trimap as trimap_module  # noqa: E402


def closed_form_start(pinhole, trimap):
    import pymatting
    image = np.clip(io.linear_to_srgb(pinhole), 0, 1).astype(np.float64)
    t = np.where(trimap == 255, 1.0, np.where(trimap == 0, 0.0, 0.5))
    alpha = np.clip(pymatting.estimate_alpha_cf(image, t), 0, 1)
    fg, bg = pymatting.estimate_foreground_ml(image, alpha, return_background=True)
    lin = lambda x: io.srgb_to_linear(np.clip(x, 0, 1))  # noqa: E731
    return alpha.astype(np.float32), lin(fg), lin(bg)


def main(indices):
    specs = split_module.scene_specs("tuning")
    for k in indices or range(len(specs)):
        spec = specs[k]
        scene, _ = split_module.build_scene(spec)
        sensors, camera = bv._render(scene, spec)
        cam = camera.to_dict()
        rf, rb = pipeline.radii_from_camera(cam)
        options = pipeline.real_camera_solve_options(None, cam)
        tri = trimap_module.trimap_from_defocus(*sensors, rf, rb, pipeline.trimap_options_for(None, options))
        gt = scene.alpha
        t0 = time.perf_counter()
        plain = solver.solve(*sensors, tri, rf, rb, options)
        t1 = time.perf_counter()
        line = (f"{k} {spec.label:32s} unknown {np.mean(tri == 128):.2f} fg {np.mean(tri == 255):.2f} "
                f"bg {np.mean(tri == 0):.2f}  plain {metrics.sad(plain.alpha, gt):7.3f} ({t1 - t0:4.0f} s)")
        try:
            start = closed_form_start(sensors[0], tri)
        except ValueError as e:  # the trimap lacks a known layer
            print(line + f"  closed form: {e}", flush=True)
            continue
        t2 = time.perf_counter()
        started = solver.solve(*sensors, tri, rf, rb, options, initial=start)
        t3 = time.perf_counter()
        print(line + f"  closed form {metrics.sad(start[0], gt):7.3f} ({t2 - t1:3.0f} s)  "
              f"cf start {metrics.sad(started.alpha, gt):7.3f} ({t3 - t2:4.0f} s)", flush=True)


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]])
