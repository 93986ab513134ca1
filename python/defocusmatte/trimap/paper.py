"""The paper's recipe (Section 6, Eqs. 8-12): `TrimapOptions.method` "paper"."""
from __future__ import annotations

import cv2
import numpy as np

from .helpers import _dilate, _erode, _luminance, _sobel_magnitude, disk_footprint
from .labels import _compose


def _paper_trimap(foreground_focused, background_focused, rf, rb, opts):
    r = max(rf, rb)
    footprint = disk_footprint(r)
    kernel = footprint.astype(np.float64) / footprint.sum()
    grad_f = _sobel_magnitude(_luminance(foreground_focused))
    grad_b = _sobel_magnitude(_luminance(background_focused))
    sharp_f = (grad_f > grad_b).astype(np.float64)
    sharp_b = (grad_f < opts.bg_texture_gain * grad_b).astype(np.float64)
    avg_f = cv2.filter2D(sharp_f, cv2.CV_64F, kernel, borderType=cv2.BORDER_REFLECT_101)
    avg_b = cv2.filter2D(sharp_b, cv2.CV_64F, kernel, borderType=cv2.BORDER_REFLECT_101)

    def close_then_erode(mask):
        return _erode(_erode(_dilate(mask, footprint), footprint), footprint)

    omega_f1 = close_then_erode(avg_f > opts.fg_threshold)  # Eq. 8
    omega_b1 = close_then_erode(avg_b > opts.bg_threshold)  # Eq. 9
    omega = (~omega_f1 & ~omega_b1) | (omega_f1 & omega_b1)  # Eq. 10
    tri = _compose(omega_f1 & ~omega, omega_b1 & ~omega)  # Eqs. 11, 12
    return tri, r
