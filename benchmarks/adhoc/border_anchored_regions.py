"""Tuning scenes only (issue 19 §3): the colour segmentation's background regions that hold no definite
background and are kept only because they reach the frame border (`segmentation._segment_undecided`'s
anchor), and whether their own cues could tell background from foreground.  Per such region (30 px or
more): its size, the share of it whose truth is foreground, the ratio of its I_P - I_B energy to its
I_P - I_F energy (summed over the region), the share of it where the fg cue f exceeds fg_snr, and the mean
of the high-pass cue hf.

``CACHE SCENES``: untextured_regions.py's scenes, the ideal rig.  ``draw K D``: tuning scene K's
misregistered rig of noise draw D (align_noise_draws.py), after `pull --align`'s registration.

    .venv/bin/python benchmarks/adhoc/border_anchored_regions.py /tmp/ur all+fine
    .venv/bin/python benchmarks/adhoc/border_anchored_regions.py draw 0 1

Never run on the validation split.
"""
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from defocusmatte import pipeline  # noqa: E402
from defocusmatte.trimap import robust  # noqa: E402

_captured = {}


def _capture():
    segment, cues = robust._segment_undecided, robust._cues

    def segment_and_keep(P, tri, silent, r, opts, *args):
        out = segment(P, tri, silent, r, opts, *args)
        _captured.update(before=tri.copy(), after=out.copy(), opts=opts)
        return out

    def cues_and_keep(*args, **kwargs):
        _captured["cues"] = cues(*args, **kwargs)
        return _captured["cues"]

    robust._segment_undecided, robust._cues = segment_and_keep, cues_and_keep


def report(name, truth):
    c, before, after, opts = _captured["cues"], _captured["before"], _captured["after"], _captured["opts"]
    count, labels = cv2.connectedComponents((after == 0).astype(np.uint8), connectivity=8)
    for k in range(1, count):
        region = labels == k
        if np.any(region & (before == 0)) or region.sum() < 30:
            continue
        ratio = c.raw_fg[region].sum() / max(c.raw_bg[region].sum(), 1e-30)
        print(f"{name:6s} region {region.sum():6d} px, truth foreground {np.mean(truth[region] > 0.5):.2f}, "
              f"I_P - I_B over I_P - I_F {ratio:5.2f}, f > fg_snr {np.mean(c.f[region] > opts.fg_snr):.2f}, "
              f"hf mean {c.hf[region].mean():.2f}", flush=True)


def main(argv):
    _capture()
    if argv[0] == "draw":
        import align_noise_draws
        import common
        import validation_split
        from bench_validation import _render

        spec = validation_split.scene_specs("tuning")[int(argv[1])]
        scene, _ = validation_split.build_scene(spec)
        _, camera = _render(scene, spec)
        ideal = common.render_thin_lens(scene, camera, seed=spec.seed)
        _, faulty = align_noise_draws.draw(spec, ideal, spec.seed + int(argv[2]))
        cam = camera.to_dict()
        rf, rb = pipeline.radii_from_camera(cam)
        opts = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, cam))
        images, registration, valid = pipeline.registered_images(faulty, rf, rb, cam, True)
        pipeline.automatic_trimap(images, rf, rb, opts, valid, registration)
        report(f"t{argv[1]}-d{argv[2]}", scene.alpha)
        return
    import untextured_regions as ur

    for name in ur.scene_names(argv[1]):
        _, sensors, camera, truth, _ = ur.load(name, argv[0])
        ur.automatic_trimap(sensors, camera, {})
        report(name, truth)


if __name__ == "__main__":
    main(sys.argv[1:])
