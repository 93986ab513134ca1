"""The robust method (the default): cues, seeds, regions, erosion, then the segmentation of what is left."""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .cues import _faint_foreground, _noise_floor
from .helpers import _blur, _blur_channels, _channels, _disk, _highpass, _highpass_noise_gain, _luminance, _sq, distance_to
from .labels import BACKGROUND, FOREGROUND, UNKNOWN, _compose
from .regions import _disk_close, _drop_small, _grow, _like_nearest_seed
from .segmentation import COLOUR_SAMPLES, _segment_undecided


@dataclass
class _Cues:
    """The robust method's evidence: the pinhole and background-focused images (channels last), the raw
    per-pixel difference energies, the noise energy and the windowed cues in
    its units (``b`` background visible, ``f`` foreground within r_F, ``hf``
    its high-pass part), with their presence masks."""
    P: np.ndarray
    B: np.ndarray
    raw_bg: np.ndarray
    raw_fg: np.ndarray
    noise: np.ndarray
    b: np.ndarray
    f: np.ndarray
    hf: np.ndarray
    fg_ish: np.ndarray  # some foreground structure at the pixel
    bg_ish: np.ndarray  # some background visible at the pixel
    faint_fg: np.ndarray | None  # faint foreground the two-sensor correlation sees (None: off)
    fine_bg: np.ndarray | None  # texture of I_B that I_F (x) disk(r_F) lacks, high-pass, in noise units (None: off)
    alias: np.ndarray | float = 0.0  # windowed energy a demosaic's aliasing leaves in I_P - I_B (0: none)


def _robust_trimap(pinhole, foreground_focused, background_focused, rf, rb, opts, pinholes=None):
    """The robust method's trimap and the radius r = max(r_F, r_B) it used:
    cues, seeds, regions, the background-colour test, definite labels, then
    the segmentation of the pixels left undecided."""
    r = max(rf, rb)
    c = _cues(pinhole, foreground_focused, background_focused, rf, rb, opts, pinholes)
    fg_seed, bg_seed = _seeds(c, opts)
    # Over a wide window, how much more energy I_P - I_B holds than I_P - I_F:
    # faint foreground structure tips it before either cue clears its own
    # threshold (used by region growing and by the segmentation).
    wide_ratio = None
    growing = opts.grow_fg > 0 or opts.grow_bg > 0
    if opts.grow_bg_ratio > 0 and (growing or (opts.segment and opts.segment_ratio_test)):
        rs = opts.grow_ratio_sigma
        # (a demosaic's aliasing adds to I_P - I_B what I_P - I_F lacks: counted on the other side)
        wide_ratio = _blur(c.raw_fg, rs) / np.maximum(_blur(c.raw_bg + c.alias, rs), 1e-30)
    if growing:
        fg_seed, bg_seed, colour_b = _grown_regions(c, fg_seed, bg_seed, wide_ratio, opts)
    else:
        colour_b = bg_seed
    fg_seed, like_bg = _background_colour_test(c, fg_seed, colour_b, opts)
    tri, clear = _definite_labels(c, fg_seed, bg_seed, like_bg, opts)
    if opts.segment:
        # neither cue present: the data cannot tell the two layers apart here
        silent = (c.b < opts.absent_snr) & (c.hf < opts.absent_snr)
        # and where, over a wide window, I_P - I_B holds more energy than
        # I_P - I_F (the ratio test of region growing), faint foreground
        # structure forbids the background label away from the segmented
        # foreground (a dark body the colours cannot tell from the background)
        may_be_bg = None
        if opts.segment_ratio_test and wide_ratio is not None:
            may_be_bg = wide_ratio < opts.grow_bg_ratio
        # (the background label also where no cue sees foreground structure near: the rules of `bg` above)
        no_fg_structure = clear if opts.segment_visible_bg else silent
        tri = _segment_undecided(c.P, tri, silent, r, opts, may_be_bg, no_fg_structure)
    if opts.mixed_alpha > 0:
        tri = _mixed_colour_test(c, tri, opts)
    return tri, r


def _cues(pinhole, foreground_focused, background_focused, rf, rb, opts, pinholes=None):
    """The evidence (`_Cues`; see the module docstring).  `pinholes`: the pinhole image as I_F and as I_B
    see it (a registration's resampling), each compared with its sensor; None: the pinhole itself."""
    P = _channels(pinhole)
    F = _channels(foreground_focused)
    B = _channels(background_focused)
    P_for_F, P_for_B = (P, P) if pinholes is None else (_channels(p) for p in pinholes)
    nch = P.shape[2]
    ws = opts.window_sigma
    # --- cues (see the module docstring) ---
    # Background visible at the pixel: I_P - I_F = (1 - alpha)(B - B (x) g).
    raw_bg = _sq(P_for_F - F)
    # Foreground within r_F: I_P - I_B = alpha F - (alpha F) (x) h - (alpha - alpha (x) h) B,
    # and its high-pass part: foreground structure at the pixel rather than
    # the smooth spill of blurred foreground onto the background next to it.
    B_as_pinhole = B
    if opts.pinhole_bg_radius:
        # A real (stopped-down) pinhole blurs the background a little: compare
        # with the background-focused image blurred as much, or every sharp
        # background edge looks like foreground structure.
        B_as_pinhole = _disk(B, opts.pinhole_bg_radius)
    d_fg = P_for_B - B_as_pinhole
    raw_fg = _sq(d_fg)
    raw_hf = _sq(_highpass(d_fg, opts.highpass_sigma))
    lum = _blur(_luminance(P), ws)
    floor_energy = 2.0 * nch * opts.min_noise_sigma ** 2
    if opts.noise_sigma is None:
        noise = _noise_floor(np.minimum(_blur(raw_bg, ws), _blur(raw_fg, ws)), lum, opts.noise_bins)
        noise = np.maximum(noise, floor_energy)
    else:
        noise = np.full(lum.shape, max(2.0 * nch * opts.noise_sigma ** 2, floor_energy))
    # A registration leaves a fraction of a pixel of misalignment: where the registered sensor has an
    # edge that is a difference of |grad I| times it, which no noise level accounts for (noise-free data:
    # none at all).  Each cue allows for its own sensor's edges: I_F's are the foreground's, I_B's the
    # background's, so neither cue loses its sensitivity where its own layer is the blurred one.
    moved_f = moved_b = 0.0
    if pinholes is not None and opts.registration_px > 0:
        moved_f, moved_b = (opts.registration_px ** 2 * _blur(_gradient_energy(image), ws) for image in (F, B))

    def cue(raw, gain=1.0, extra=0.0):
        # Windowed energy in units of the noise energy.  Each pixel's share is
        # clipped first, so that very strong texture cannot leak its energy
        # into the window of a neighbour across an edge.
        return _blur(np.minimum(raw / (noise * gain + extra), opts.energy_clip), ws)

    alias = alias_hf = 0.0
    if opts.demosaiced and nch == 3:
        alias, alias_hf = _aliasing_energy(B, opts.pinhole_bg_radius or 0.0, opts.highpass_sigma, ws)
    b = cue(raw_bg, extra=moved_f)
    f = cue(raw_fg, extra=alias + moved_b)
    hf = cue(raw_hf, _highpass_noise_gain(opts.highpass_sigma), extra=alias_hf + moved_b)

    fg_ish = hf >= opts.absent_snr  # some foreground structure at the pixel
    # Faint foreground that no energy cue sees (single strands of alpha ~ 0.1
    # over a textured background) is seen by two sensors at once: over pure
    # background I_F - I_B (x) disk(r_B) is noise alone, like I_P - I_B, and
    # a strand at the pixel is sharp in both.
    faint_fg = None
    if opts.cross_snr > 0:
        faint_fg = _faint_foreground(d_fg, F - _disk(B, rb), noise, lum, opts, opts.pinhole_bg_radius or 0.0, rb,
                                     extra=alias_hf + moved_b)
    bg_ish = b >= opts.absent_snr  # some background visible at the pixel
    # Background texture finer than the pinhole's own blur is in neither I_P nor I_F, so the bg cue misses
    # it; I_B alone shows it.  Over opaque foreground farther than r_F from its edge I_B = I_F (x) disk(r_F)
    # exactly, so texture of I_B that I_F (x) disk(r_F) lacks rejects the opaque hypothesis there.  (It
    # compares two sensors, not the pinhole: for a registered rig it reads I_B and I_F as registered.)
    fine_bg = None
    if opts.fine_background:
        fine_bg = cue(_sq(_highpass(B - _disk(F, rf), opts.highpass_sigma)), _highpass_noise_gain(opts.highpass_sigma),
                      extra=alias_hf + moved_b)
    return _Cues(P, B, raw_bg, raw_fg, noise, b, f, hf, fg_ish, bg_ish, faint_fg, fine_bg, alias)


def _gradient_energy(image):
    """Per pixel, |grad image|^2 summed over the channels (Sobel, scaled to a central difference)."""
    energy = np.zeros(image.shape[:2])
    for ch in range(image.shape[2]):
        plane = np.ascontiguousarray(image[..., ch])
        energy += (cv2.Sobel(plane, cv2.CV_64F, 1, 0, ksize=3) / 8.0) ** 2
        energy += (cv2.Sobel(plane, cv2.CV_64F, 0, 1, ksize=3) / 8.0) ** 2
    return energy


def _aliasing_energy(B, pinhole_radius, highpass_sigma, window):
    """(energy, its high-pass part): the windowed energy of the error a demosaic leaves in I_B (x) p, the
    pinhole's prediction of the background.  Texture near the sampling limit aliases; the same image
    recorded and demosaiced at another phase of the pattern aliases differently, and the difference of
    the two holds about as much energy as the error itself (the two errors are far from independent).
    The mean over the phases, less the one that changes the image least (its own phase, where a demosaic
    that keeps the recorded samples changes nothing)."""
    from ..bayer import PATTERNS, demosaic, mosaic

    image = np.ascontiguousarray(B, np.float32)
    errors = []
    for pattern in PATTERNS:
        error = demosaic(mosaic(image, pattern), pattern).astype(np.float64) - B
        errors.append(_disk(error, pinhole_radius) if pinhole_radius else error)
    errors.sort(key=lambda e: float(np.sum(e * e)))
    others = errors[1:]
    energy = sum(_sq(e) for e in others) / len(others)
    energy_hf = sum(_sq(_highpass(e, highpass_sigma)) for e in others) / len(others)
    return _blur(energy, window), _blur(energy_hf, window)


def _seeds(c, opts):
    """(fg seeds, bg seeds): one cue clearly present, the other clearly absent."""
    fg_seed = (c.f > opts.fg_snr) & (c.hf > opts.hf_snr) & ~c.bg_ish
    if opts.sharp_share > 0:
        # The structure must be sharper in I_P than in I_B: next to a strongly
        # textured foreground over a smooth background, the blurred
        # foreground spills real high frequencies into I_B while I_P stays
        # smooth.  A windowed vote, so that the strong texture next door
        # cannot outweigh the pixel's own neighbourhood.
        sharper = _sq(_highpass(c.P, opts.sharp_sigma)) > _sq(_highpass(c.B, opts.sharp_sigma))
        fg_seed &= _blur(sharper.astype(np.float64), opts.sharp_window) > opts.sharp_share
    background = c.b > opts.bg_snr
    if c.fine_bg is not None:
        # I_B shows texture no opaque foreground explains, and I_P = I_B (x) p holds (no fg cue): no
        # foreground within r_F, so background, even where I_P and I_F are blind to its texture
        background |= (c.fine_bg > opts.bg_snr) & (c.f < opts.absent_snr)
    bg_seed = background & ~c.fg_ish
    if opts.translucency_sigma > 0 and fg_seed.any():
        # A translucent layer (alpha ~ 0.9) shows the background only faintly:
        # average the bg cue over the seeds of a wide window and compare it
        # with the typical seed.
        m = fg_seed.astype(np.float64)
        ts = opts.translucency_sigma
        wide = _blur(c.b * m, ts) / np.maximum(_blur(m, ts), 1e-12)
        # (Noise-free data: the noise floor is min_noise_sigma and the typical
        # seed has b ~ 0; compare with half a noise unit then.)
        typical = max(float(np.median(c.b[fg_seed])), 0.5)
        fg_seed &= wide < (1.0 + opts.translucency_excess) * typical
    return fg_seed, bg_seed


def _grown_regions(c, fg_seed, bg_seed, wide_ratio, opts):
    """(fg seeds, bg seeds, where the background's colour is known): texture-less
    pixels join the seeds they connect to through flat I_P."""
    sigma_n = np.sqrt(c.noise / (2.0 * c.P.shape[2]))
    grad2 = np.zeros(c.P.shape[:2])
    for channel in range(c.P.shape[2]):
        smooth = _blur(c.P[..., channel], opts.grow_sigma)
        gx = cv2.Sobel(smooth, cv2.CV_64F, 1, 0, ksize=3, borderType=cv2.BORDER_REFLECT_101)
        gy = cv2.Sobel(smooth, cv2.CV_64F, 0, 1, ksize=3, borderType=cv2.BORDER_REFLECT_101)
        grad2 += gx * gx + gy * gy
    grad = np.sqrt(grad2) / sigma_n
    free = ~fg_seed & ~bg_seed
    grown_f = _grow(fg_seed, fg_seed | (free & ~c.bg_ish), grad < opts.grow_fg)
    # background grows only where no foreground is near either (the
    # plain fg cue absent), so it cannot flood a dark, faintly textured body
    allowed_b = bg_seed | (free & ~c.fg_ish & (c.f < opts.absent_snr))
    flat_b = grad < opts.grow_bg
    colour_b = _grow(bg_seed, allowed_b, flat_b)
    grown_b = colour_b
    if opts.grow_bg_ratio > 0:
        # ... nor where, over a wide window, I_P - I_B holds more energy
        # than I_P - I_F.  Over flat background both are noise alone; a
        # dark body's faint structure, below either cue's own threshold,
        # still tips the comparison of the two window means.
        grown_b = _grow(bg_seed, allowed_b & (bg_seed | (wide_ratio < opts.grow_bg_ratio)), flat_b)
    if opts.grow_reach is not None:
        grown_f &= distance_to(fg_seed) <= opts.grow_reach
        within = distance_to(bg_seed) <= opts.grow_reach
        grown_b &= within
        colour_b &= within
    conflict = grown_f & grown_b
    # The background's colour, for the test below: the ratio test withholds
    # a definite label, not the evidence of what colour the background has.
    colour_b = bg_seed | (colour_b & free & ~grown_f)
    fg_seed = fg_seed | (grown_f & free & ~conflict)
    bg_seed = bg_seed | (grown_b & free & ~conflict)
    return fg_seed, bg_seed, colour_b


def _background_colour_test(c, fg_seed, colour_b, opts):
    """(fg seeds, the pixels whose colour is the background's, `like_bg`)."""
    # Over a smooth background neither cue sees translucency, but the gaps
    # between strands show that background's colour in I_P: no definite
    # foreground there (the erosion below then clears the strands around them).
    like_bg = np.zeros(fg_seed.shape, bool)
    if opts.bg_colour_snr > 0 and fg_seed.any():
        # (only where the background is smooth: a textured one shows translucency in its own cue)
        smooth_bg = colour_b & (_blur(c.b, opts.bg_colour_window) < opts.absent_snr)
        if smooth_bg.any():
            like_bg = _like_nearest_seed(c.P, smooth_bg, c.noise * opts.bg_colour_snr, opts.bg_colour_reach)
            like_bg &= c.hf > opts.bg_colour_hf
            fg_seed &= ~like_bg
    return fg_seed, like_bg


def _mixed_colour_test(c, tri, opts):
    """The trimap with definite foreground made unknown where its colour is a
    mix of the nearby smooth background's and one of the foreground's.

    Over a background with no texture, defocus cannot tell translucent hair
    from opaque foreground of the same colour: both give I_P = I_F and
    I_B = I_P (x) disk(r_F).  Only colour can.  Each definite foreground
    pixel within `bg_colour_reach` of that background (the background labels
    with no bg cue on average over `bg_colour_window`) is explained by each
    colour k of the foreground body's palette (``MIX_PALETTE`` k-means
    colours of the labels farther than ``mixed_scale`` from any other and
    out of that reach) as
    the mix a_k f_k + (1 - a_k) b, b the background's local colour (its
    Gaussian mean over ``mixed_scale``), a_k in [0, 1].  The pixel
    (colour: Gaussian sigma `window_sigma`) is a mix where the colour that
    explains it best has a_k < ``mixed_alpha`` and that mix explains it
    better, by one noise unit, than any body colour in shadow or light
    (s f_k, s >= 0: over a dark background a mix and a shadow look alike,
    and a shadow is what the body shows); a body colour within
    `bg_colour_snr` x the noise of b explains nothing.  Definite foreground
    within `fg_erosion` of a mix becomes unknown as well.
    """
    fg = tri == FOREGROUND
    smooth_bg = (tri == BACKGROUND) & (_blur(c.b, opts.bg_colour_window) < opts.absent_snr)
    if not fg.any() or not smooth_bg.any():
        return tri
    near = fg & (distance_to(smooth_bg) <= opts.bg_colour_reach)
    body = fg & ~near & (distance_to(~fg) > opts.mixed_scale)  # (no translucent margin of its own)
    if not near.any() or np.count_nonzero(body) < 10 * MIX_PALETTE:
        return tri
    bg_colour, bg_weight = _local_mean(c.P, smooth_bg, opts.mixed_scale)
    colour = _blur_channels(c.P, opts.window_sigma)
    ys, xs = np.nonzero(near & (bg_weight > 1e-3))
    pixel, b, noise = colour[ys, xs], bg_colour[ys, xs], c.noise[ys, xs]
    best_residual = np.full(len(ys), np.inf)
    best_share = np.ones(len(ys))
    best_shading = np.full(len(ys), np.inf)
    for f in _palette(c.P[body], MIX_PALETTE):
        span = f - b
        span2 = np.sum(span * span, axis=1)
        usable = span2 > opts.bg_colour_snr * noise
        share = np.clip(np.sum((pixel - b) * span, axis=1) / np.maximum(span2, 1e-30), 0.0, 1.0)
        residual = np.sum((pixel - b - share[:, None] * span) ** 2, axis=1)
        better = usable & (residual < best_residual)
        best_residual[better], best_share[better] = residual[better], share[better]
        # the same colour in shadow or light: s f, any s >= 0
        shade = max(float(f @ f), 1e-30)
        s = np.maximum(pixel @ f / shade, 0.0)
        best_shading = np.minimum(best_shading, np.sum((pixel - s[:, None] * f) ** 2, axis=1))
    mixed = np.zeros(tri.shape, bool)
    # a mix only where it explains the colour better, by a noise unit, than any body colour's shading
    mixed[ys, xs] = (best_share < opts.mixed_alpha) & (best_residual + noise < best_shading)
    out = tri.copy()
    if mixed.any():
        # (eroded again, as the definite foreground was: what borders a mix is no safer)
        out[fg & (distance_to(mixed) <= opts.fg_erosion)] = UNKNOWN
    return out


MIX_PALETTE = 8  # colours of the foreground body's palette in `_mixed_colour_test`


def _palette(colours, k):
    """`k` k-means centres of an N x C array of colours, fitted to at most about COLOUR_SAMPLES of them
    (as the segmentation's colour mixtures are; seeded: reproducible)."""
    samples = np.ascontiguousarray(colours[:: max(1, len(colours) // COLOUR_SAMPLES)], np.float32)
    cv2.setRNGSeed(0)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 1e-4)
    _, _, centres = cv2.kmeans(samples, k, None, criteria, 1, cv2.KMEANS_PP_CENTERS)
    return centres.astype(np.float64)


def _local_mean(image, mask, sigma):
    """(the Gaussian-weighted mean of `image` over `mask`, channels last; the weight of the mask there)."""
    m = mask.astype(np.float64)
    weight = _blur(m, sigma)
    mean = _blur_channels(image * m[..., None], sigma)
    return mean / np.maximum(weight, 1e-12)[..., None], weight


def _definite_labels(c, fg_seed, bg_seed, like_bg, opts):
    """(the trimap of the definite labels, `clear`: the pixels with no
    foreground structure near): the seeds closed, then eroded."""
    if opts.fill_radius >= 1:
        # Close small texture-less gaps, never over contrary evidence.
        fg_seed = _disk_close(fg_seed, opts.fill_radius) & ~c.bg_ish & ~like_bg
        bg_seed = _disk_close(bg_seed, opts.fill_radius) & ~c.fg_ish & ~fg_seed

    # Definite foreground: strongly eroded, so thin structures stay unknown.
    fg = fg_seed & (distance_to(~fg_seed) > opts.fg_erosion)
    if opts.smooth_erosion > opts.fg_erosion:
        # Against a smooth background nothing marks where the foreground
        # ends: the windowed cues run on a few pixels past the edge.
        fg &= distance_to(~fg_seed & ~c.bg_ish) > opts.smooth_erosion
    # Definite background: away from any foreground structure.
    clear = distance_to(c.fg_ish) > opts.bg_margin  # no foreground structure near
    if c.faint_fg is not None:
        clear &= ~c.faint_fg
    bg = bg_seed & clear
    fg = _drop_small(fg, opts.min_region)
    bg = _drop_small(bg, opts.min_region)
    tri = _compose(fg, bg)
    return tri, clear
