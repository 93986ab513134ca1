"""Tuning scenes only (issues 15 / 19): where `pull --align` loses its matte on one noise draw of the
misregistered rig (`align_pixel_weights.misregistered_tuning_scene`: tuning scene K, noise draw DRAW), split by the
automatic trimap's label and the truth (frame SAD /1000 over unknown opaque / unknown background / unknown
mixed / known pixels), and the raw and shipped alpha over the unknown pixels whose truth is opaque (mean, and
how many lie under 0.9 and 0.98).  Run with the product's package, and with a patched one (a /tmp copy of
python/defocusmatte with a rebuilt core) to see where a solver change moves the error.

    .venv/bin/python benchmarks/adhoc/align_opaque_bias.py 7 0
    .venv/bin/python benchmarks/adhoc/align_opaque_bias.py 7 0 ideal

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import misregistered_tuning_scene  # noqa: E402
from defocusmatte import pipeline  # noqa: E402


def main(argv):
    k, d = int(argv[0]), int(argv[1])
    spec, scene, sensors, camera, faulty = misregistered_tuning_scene(k, d)
    if argv[2:] == ["ideal"]:
        result = pipeline.pull(*sensors, camera=camera.to_dict())
    else:
        result = pipeline.pull(*faulty, camera=camera.to_dict(), options=pipeline.PullOptions(align=True))
    gt, unknown = scene.alpha, result.trimap == 128
    opaque, background = gt > 0.98, gt < 0.02
    parts = {"unknown opaque": unknown & opaque, "unknown background": unknown & background,
             "unknown mixed": unknown & ~opaque & ~background, "known": ~unknown}
    print(f"{spec.label}, draw {d}{' (ideal rig)' if argv[2:] == ['ideal'] else ''}: {result.solve.iterations} LM steps, {result.solve.cg_iterations} CG iterations")
    for name, alpha in (("raw", result.raw_alpha), ("shipped", result.alpha)):
        error = np.abs(alpha - gt)
        split = ", ".join(f"{part} {error[mask].sum() / 1000:.3f}" for part, mask in parts.items())
        values = alpha[parts["unknown opaque"]]
        print(f"  {name}: SAD {error.sum() / 1000:.3f} ({split}); alpha over the {values.size} unknown opaque "
              f"pixels mean {values.mean():.3f}, under 0.9 {np.mean(values < 0.9):.1%}, under 0.98 "
              f"{np.mean(values < 0.98):.1%}")


if __name__ == "__main__":
    main(sys.argv[1:])
