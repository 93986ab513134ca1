"""The defocus model (paper Eq. 5) backed by the C++ core.

`simulate_sensors` is the fixed entry point (NOTES §4); `Model` exposes the
composite, residuals, gradient and the matrix-free products J v and J^T w for
any rig.  The plain NumPy version of everything here is `reference.py`.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

from . import _core

__all__ = ["simulate_sensors", "Model", "Rig", "psf_radius", "disk_kernel", "disk_filter",
           "camera_radii", "check_radius"]

psf_radius = _core.psf_radius


def check_radius(name, value, *, positive=False):
    """`value` as a float blur radius in pixels: a real number (not a bool),
    finite and >= 0, or > 0 with `positive`; ValueError naming `name` else.
    The one rule of every radius the package takes (the solver adds its own
    upper limit, `pipeline.check_radii`)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
            or value < 0 or (positive and value == 0):
        bound = "> 0" if positive else ">= 0"
        raise ValueError(f"{name} must be a finite number of pixels {bound}, got {value!r}")
    return float(value)

disk_kernel = _core.disk_kernel


def disk_filter(image, radius, *, adjoint=False, num_threads=0):
    """``image (x) disk(radius)`` with edge extension (or its exact adjoint)."""
    return _core.disk_filter(image, float(radius), adjoint, num_threads)


def camera_radii(camera):
    """(r_F, r_B) in pixels for a camera mapping with the CAMERA.json keys."""
    return _core.camera_radii(float(camera["focal_mm"]), float(camera["pixel_um"]),
                              float(camera["fg_depth_m"]), float(camera["bg_depth_m"]),
                              float(camera["lens_fnumber"]))


@dataclass
class Rig:
    """Sensors as ``(fg_radius, bg_radius, weight)``: fg_radius blurs the
    foreground plane (h), bg_radius the background plane (g), weight scales
    the sensor's residual rows."""

    sensors: list = field(default_factory=list)

    @classmethod
    def three_sensor(cls, rf, rb, pinhole_weight=0.25):
        """Pinhole, foreground-focused and background-focused sensors (the core's Rig::ThreeSensor)."""
        return cls([tuple(s) for s in _core.three_sensor_rig(float(rf), float(rb), float(pinhole_weight))])


class Model(_core.Model):
    """The composite of every sensor of `rig` on H x W x C images.

    Call ``set_scene(alpha, foreground, background)`` first; then
    ``composites()``, ``residuals(images) -> (Q, [e_s])``,
    ``gradient(images) -> (Q, g_alpha, g_fg, g_bg)``,
    ``jacobian_times(d_alpha, d_fg, d_bg) -> [J_s v]``,
    ``jacobian_transpose_times([y_s]) -> (g_alpha, g_fg, g_bg)`` and
    ``normal_times(d_alpha, d_fg, d_bg) -> J^T J v`` (the two fused).
    All arrays are float32; the GIL is released while the core works.
    """

    def __init__(self, rig, height, width, channels=3, num_threads=0):
        sensors = rig.sensors if isinstance(rig, Rig) else list(rig)
        super().__init__([tuple(map(float, s)) for s in sensors], int(height), int(width),
                         int(channels), int(num_threads))


def simulate_sensors(alpha, foreground, background, rf, rb):
    """The three sensor images of the default rig by the filter model (Eq. 5).

    Parameters
    ----------
    alpha : (H, W) float32
    foreground, background : (H, W, 3) float32, linear
    rf : float
        Blur radius (px) of the foreground plane in the background-focused sensor.
    rb : float
        Blur radius (px) of the background plane in the foreground-focused sensor.

    Returns
    -------
    (pinhole, foreground_focused, background_focused), float32 (H, W, 3) each.
    """
    return _core.simulate_sensors(alpha, foreground, background, float(rf), float(rb))
