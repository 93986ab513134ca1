"""Run another adhoc script with the camera's pinhole background blur widened to the variance the
ray tracer's two pixel boxes give it, p' = sqrt(p^2 + 1/3) px (tuning scenes only; session 32): the old
disk kernel with the blur that docs/experiments/pixel_area_kernel.patch's kernel models, to tell which of
that patch's effects are the pinhole's blur and which the kernel's.  ``PEFF_ALL=1`` widens r_F and r_B
the same way.  (Only `pipeline.pinhole_background_radius` / `radii_from_camera` are replaced, so `pull`
and the scripts that call them see the widened radii; a camera's measured pinhole_bg_radius_px is kept.)

    .venv/bin/python benchmarks/adhoc/widened_pinhole_blur.py benchmarks/adhoc/untextured_regions.py \
        trimap CACHE x18,f3,g11 '{}'
"""
import math
import os
import runpy
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from defocusmatte import pipeline  # noqa: E402
from defocusmatte.model import psf_radius  # noqa: E402

EXTRA = 1.0 / 3.0  # px^2 on a disk's r^2: one more pixel box, variance 1/12 per axis

_camera_pinhole_blur = pipeline.pinhole_background_radius
_camera_radii = pipeline.radii_from_camera


def widened(r):
    return math.sqrt(r * r + EXTRA)


def pinhole_background_radius(camera):
    if not isinstance(camera, dict) or "pinhole_fnumber" not in camera or "pinhole_bg_radius_px" in camera:
        return _camera_pinhole_blur(camera)
    c = pipeline.camera_values(camera)
    return widened(psf_radius(c["focal_mm"], c["pinhole_fnumber"], c["pixel_um"], c["fg_depth_m"], c["bg_depth_m"]))


def radii_from_camera(camera):
    rf, rb = _camera_radii(camera)
    return widened(rf), widened(rb)


if __name__ == "__main__":
    pipeline.pinhole_background_radius = pinhole_background_radius
    if os.environ.get("PEFF_ALL") == "1":
        pipeline.radii_from_camera = radii_from_camera
    script = sys.argv[1]
    sys.argv = sys.argv[1:]
    runpy.run_path(script, run_name="__main__")
