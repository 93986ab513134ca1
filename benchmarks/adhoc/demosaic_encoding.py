"""Tuning split only (issue 15's Bayer bar): Malvar-He-Cutler on the linear values (`bayer.demosaic`) against
the same filters on the values' sRGB encoding (docs/experiments/demosaic_srgb_encoding.patch).

``psnr NAMES``: each alphamatting photograph (native size, decoded to linear) recorded as a mosaic of each
pattern and demosaiced both ways; the worst pattern's linear PSNR (dB, peak 1).
``pull|trimap CACHE SCENES SETS``: untextured_regions.py's modes with every sensor recorded as an RGGB mosaic
(``UR_BAYER``, default RGGB) and demosaiced by the encoded variant when ``DEMOSAIC_ENCODING=srgb``, else by
`bayer.demosaic` itself; run once each way and compare.

    .venv/bin/python benchmarks/adhoc/demosaic_encoding.py psnr GT01,GT03,GT05,GT10,GT14,GT16
    DEMOSAIC_ENCODING=srgb .venv/bin/python benchmarks/adhoc/demosaic_encoding.py pull CACHE t0,t1 \
        '{"trimap":{"demosaiced":true}}'

Never run on the validation split.
"""
import os
import sys
import warnings

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from defocusmatte import bayer, io  # noqa: E402


def demosaic_encoded(image, pattern, *, what="the mosaic"):
    """Malvar-He-Cutler on the sRGB encoding (white 1, or the mosaic's largest value), decoded to linear."""
    from colour_demosaicing import demosaicing_CFA_Bayer_Malvar2004

    a = np.asarray(image)
    if a.ndim == 3:
        a = a[..., 0]
    white = max(float(a.max()), 1.0)
    encoded = io.linear_to_srgb(np.pad(a.astype(np.float64), 2, mode="reflect") / white)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        rgb = demosaicing_CFA_Bayer_Malvar2004(encoded, pattern)[2:-2, 2:-2]
    return np.clip(io.srgb_to_linear(rgb) * white, 0.0, max(float(a.max()), 0.0)).astype(np.float32)


def psnr(names):
    from bench_calibrate import _psnr, linear_photograph

    for name in names:
        linear = linear_photograph(name)
        worst = {}
        for label, fn in (("linear values", bayer.demosaic), ("sRGB encoding", demosaic_encoded)):
            worst[label] = min(_psnr(fn(bayer.mosaic(linear, p), p), linear) for p in bayer.PATTERNS)
        print(name, " | ".join(f"{k} {v:.2f} dB" for k, v in worst.items()), flush=True)


def main(argv):
    if argv[0] == "psnr":
        return psnr(argv[1].split(","))
    os.environ.setdefault("UR_BAYER", "RGGB")
    if os.environ.get("DEMOSAIC_ENCODING") == "srgb":
        bayer.demosaic = demosaic_encoded  # (the trimap's aliasing allowance reads bayer.demosaic too)
    import untextured_regions
    untextured_regions.main(argv)


if __name__ == "__main__":
    main(sys.argv[1:])
