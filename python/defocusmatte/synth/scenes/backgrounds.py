"""Procedural backgrounds: coloured spectral-noise textures and smooth gradients."""
from __future__ import annotations

import math

import numpy as np

from .scene import _check_background_kind, _check_size, _rngs

__all__ = ["background_texture"]


def _spectral_noise(rng, height, width, exponent, cutoff=None):
    """Zero-mean, unit-variance noise whose amplitude spectrum falls as 1/f**exponent.

    ``exponent`` 0 is white noise, 1 the 1/f statistics of natural images, larger is
    smoother.  ``cutoff`` (cycles per pixel) adds a Gaussian low-pass.
    """
    white = rng.standard_normal((height, width))
    fy = np.fft.fftfreq(height)[:, None]
    fx = np.fft.rfftfreq(width)[None, :]
    frequency = np.hypot(fy, fx)
    lowest = 1.0 / max(height, width)
    amplitude = np.maximum(frequency, lowest) ** (-float(exponent))
    if cutoff is not None:
        amplitude = amplitude * np.exp(-((frequency / cutoff) ** 2))
    amplitude[0, 0] = 0.0
    field = np.fft.irfft2(np.fft.rfft2(white) * amplitude, s=(height, width))
    field -= field.mean()
    std = field.std()
    return field / std if std > 0 else field


def _coloured_texture(rng, height, width, mean_colour, contrast):
    """Multi-octave coloured noise: 1/f structure plus strong pixel-level detail."""
    coarse = _spectral_noise(rng, height, width, 1.0)
    fine = _spectral_noise(rng, height, width, 0.3)
    luminance = 0.8 * coarse + 0.6 * fine
    luminance /= max(luminance.std(), 1e-12)
    chroma = np.stack([_spectral_noise(rng, height, width, 1.3) for _ in range(3)], axis=-1)
    rgb = np.asarray(mean_colour)[None, None, :] * (1.0 + contrast * luminance[..., None]) + 0.06 * chroma
    return np.clip(rgb, 0.0, 1.0)


def _smooth_texture(rng, height, width, mean_colour):
    """A low-frequency coloured field with a gentle gradient: no high frequencies."""
    cutoff = 3.0 / max(min(height, width), 1)
    fields = np.stack([_spectral_noise(rng, height, width, 2.0, cutoff=cutoff) for _ in range(3)], axis=-1)
    yy, xx = np.mgrid[0:height, 0:width]
    direction = rng.uniform(0.0, 2.0 * math.pi)
    ramp = (np.cos(direction) * xx / max(width, 1) + np.sin(direction) * yy / max(height, 1))[..., None]
    rgb = np.asarray(mean_colour)[None, None, :] * (1.0 + 0.25 * fields + 0.3 * (ramp - ramp.mean()))
    return np.clip(rgb, 0.0, 1.0)


def _random_background_colour(rng):
    return rng.uniform(0.25, 0.6, size=3)


def background_texture(height=240, width=320, *, seed=0, kind="texture"):
    """A background plane made from a seed.

    Parameters
    ----------
    height, width : int
        Size in pixels.
    seed : int
        Seed; the same seed gives the same image.
    kind : {"texture", "smooth"}
        ``"texture"``: multi-octave coloured noise, 1/f structure plus strong
        pixel-level detail (what defocus matting needs).  ``"smooth"``: a
        low-frequency field with no high frequencies (the hard case for it).

    Returns
    -------
    ndarray, float32, H×W×3
        Linear radiance in [0, 1].
    """
    height, width = _check_size(height, width)
    _check_background_kind(kind)
    colour_rng, field_rng = _rngs(seed, 2)
    mean_colour = _random_background_colour(colour_rng)
    if kind == "texture":
        rgb = _coloured_texture(field_rng, height, width, mean_colour, contrast=0.45)
    else:
        rgb = _smooth_texture(field_rng, height, width, mean_colour)
    return rgb.astype(np.float32)


def _background_for(rng, height, width, kind):
    mean_colour = _random_background_colour(rng)
    if kind == "texture":
        return _coloured_texture(rng, height, width, mean_colour, contrast=0.45)
    return _smooth_texture(rng, height, width, mean_colour)
