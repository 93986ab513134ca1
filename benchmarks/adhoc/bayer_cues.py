"""Tuning scenes only (issue 19 / 15, session 19): what a Bayer demosaic does to the automatic trimap's cues.

Per scene (`untextured_regions.py`'s names and cache), the robust trimap's windowed cues (`trimap.robust._cues`:
b the background cue, f and hf the foreground cue and its high-pass part, in noise units) with the sensors as
rendered and with every sensor recorded as an RGGB mosaic and demosaiced (`bayer.demosaic`, Malvar; the
``UR_BAYER`` path of untextured_regions.py): the median of each over the true opaque foreground
(alpha_gt > 0.999) and the true clear background (alpha_gt < 0.001), and the median noise energy.

    .venv/bin/python benchmarks/adhoc/bayer_cues.py CACHE t0,t1,x29

Then (session 20) the same cues with the trimap told the sensors were demosaiced (`TrimapOptions.demosaiced`),
and over the true background the mean of `robust._aliasing_energy` (the estimate) over the mean of the true
error a demosaic left in I_B (x) p (the windowed energy of (demosaiced I_B - rendered I_B) (x) p).

Never run on the validation split.
"""
import os
import sys

import dataclasses

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import untextured_regions as ur  # noqa: E402
from defocusmatte import pipeline  # noqa: E402
from defocusmatte.trimap import robust  # noqa: E402
from defocusmatte.trimap.helpers import _blur, _disk, _sq  # noqa: E402


def main(argv):
    cache, names = argv[0], argv[1].split(",")
    for name in names:
        for pattern in ("", "RGGB"):
            os.environ["UR_BAYER"] = pattern
            label, sensors, camera, gt, _ = ur.load(name, cache)
            _, rb = pipeline.radii_from_camera(camera)
            opts = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, camera))
            c = robust._cues(*sensors, rb, opts)
            fg, bg = gt > 0.999, gt < 0.001
            med = lambda x, m: float(np.median(x[m]))  # noqa: E731
            print(f"{name:4s} {label:28s} {pattern or 'RGB':5s} noise energy {float(np.median(c.noise)):.2e} | "
                  f"over fg: b {med(c.b, fg):5.2f} hf {med(c.hf, fg):5.2f} | over bg: b {med(c.b, bg):5.2f} "
                  f"f {med(c.f, bg):5.2f} hf {med(c.hf, bg):5.2f}", flush=True)
        os.environ["UR_BAYER"] = ""
        _, sensors_rgb, _, _, _ = ur.load(name, cache)
        os.environ["UR_BAYER"] = "RGGB"
        _, sensors, camera, gt, _ = ur.load(name, cache)
        _, rb = pipeline.radii_from_camera(camera)
        opts = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, camera))
        told = robust._cues(*sensors, rb, dataclasses.replace(opts, demosaiced=True))
        p, ws = opts.pinhole_bg_radius, opts.window_sigma
        rendered = np.asarray(sensors_rgb[2], np.float64)
        truth = _blur(_sq(_disk(np.asarray(sensors[2], np.float64) - rendered, p)), ws)
        estimate, _ = robust._aliasing_energy(np.asarray(sensors[2], np.float64), p, opts.highpass_sigma, ws)
        fg, bg = gt > 0.999, gt < 0.001
        print(f"{name:4s} {label:28s} told  | over fg: b {float(np.median(told.b[fg])):5.2f} "
              f"hf {float(np.median(told.hf[fg])):5.2f} | over bg: f {float(np.median(told.f[bg])):5.2f} "
              f"hf {float(np.median(told.hf[bg])):5.2f} | aliasing estimate / truth over bg "
              f"{float(estimate[bg].mean() / max(truth[bg].mean(), 1e-30)):.2f}", flush=True)
    os.environ.pop("UR_BAYER", None)


if __name__ == "__main__":
    main(sys.argv[1:])
