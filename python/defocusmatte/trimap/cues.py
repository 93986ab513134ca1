"""The robust method's evidence: the noise floor of the energy cues and the faint-foreground correlation."""
from __future__ import annotations

import functools
import math

import numpy as np
from scipy import signal

from .helpers import _blur, _disk, _highpass, _highpass_kernel, _highpass_noise_gain, _impulse


def _noise_floor(energy, lum, bins, where=None):
    """Per-pixel noise energy of a windowed difference energy (the pixels ``where`` only).

    ``energy`` is the pixelwise minimum of the two difference energies.  In
    every opaque pixel ``I_P - I_F`` is noise only, and in every pixel with no
    foreground within ``r_F`` ``I_P - I_B`` is; so that minimum is
    noise-only almost everywhere except at textured mixed pixels, and its
    median is a robust noise floor.  With ``bins > 1`` the median is taken
    per luminance bin (quantiles of ``lum``) and interpolated, which follows
    signal-dependent (shot) noise and the lower noise of clipped darks.
    (`_faint_foreground` passes the squares of its windowed product instead,
    ``where`` it is negative.)
    """
    if where is None:
        where = np.ones(energy.shape, bool)
    if bins <= 1 or np.count_nonzero(where) < 64 * bins:
        return np.full(energy.shape, float(np.median(energy[where])) if where.any() else 0.0)
    edges = np.quantile(lum[where], np.linspace(0.0, 1.0, bins + 1))
    index = np.clip(np.searchsorted(edges, lum, side="right") - 1, 0, bins - 1)
    centres = []
    levels = []
    for k in range(bins):
        sel = (index == k) & where
        if sel.any():
            centres.append(float(np.median(lum[sel])))
            levels.append(float(np.median(energy[sel])))
    centres = np.array(centres)
    order = np.argsort(centres, kind="stable")
    return np.interp(lum, centres[order], np.array(levels)[order])


def _faint_foreground(d_pinhole, d_focused, noise, lum, opts, pinhole_radius, focused_radius, extra=0.0):
    """Pixels where the high-pass parts of two foreground differences agree.

    ``d_pinhole`` = I_P - I_B (x) disk(pinhole_radius) and ``d_focused`` =
    I_F - I_B (x) disk(focused_radius) are both noise alone over pure
    background, and any foreground at the pixel is sharp in both.  Their
    windowed product (each pixel's share clipped, as the energy cues are) is
    positive over foreground; over background its mean is the small share
    of I_B's noise that both carry (`_shared_noise_bias`, subtracted).  Its
    noise spread is what white noise at the energy cues' level ``noise``
    gives, or more where its negative half, which foreground hardly reaches,
    shows more (per luminance bin, as the noise floor; a median of squares
    over a half-normal is 0.4549 sigma^2).  It never trusts a lower noise
    than the energy cues do: on noise-free data the tails of strong strands'
    high-pass and window correlate in the two far beyond the strands.  The
    white-noise spread takes I_F's noise as half of ``noise`` (equally noisy
    sensors), so ``cross_snr`` is a nominal z-score: a noisier pinhole makes
    the test stricter than it says.
    """
    hs, ws = opts.highpass_sigma, opts.cross_window
    unit = noise * _highpass_noise_gain(hs) + extra  # (extra: a demosaic's aliasing, `robust._aliasing_energy`)
    product = np.sum(_highpass(d_pinhole, hs) * _highpass(d_focused, hs), axis=2)
    agree = _blur(np.clip(product / unit, -opts.energy_clip, opts.energy_clip), ws)
    agree -= _shared_noise_bias(hs, float(pinhole_radius), float(focused_radius))
    negative = agree < 0
    spread2 = _white_agreement_spread2(hs, ws, d_pinhole.shape[2])
    if negative.any():
        spread2 = np.maximum(spread2, _noise_floor(agree * agree, lum, opts.noise_bins, where=negative) / 0.4549)
    return agree > opts.cross_snr * np.sqrt(spread2)


@functools.lru_cache(maxsize=32)
def _shared_noise_bias(highpass_sigma, pinhole_radius, focused_radius):
    """Mean of `_faint_foreground`'s product over noise alone, in its units.

    Both differences subtract a blur of I_B, so both carry its noise, through
    the kernels k_p = disk(pinhole_radius) and k_F = disk(focused_radius):
    per channel the product's mean is sigma_B^2 <h k_p, h k_F> (h the
    high-pass).  With I_B's noise half of ``noise`` (two equally noisy
    sensors) that is <h k_p, h k_F> / (2 gain): about 2 spreads at
    focused_radius 1, nothing at 3 and more.
    """
    impulse = _impulse(int(math.ceil(pinhole_radius + focused_radius + 4 * highpass_sigma)) + 2, np.float32)
    k_pinhole = _disk(impulse, pinhole_radius) if pinhole_radius > 0 else impulse.astype(np.float64)
    k_focused = _disk(impulse, focused_radius)
    shared = np.sum(_highpass(k_pinhole, highpass_sigma) * _highpass(k_focused, highpass_sigma))
    return float(shared / (2.0 * _highpass_noise_gain(highpass_sigma)))


@functools.lru_cache(maxsize=16)
def _white_agreement_spread2(highpass_sigma, window_sigma, channels):
    """Variance of `_faint_foreground`'s windowed product for white noise, in its
    units (I_P - I_B: two sensors' noise, I_F - I_B (x) disk: one sensor's).

    For independent stationary fields a and b the product's autocovariance is
    R_a R_b; both are the high-pass filter's autocorrelation rho times their
    variances, so the window w leaves sum((w * w)(t) rho(t)^2) of it.
    """
    h = _highpass_kernel(highpass_sigma)
    rho = signal.fftconvolve(h, h[::-1, ::-1])  # autocorrelation (FFT: cheap at any window)
    w = _blur(_impulse(int(math.ceil(4 * window_sigma)))[..., 0], window_sigma)
    ww = signal.fftconvolve(w, w[::-1, ::-1])
    c, r = ww.shape[0] // 2, rho.shape[0] // 2
    gain = rho[r, r]  # sum of h^2: `_highpass_noise_gain`
    if r > c:
        rho, r = rho[r - c:r + c + 1, r - c:r + c + 1], c
    overlap = np.sum(ww[c - r:c + r + 1, c - r:c + r + 1] * rho ** 2)
    return float(overlap / (2 * channels * gain * gain))
