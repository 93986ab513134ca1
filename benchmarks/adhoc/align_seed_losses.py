"""Tuning scenes only (issue 15): which test of the robust trimap's foreground seeds loses the registered rig
its opaque foreground.  Per scene (align_ratio.py's keys), the ideal rig's automatic trimap and the
misregistered rig's after `pull --align`'s registration (camera given), over the opaque pixels (alpha_gt >=
0.99) of the registered frame's interior: how many are definite foreground and foreground seeds in each;
then, per rig, over the seeds the registered rig lost, the share passing each test of `robust._seeds` (the
cues: f > fg_snr, hf > hf_snr, no bg cue; I_P sharper than I_B; the translucency test, whose typical bg cue
is the median over all seeds, and its wide-window mean there).

    .venv/bin/python benchmarks/adhoc/align_seed_losses.py 7,0

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import misregistered_scenes  # noqa: E402
from defocusmatte import pipeline  # noqa: E402
from defocusmatte.trimap import robust  # noqa: E402
from defocusmatte.trimap.helpers import _blur, _highpass, _sq, distance_to  # noqa: E402


def seed_tests(c, opts):
    """(the cue test, the sharpness test, the translucency test, its typical bg cue, its wide means) of
    `robust._seeds`, each as a mask over the frame."""
    cue = (c.f > opts.fg_snr) & (c.hf > opts.hf_snr) & ~c.bg_ish
    sharper = _sq(_highpass(c.P, opts.sharp_sigma)) > _sq(_highpass(c.B, opts.sharp_sigma))
    sharp = _blur(sharper.astype(np.float64), opts.sharp_window) > opts.sharp_share
    seeds = (cue & sharp).astype(np.float64)
    wide = _blur(c.b * seeds, opts.translucency_sigma) / np.maximum(_blur(seeds, opts.translucency_sigma), 1e-12)
    typical = max(float(np.median(c.b[seeds > 0])), 0.5)
    return cue, sharp, wide < (1.0 + opts.translucency_excess) * typical, typical, wide


def main(argv):
    captured = []
    cues = robust._cues
    robust._cues = lambda *a, **k: captured.append(cues(*a, **k)) or captured[-1]
    for spec, scene, sensors, camera, faulty in misregistered_scenes(argv[0]):
        captured.clear()
        cam = camera.to_dict()
        rf, rb = pipeline.radii_from_camera(cam)
        opts = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, cam))
        ideal = pipeline.automatic_trimap(sensors, rf, rb, opts, np.ones(sensors[0].shape[:2], bool))
        images, registration, valid = pipeline.registered_images(faulty, rf, rb, cam, True)
        registered = pipeline.automatic_trimap(images, rf, rb, opts, valid, registration)
        tests = [seed_tests(c, opts) for c in captured]
        seeds = [t[0] & t[1] & t[2] for t in tests]
        opaque = (scene.alpha >= 0.99) & valid & (distance_to(~valid) > 12)
        lost = opaque & seeds[0] & ~seeds[1]
        print(f"{spec.label}: opaque {opaque.sum()}, definite foreground ideal {np.sum(opaque & (ideal == 255))} / "
              f"registered {np.sum(opaque & (registered == 255))}, seeds {np.sum(opaque & seeds[0])} / "
              f"{np.sum(opaque & seeds[1])}; of the {lost.sum()} seeds lost:", flush=True)
        for tag, (cue, sharp, translucent_ok, typical, wide) in zip(("ideal", "registered"), tests):
            print(f"  {tag:10s} pass the cues {np.mean(cue[lost]):.2f}, sharpness {np.mean(sharp[lost]):.2f}, "
                  f"translucency {np.mean(translucent_ok[lost]):.2f} (typical bg cue {typical:.2f}, wide mean "
                  f"there median {np.median(wide[lost]):.2f})", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
