"""Tuning split only (issue 19 §4): how much of `pull`'s raw error is the sensors' noise.

Per scene (untextured_regions.py's names; renders cached in CACHE): `pull` with its automatic trimap on the
scene as rendered (noise included), then, given that same trimap, on the scene ray-traced again without
noise, and on the filter model's own images of it (`model.simulate_sensors`, an ideal pinhole).  Prints the
raw frame SAD (/1000) of each and its part over the unknown pixels whose truth is clear (alpha_gt = 0).

    .venv/bin/python benchmarks/adhoc/noise_free_twin.py CACHE x9

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import common  # noqa: E402
import untextured_regions  # noqa: E402
import validation_split  # noqa: E402
from defocusmatte import metrics, model, pipeline  # noqa: E402


def main(argv):
    cache, names = argv[0], untextured_regions.scene_names(argv[1])
    for name in names:
        label, sensors, camera, gt, _ = untextured_regions.load(name, cache)
        spec = untextured_regions.scene_spec(name)
        scene, _ = validation_split.build_scene(spec)
        clean = tuple(np.ascontiguousarray(s, np.float32)
                      for s in common.render_thin_lens(scene, spec.camera(), seed=spec.seed))
        rf, rb = pipeline.radii_from_camera(camera)
        own = model.simulate_sensors(np.float32(scene.alpha), np.float32(scene.foreground),
                                     np.float32(scene.background), rf, rb)
        noisy = pipeline.pull(*sensors, camera=camera)
        tri = noisy.trimap
        clear = (tri == 128) & (gt == 0)

        def line(tag, alpha):
            return f"{tag} raw {metrics.sad(alpha, gt):.3f} (clear {np.abs(alpha - gt)[clear].sum() / 1000:.3f})"
        parts = [line("noisy", noisy.raw_alpha),
                 line("noise-free", pipeline.pull(*clean, camera=camera, trimap=tri).raw_alpha),
                 line("own model", pipeline.pull(*own, camera=dict(camera, pinhole_fnumber=1e6), trimap=tri).raw_alpha)]
        print(f"{name:4s} {label:30s} " + " | ".join(parts), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
