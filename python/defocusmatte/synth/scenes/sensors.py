"""A scene's ideal sensor images through the filter model (Eq. 5)."""
from __future__ import annotations


import numpy as np

from ... import reference
from ...model import check_radius

__all__ = ["ideal_sensors"]


def _filter_model(alpha, fg, bg, rf, rb):
    """Eq. 5 for the default three-sensor rig: the C++ core if built, else the reference."""
    try:
        from defocusmatte.model import simulate_sensors
    except ImportError:
        images = reference.composite(alpha, fg, bg, reference.three_sensor_rig(rf, rb))
    else:
        images = simulate_sensors(alpha, fg, bg, rf, rb)
    return tuple(np.ascontiguousarray(image, dtype=np.float32) for image in images)


def ideal_sensors(scene, rf, rb):
    """The paper's ideal images (§8.1): the scene through the filter model of Eq. 5.

    Parameters
    ----------
    scene : Scene
    rf : float
        Blur radius (px) of the foreground plane in the background-focused image.
    rb : float
        Blur radius (px) of the background plane in the foreground-focused image.

    Returns
    -------
    tuple of three ndarray, float32, H×W×3
        ``(pinhole, foreground_focused, background_focused)``.
    """
    rf = check_radius("rf", rf)
    rb = check_radius("rb", rb)
    return _filter_model(scene.alpha, scene.foreground, scene.background, rf, rb)
