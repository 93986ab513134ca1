"""Tests of defocusmatte.trimap on small scenes made by the filter model.

The scenes are built here (noise-textured disc over a noise background, with
and without thin anti-aliased strands) and rendered with
`defocusmatte.reference.composite`, so the tests depend on nothing else.
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from scipy import ndimage

from defocusmatte import reference
from defocusmatte.trimap import (
    BACKGROUND,
    FOREGROUND,
    UNKNOWN,
    TrimapOptions,
    read_trimap,
    refine_trimap,
    trimap_from_defocus,
    validate_trimap,
)

SIZE = 128
CENTRE = (SIZE / 2, SIZE / 2)
DISC_RADIUS = 0.28 * SIZE
STRAND_ANGLES = (0.3, 1.4, 2.6, 4.0, 5.2)


# ----------------------------------------------------------------------------
# scenes


def _supersampled(shape, inside, ss=4):
    """Coverage of each pixel by the set ``inside(y, x)``, from ss x ss samples."""
    o = (np.arange(ss) + 0.5) / ss - 0.5
    y = np.arange(shape[0])[:, None, None, None] + o[None, None, :, None]
    x = np.arange(shape[1])[None, :, None, None] + o[None, None, None, :]
    return inside(y, x).mean(axis=(2, 3))


def disc_alpha(shape, centre, radius):
    return _supersampled(shape, lambda y, x: (y - centre[0]) ** 2 + (x - centre[1]) ** 2 <= radius ** 2)


def strand_alpha(shape, p0, p1, width, peak):
    p0 = np.asarray(p0, float)
    d = np.asarray(p1, float) - p0
    length = float(np.hypot(*d))
    d /= length

    def inside(y, x):
        t = np.clip((y - p0[0]) * d[0] + (x - p0[1]) * d[1], 0.0, length)
        return np.hypot(y - (p0[0] + t * d[0]), x - (p0[1] + t * d[1])) <= width / 2

    return peak * _supersampled(shape, inside)


def scene_alpha(strands, width=1.5, peak=0.9):
    shape = (SIZE, SIZE)
    alpha = disc_alpha(shape, CENTRE, DISC_RADIUS)
    if strands:
        cy, cx = CENTRE
        for ang in STRAND_ANGLES:
            p0 = (cy + 0.2 * SIZE * math.sin(ang), cx + 0.2 * SIZE * math.cos(ang))
            p1 = (cy + 0.46 * SIZE * math.sin(ang + 0.15), cx + 0.46 * SIZE * math.cos(ang + 0.15))
            alpha = np.maximum(alpha, strand_alpha(shape, p0, p1, width, peak))
    return alpha


def render(alpha, fg, bg, r, rng, noise, rig=None):
    """The three sensors (rig: reference.composite's; default r_F = r_B = r) plus Gaussian noise."""
    images = reference.composite(alpha, fg, bg, rig or reference.three_sensor_rig(r, r))
    return [np.clip(i + rng.normal(0.0, noise, i.shape), 0.0, 1.0).astype(np.float32) for i in images]


@functools.lru_cache(maxsize=None)
def noise_scene(r, strands, noise=0.005, seed=0):
    """Noise-textured disc (and strands) over a noise background."""
    rng = np.random.default_rng(seed)
    alpha = scene_alpha(strands)
    fg = rng.uniform(0.2, 0.9, (SIZE, SIZE, 3))
    bg = rng.uniform(0.05, 0.6, (SIZE, SIZE, 3))
    return alpha, render(alpha, fg, bg, r, rng, noise)


@functools.lru_cache(maxsize=None)
def smooth_background_scene(r, seed=0):
    """Textured disc with opaque 2-px strands over a smooth colour ramp."""
    rng = np.random.default_rng(seed)
    alpha = scene_alpha(True, width=2.0, peak=1.0)
    fg = rng.uniform(0.2, 0.9, (SIZE, SIZE, 3))
    yy, xx = np.mgrid[0:SIZE, 0:SIZE] / SIZE
    bg = np.stack([0.1 + 0.2 * xx, 0.15 + 0.1 * yy, 0.3 + 0.0 * xx], axis=-1)
    return alpha, render(alpha, fg, bg, r, rng, 0.005)


@functools.lru_cache(maxsize=None)
def dark_body_scene():
    """A dark lower body with texture below every cue's own threshold over an
    equally dark, flat background, beside textured background."""
    rng = np.random.default_rng(5)
    alpha = np.zeros((SIZE, SIZE))
    alpha[24:112, 8:52] = 1.0
    fg = 0.04 + rng.uniform(-0.006, 0.006, (SIZE, SIZE, 3))
    fg[:56] = rng.uniform(0.2, 0.9, (56, SIZE, 3))
    bg = np.full((SIZE, SIZE, 3), 0.03)
    bg[:, 64:] = rng.uniform(0.05, 0.6, (SIZE, SIZE - 64, 3))
    return alpha, render(alpha, fg, bg, 6.7, rng, 0.005)


def known_wrong(tri, alpha):
    """Share of known pixels the ground truth contradicts (fg: alpha < 0.95; bg: alpha > 0.05)."""
    fg = tri == FOREGROUND
    bg = tri == BACKGROUND
    wrong = np.count_nonzero(fg & (alpha < 0.95)) + np.count_nonzero(bg & (alpha > 0.05))
    return wrong / max(np.count_nonzero(fg | bg), 1)


def strand_pixels(alpha, min_distance=0.0):
    """Strand pixels outside the disc, at least min_distance from it."""
    disc = disc_alpha(alpha.shape, CENTRE, DISC_RADIUS) > 0
    dist = ndimage.distance_transform_edt(~disc)
    return (alpha > 0.02) & (dist > min_distance)


# ----------------------------------------------------------------------------
# a plain transcription of Eqs. 8-12 (the paper's Section 6)


def paper_transcription(foreground_focused, background_focused, rf, rb):
    r = max(rf, rb)
    R = math.floor(r)
    y, x = np.mgrid[-R:R + 1, -R:R + 1]
    D = x * x + y * y <= r * r

    def lum(image):
        return np.asarray(image, np.float64) @ np.array([0.2126, 0.7152, 0.0722])

    def grad(L):
        return np.hypot(ndimage.sobel(L, axis=1, mode="mirror"), ndimage.sobel(L, axis=0, mode="mirror"))

    def average(mask):  # (...) (x) D with D normalised
        return ndimage.correlate(mask.astype(np.float64), D / D.sum(), mode="mirror")

    def erode(mask):  # the outside of the image does not erode
        return ndimage.binary_erosion(mask, D, border_value=1)

    def close(mask):
        return erode(ndimage.binary_dilation(mask, D, border_value=0))

    g_f = grad(lum(foreground_focused))
    g_b = grad(lum(background_focused))
    omega_f1 = erode(close(average(g_f > g_b) > 0.6))  # Eq. 8
    omega_b1 = erode(close(average(g_f < g_b) > 0.4))  # Eq. 9
    omega = (~omega_f1 & ~omega_b1) | (omega_f1 & omega_b1)  # Eq. 10
    omega_f = omega_f1 & ~omega  # Eq. 11
    omega_b = omega_b1 & ~omega  # Eq. 12
    tri = np.full(omega.shape, 128, np.uint8)
    tri[omega_b] = 0
    tri[omega_f] = 255
    w = math.ceil(r)  # border pixels within the larger PSF radius are unknown
    tri[:w] = tri[-w:] = 128
    tri[:, :w] = tri[:, -w:] = 128
    return tri


# ----------------------------------------------------------------------------
# trimap_from_defocus


@pytest.mark.parametrize("r", [3.0, 6.7])
def test_robust_noise_disc_has_few_wrong_known_pixels(r):
    alpha, images = noise_scene(r, False)
    tri = trimap_from_defocus(*images, r, r)
    assert tri.dtype == np.uint8 and tri.shape == alpha.shape
    assert set(np.unique(tri)) <= {BACKGROUND, UNKNOWN, FOREGROUND}
    assert known_wrong(tri, alpha) < 0.005  # measured 0 at both radii
    unknown = np.mean(tri == UNKNOWN)  # measured 0.30 / 0.34
    mixed = np.mean((alpha > 0.05) & (alpha < 0.95))
    assert mixed < unknown < 0.4
    # A good part of each pure region is known.
    assert np.count_nonzero(tri == FOREGROUND) > 0.5 * np.count_nonzero(alpha >= 0.95)
    assert np.count_nonzero(tri == BACKGROUND) > 0.5 * np.count_nonzero(alpha <= 0.05)


@pytest.mark.parametrize("r", [3.0, 6.7])
def test_robust_thin_strands_are_unknown(r):
    alpha, images = noise_scene(r, True)
    tri = trimap_from_defocus(*images, r, r)
    strands = strand_pixels(alpha)
    assert strands.sum() > 200
    assert not np.any(tri[strands] == FOREGROUND)
    assert not np.any(tri[strands] == BACKGROUND)
    assert known_wrong(tri, alpha) < 0.005  # measured 0 at both radii
    assert np.mean(tri == UNKNOWN) < 0.45  # measured 0.36 / 0.42


@pytest.mark.parametrize("r", [3.0, 6.7])
def test_robust_strands_over_smooth_background_are_not_foreground(r):
    # Over a smooth background a thin opaque strand looks like textured
    # foreground to every local cue; only the erosion keeps it unknown.
    alpha, images = smooth_background_scene(r)
    tri = trimap_from_defocus(*images, r, r)
    assert not np.any(tri[strand_pixels(alpha, min_distance=8.0)] == FOREGROUND)
    assert known_wrong(tri, alpha) < 0.005  # measured 0 at both radii
    assert np.count_nonzero(tri == FOREGROUND) > 0.5 * np.count_nonzero(alpha >= 0.95)


@pytest.mark.parametrize("r", [3.0, 6.7])
def test_segmentation_labels_the_smooth_background_the_cues_leave_undecided(r):
    # Over a smooth ramp neither cue is present, so without the segmentation
    # the whole background stays unknown (the solver cannot constrain it);
    # the segmentation gives it its layer from the colours of the evidence.
    alpha, images = smooth_background_scene(r)
    far = ndimage.distance_transform_edt(alpha < 0.01) > 2 * r
    cues_only = trimap_from_defocus(*images, r, r, TrimapOptions(segment=False))
    segmented = trimap_from_defocus(*images, r, r)
    assert np.mean(cues_only[far] == BACKGROUND) < 0.05
    assert np.mean(segmented[far] == BACKGROUND) > 0.7
    assert known_wrong(segmented, alpha) < 0.005
    assert np.mean(segmented == UNKNOWN) < 0.6 * np.mean(cues_only == UNKNOWN)


@pytest.mark.parametrize("scene", ["smooth", "noise", "strands"])
def test_segmentation_never_overrules_the_cues_and_is_reproducible(scene):
    # A definite label of the cues is kept or made unknown, never flipped.
    alpha, images = {"smooth": lambda: smooth_background_scene(6.7), "noise": lambda: noise_scene(6.7, False),
                     "strands": lambda: noise_scene(6.7, True)}[scene]()
    cues_only = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(segment=False))
    segmented = trimap_from_defocus(*images, 6.7, 6.7)
    assert not np.any((cues_only == FOREGROUND) & (segmented == BACKGROUND))
    assert not np.any((cues_only == BACKGROUND) & (segmented == FOREGROUND))
    assert np.array_equal(segmented, trimap_from_defocus(*images, 6.7, 6.7))


def test_segmentation_gives_no_background_label_where_faint_structure_forbids_it_far_from_the_foreground():
    # Where the wide-window ratio test forbids background (here: everywhere),
    # the segmentation's background label survives only within reach of its
    # foreground (the spill of the foreground and the test's window), on the
    # pixels the cues left undecided; elsewhere nothing changes.
    from defocusmatte.trimap import _channels, _segment_undecided

    alpha, images = smooth_background_scene(6.7)
    opts = TrimapOptions()
    cues_only = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(segment=False))
    silent = np.ones(alpha.shape, bool)
    plain = _segment_undecided(_channels(images[0]), cues_only, silent, 6.7, opts)
    vetoed = _segment_undecided(_channels(images[0]), cues_only, silent, 6.7, opts, np.zeros(alpha.shape, bool))
    reach = 6.7 + opts.segment_band + 2.0 * opts.grow_ratio_sigma
    # the segmented foreground lies inside plain's foreground and unknown pixels
    near = ndimage.distance_transform_edt(plain == BACKGROUND) <= reach + 1.0
    kept = (vetoed == BACKGROUND) & (cues_only == UNKNOWN)
    assert np.count_nonzero(plain == BACKGROUND) > 2 * np.count_nonzero(vetoed == BACKGROUND)
    assert np.all(near[kept])
    assert np.all((vetoed == plain) | (vetoed == UNKNOWN))
    np.testing.assert_array_equal(plain, _segment_undecided(_channels(images[0]), cues_only, silent, 6.7, opts,
                                                            np.ones(alpha.shape, bool)))


def coat_scene(tex=0.1, seed=3):
    """Pinhole image and cue trimap of a brown body (definite foreground, with
    a little red in it), a dark red coat beside it that the cues left
    undecided, and a dark green background: definite at the right edge,
    undecided next to the body."""
    rng = np.random.default_rng(seed)
    green, brown, red = (0.02, 0.05, 0.03), (0.3, 0.15, 0.05), (0.06, 0.012, 0.01)
    P = np.empty((SIZE, SIZE, 3))
    P[:] = green
    P[:, 40:100] = brown
    P[:, :40] = red
    P[60:66, 40:64] = red
    P = np.clip(P * (1 + rng.uniform(-tex, tex, P.shape)), 0, 1).astype(np.float32)
    tri = np.full((SIZE, SIZE), UNKNOWN, np.uint8)
    tri[:, 46:96] = FOREGROUND
    tri[:, 112:] = BACKGROUND
    coat = np.zeros((SIZE, SIZE), bool)
    coat[:, :40] = True
    return P, tri, coat


def test_segmentation_starts_undecided_pixels_on_the_side_their_colour_favours():
    # GrabCut fits each layer's colours to the pixels it labels: an undecided
    # coat started as probable background teaches the background mixture its
    # colour and is then called background.  Started on the side the definite
    # pixels' colours favour, it is foreground, and the undecided background
    # next to it stays background.
    from defocusmatte.trimap import _segment_undecided

    P, tri, coat = coat_scene()
    silent = np.ones(tri.shape, bool)
    undecided_bg = ~coat & (tri == UNKNOWN) & (np.arange(SIZE) >= 100)[None, :]
    plain = _segment_undecided(P, tri, silent, 6.0, TrimapOptions(segment_colour_start=False))
    started = _segment_undecided(P, tri, silent, 6.0, TrimapOptions())
    assert np.mean(plain[coat] == BACKGROUND) > 0.5
    assert np.mean(started[coat] == FOREGROUND) > 0.9
    assert not np.any(started[coat] == BACKGROUND)
    assert np.mean(started[undecided_bg] == BACKGROUND) >= np.mean(plain[undecided_bg] == BACKGROUND)


def test_colour_log_likelihood_ratio_favours_each_layer_s_own_colours():
    from defocusmatte.io import linear_to_srgb8
    from defocusmatte.trimap import _colour_log_likelihood_ratio

    P, tri, coat = coat_scene()
    image = linear_to_srgb8(P)
    llr = _colour_log_likelihood_ratio(image, tri == FOREGROUND, tri == BACKGROUND)
    assert np.all(llr[tri == FOREGROUND] > 0) and np.all(llr[tri == BACKGROUND] < 0)
    assert np.mean(llr[coat] > 0) > 0.99  # the red the body holds a little of
    np.testing.assert_array_equal(llr, _colour_log_likelihood_ratio(image, tri == FOREGROUND, tri == BACKGROUND))
    none = np.zeros(tri.shape, bool)
    np.testing.assert_array_equal(_colour_log_likelihood_ratio(image, tri == FOREGROUND, none), 0.0)


def test_grow_reach_bounds_how_far_regions_grow_through_flat_pixels():
    # A textured left half and a flat right half of background: only growth
    # from the textured seeds can call the flat half background.
    rng = np.random.default_rng(4)
    alpha = np.zeros((SIZE, SIZE))
    alpha[40:88, 12:40] = 1.0
    fg = rng.uniform(0.2, 0.9, (SIZE, SIZE, 3))
    bg = np.full((SIZE, SIZE, 3), 0.3)
    bg[:, :SIZE // 2] = rng.uniform(0.05, 0.6, (SIZE, SIZE // 2, 3))
    images = render(alpha, fg, bg, 6.7, rng, 0.005)
    far = np.zeros((SIZE, SIZE), bool)
    far[:, SIZE // 2 + 30:] = True  # 30 px and more into the flat half
    # (the segmentation, which labels the flat half by its colour, is off: this is growth alone)
    free = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(grow_reach=None, segment=False))
    reach = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(grow_reach=10.0, segment=False))
    assert np.count_nonzero(free[far] == BACKGROUND) > 0.9 * far.sum()
    assert not np.any(reach[far] == BACKGROUND)
    assert known_wrong(reach, alpha) < 0.02


def test_pinhole_bg_radius_keeps_a_slightly_blurred_background_out_of_the_foreground_cue():
    # A real pinhole (f/12) blurs the background by about a pixel: a textured
    # background then differs from the background-focused image at every edge,
    # which looks like foreground structure unless the cue blurs I_B as much.
    rng = np.random.default_rng(0)
    alpha = scene_alpha(False)
    fg = rng.uniform(0.2, 0.9, (SIZE, SIZE, 3))
    bg = rng.uniform(0.05, 0.6, (SIZE, SIZE, 3))
    rig = [(0.0, 1.0, 0.25), (0.0, 6.7, 1.0), (6.7, 0.0, 1.0)]  # (fg blur, bg blur, weight)
    images = render(alpha, fg, bg, 6.7, rng, 0.005, rig)
    plain = trimap_from_defocus(*images, 6.7, 6.7)
    matched = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(pinhole_bg_radius=1.0))
    assert np.count_nonzero(plain == BACKGROUND) < 0.1 * np.count_nonzero(alpha == 0)
    assert np.count_nonzero(matched == BACKGROUND) > 0.5 * np.count_nonzero(alpha == 0)
    assert known_wrong(matched, alpha) < 0.01


def test_pull_gives_the_trimap_the_solver_s_pinhole_blur_unless_set():
    from defocusmatte.pipeline import trimap_options_for
    assert trimap_options_for(TrimapOptions(), {"pinhole_bg_radius": 0.9}).pinhole_bg_radius == 0.9
    assert trimap_options_for(None, {}).pinhole_bg_radius == 0.0
    assert trimap_options_for(TrimapOptions(pinhole_bg_radius=0.0), {"pinhole_bg_radius": 0.9}).pinhole_bg_radius == 0.0


def test_bg_colour_keeps_translucent_strands_over_a_smooth_background_unknown():
    # Strands with background-coloured gaps beside an opaque block, all over
    # a flat background (no background cue): the gaps show the colour of the
    # background next to them, so the strand region is no definite foreground.
    rng = np.random.default_rng(6)
    alpha = np.zeros((SIZE, SIZE))
    alpha[16:112, 8:40] = 1.0
    alpha[16:112, 40:76:7] = 1.0  # 1-px strands, 6-px gaps
    fg = rng.uniform(0.5, 0.95, (SIZE, SIZE, 3))
    fg[..., 2] *= 0.3
    bg = np.empty((SIZE, SIZE, 3))
    bg[:] = (0.15, 0.25, 0.6)
    bg[:, 100:] = rng.uniform(0.05, 0.6, (SIZE, SIZE - 100, 3))
    images = render(alpha, fg, bg, 6.7, rng, 0.005)
    strands = np.zeros((SIZE, SIZE), bool)
    strands[16:112, 41:76] = True
    # (the mixed-colour test off in both: it sees some of the same strands)
    plain = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(bg_colour_snr=0.0, mixed_alpha=0.0))
    coloured = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(bg_colour_snr=4.0, mixed_alpha=0.0))
    assert np.count_nonzero(plain[strands] == FOREGROUND) > 0.3 * strands.sum()
    # (measured 0.26: the strands' centre lies beyond bg_colour_reach of the definite background)
    assert np.count_nonzero(coloured[strands] == FOREGROUND) < 0.35 * np.count_nonzero(plain[strands] == FOREGROUND)
    assert known_wrong(coloured, alpha) < 0.6 * known_wrong(plain, alpha)
    # the opaque block stays, less its eroded margins (fg_erosion against the
    # background, smooth_erosion against the strands: at most (32 - 7 - 11) / 32)
    assert np.count_nonzero(coloured[16:112, 8:40] == FOREGROUND) > 0.4 * 96 * 32


def test_mixed_colour_test_makes_foreground_whose_colour_is_a_mix_with_the_smooth_background_unknown():
    # Columns: smooth background (blue) | a band labelled foreground whose
    # colour is a mix, alpha 0.5, of blue and orange | a band of the mix at
    # 0.95 | the foreground body (orange).  The first band becomes unknown
    # (and the foreground within fg_erosion of it); the 0.95 band is one of
    # the body's own colours (its palette), so the rest stays.
    import types
    from defocusmatte.trimap.robust import _mixed_colour_test
    height, width = 48, 160
    blue, orange = np.array([0.15, 0.25, 0.6]), np.array([0.8, 0.4, 0.1])
    share = np.zeros(width)
    share[40:60] = 0.5   # a mix, well below the bar
    share[60:80] = 0.95  # nearly the foreground's colour
    share[80:] = 1.0
    image = (share[:, None] * orange + (1 - share[:, None]) * blue)[None].repeat(height, 0)
    tri = np.full((height, width), FOREGROUND, np.uint8)
    tri[:, :30] = BACKGROUND
    tri[:, 30:40] = UNKNOWN
    cues = types.SimpleNamespace(P=image, b=np.zeros((height, width)), noise=np.full((height, width), 6 * 0.005 ** 2))
    options = TrimapOptions()
    out = _mixed_colour_test(cues, tri, options)
    assert np.all(out[:, 40:60] == UNKNOWN)
    erosion = int(math.ceil(options.fg_erosion))
    # (the colour is read through a Gaussian of sigma window_sigma = 2: the mix reaches a few px past column 60)
    assert np.all(out[:, 60:60 + erosion] == UNKNOWN) and np.all(out[:, 60 + erosion + 4:] == FOREGROUND)
    assert np.array_equal(out[:, :40], tri[:, :40])
    # a textured background (its cue present) shows translucency itself: no test there
    textured = types.SimpleNamespace(P=image, b=np.full((height, width), 10.0), noise=cues.noise)
    assert np.array_equal(_mixed_colour_test(textured, tri, options), tri)
    # two colours closer than bg_colour_snr x the noise: undecidable, nothing changes
    faint = types.SimpleNamespace(P=image, b=cues.b, noise=np.full((height, width), 10.0))
    assert np.array_equal(_mixed_colour_test(faint, tri, options), tri)


def test_grow_bg_ratio_keeps_background_growth_out_of_a_dark_faintly_textured_body():
    # A dark lower body whose texture is below every cue's own threshold, over
    # an equally dark, flat background, beside textured background: growth
    # from the textured seeds runs into the body unless the wide-window
    # comparison of |I_P - I_B|^2 with |I_P - I_F|^2 stops it.
    alpha, images = dark_body_scene()
    body = np.zeros((SIZE, SIZE), bool)
    body[60:112, 8:52] = True
    flat_bg = np.zeros((SIZE, SIZE), bool)  # true background as dark and flat as the body
    flat_bg[:, 56:64] = True
    flat_bg[116:, :64] = True
    # (the cross cue, which also sees that texture, is off, and so is the
    # segmentation, which cannot tell a body from a background of its colour:
    # this is the ratio test alone)
    plain = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(grow_bg_ratio=0.0, bg_colour_snr=0.0, cross_snr=0.0,
                                                                 segment=False))
    gated = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(bg_colour_snr=0.0, cross_snr=0.0, segment=False))
    assert np.count_nonzero(plain[body] == BACKGROUND) > 0.15 * body.sum()
    assert np.count_nonzero(gated[body] == BACKGROUND) < 0.5 * np.count_nonzero(plain[body] == BACKGROUND)
    assert known_wrong(gated, alpha) < 0.6 * known_wrong(plain, alpha)
    # flat background with nothing in front keeps its label
    assert np.count_nonzero(gated[flat_bg] == BACKGROUND) >= np.count_nonzero(plain[flat_bg] == BACKGROUND) - 0.02 * flat_bg.sum()


def test_faint_foreground_flags_structure_both_differences_share_and_little_noise():
    from defocusmatte.trimap import _faint_foreground
    rng = np.random.default_rng(0)
    n, sigma = 256, 0.01
    d_pinhole = rng.normal(0.0, sigma * math.sqrt(2.0), (n, n, 3))  # two sensors' noise
    d_focused = rng.normal(0.0, sigma, (n, n, 3))  # one sensor's
    noise = np.full((n, n), 2 * 3 * sigma ** 2)  # the energy of d_pinhole
    lum = rng.uniform(0.0, 1.0, (n, n))
    opts = TrimapOptions()
    assert _faint_foreground(d_pinhole, d_focused, noise, lum, opts, 0.0, 6.7).mean() < 0.01
    line = np.zeros((n, n, 3))
    line[:, n // 2] = 2.0 * sigma  # a 1-px line at 2 sigma per channel
    seen = _faint_foreground(d_pinhole + line, d_focused + line, noise, lum, opts, 0.0, 6.7)
    assert seen[:, n // 2].mean() > 0.9
    assert seen[:, : n // 2 - 8].mean() < 0.01
    # a difference of opposite sign in the two is no foreground
    assert not _faint_foreground(d_pinhole + line, d_focused - line, noise, lum, opts, 0.0, 6.7)[:, n // 2].any()
    # noise-free, judged against the noise floor: the line and the reach of
    # the high-pass and window around it (about 8 px), nothing farther
    zero = np.zeros((n, n, 3))
    clean = _faint_foreground(zero + line, zero + line, np.full((n, n), 2 * 3 * 2e-4 ** 2), lum, opts, 0.0, 6.7)
    assert clean[:, n // 2].all() and not clean[:, : n // 2 - 12].any() and not clean[:, n // 2 + 12:].any()


def test_faint_foreground_reads_a_larger_spread_off_its_negative_half_and_ignores_smooth_spill():
    from defocusmatte.trimap import _faint_foreground
    rng = np.random.default_rng(2)
    n, sigma = 256, 0.01
    d_pinhole = rng.normal(0.0, sigma * math.sqrt(2.0), (n, n, 3))
    d_focused = rng.normal(0.0, sigma, (n, n, 3))
    lum = rng.uniform(0.0, 1.0, (n, n))
    opts = TrimapOptions()
    # the energy cues' noise estimate four times too low: the negative half shows it
    low = np.full((n, n), 0.25 * 2 * 3 * sigma ** 2)
    assert _faint_foreground(d_pinhole, d_focused, low, lum, opts, 0.0, 6.7).mean() < 0.01
    # a smooth bump of 10 sigma shared by both (blurred foreground spill) is no structure
    yy, xx = np.mgrid[0:n, 0:n]
    bump = (10 * sigma * np.exp(-((yy - n / 2) ** 2 + (xx - n / 2) ** 2) / (2 * 12.0 ** 2)))[..., None]
    noise = np.full((n, n), 2 * 3 * sigma ** 2)
    assert _faint_foreground(d_pinhole + bump, d_focused + bump, noise, lum, opts, 0.0, 6.7).mean() < 0.01


@pytest.mark.parametrize("pinhole_radius, focused_radius", [(0.0, 1.0), (1.0, 1.0), (0.0, 1.5)])
def test_shared_noise_bias_matches_simulated_noise(pinhole_radius, focused_radius):
    # Both differences subtract a blur of I_B, so both carry its noise.
    from defocusmatte.model import disk_filter
    from defocusmatte.trimap import _blur, _highpass, _highpass_noise_gain, _shared_noise_bias
    rng = np.random.default_rng(3)
    n, sigma = 384, 0.01
    n_p, n_f, n_b = (rng.normal(0.0, sigma, (n, n, 3)).astype(np.float32) for _ in range(3))
    blur = lambda image, r: np.asarray(disk_filter(image, r), np.float64) if r > 0 else image.astype(np.float64)
    d_pinhole = n_p - blur(n_b, pinhole_radius)
    d_focused = n_f - blur(n_b, focused_radius)
    unit = 2 * 3 * sigma ** 2 * _highpass_noise_gain(2.0)
    agree = _blur(np.sum(_highpass(d_pinhole, 2.0) * _highpass(d_focused, 2.0), axis=2) / unit, 2.0)
    bias = _shared_noise_bias(2.0, pinhole_radius, focused_radius)
    assert bias > 0.04
    assert agree[16:-16, 16:-16].mean() == pytest.approx(bias, abs=0.01)


@pytest.mark.parametrize("rf, rb", [(3.0, 1.0), (6.7, 1.2)])
def test_cross_cue_keeps_the_background_when_the_background_blur_is_small(rf, rb):
    # With a small r_B, I_F - I_B (x) disk(r_B) carries much of I_B's noise,
    # as I_P - I_B does: uncorrected, that shared noise reads as agreement.
    rng = np.random.default_rng(3)
    alpha = disc_alpha((SIZE, SIZE), CENTRE, DISC_RADIUS)
    fg = rng.uniform(0.2, 0.9, (SIZE, SIZE, 3))
    bg = rng.uniform(0.05, 0.6, (SIZE, SIZE, 3))
    images = render(alpha, fg, bg, rf, rng, 0.005, reference.three_sensor_rig(rf, rb))
    plain = trimap_from_defocus(*images, rf, rb, TrimapOptions(cross_snr=0.0))
    crossed = trimap_from_defocus(*images, rf, rb)
    assert np.count_nonzero(crossed == BACKGROUND) > 0.85 * np.count_nonzero(plain == BACKGROUND)
    assert known_wrong(crossed, alpha) <= known_wrong(plain, alpha)


def test_white_agreement_spread_matches_simulated_noise():
    from defocusmatte.trimap import _blur, _highpass, _highpass_noise_gain, _white_agreement_spread2
    rng = np.random.default_rng(1)
    n, sigma = 384, 0.01
    d_pinhole = rng.normal(0.0, sigma * math.sqrt(2.0), (n, n, 3))  # two sensors' noise
    d_focused = rng.normal(0.0, sigma, (n, n, 3))  # one sensor's
    unit = 2 * 3 * sigma ** 2 * _highpass_noise_gain(2.0)
    agree = _blur(np.sum(_highpass(d_pinhole, 2.0) * _highpass(d_focused, 2.0), axis=2) / unit, 2.0)
    assert agree[16:-16, 16:-16].std() == pytest.approx(math.sqrt(_white_agreement_spread2(2.0, 2.0, 3)), rel=0.05)


def test_cross_cue_keeps_faint_strands_over_a_textured_background_out_of_the_background():
    # Long 1.5-px strands of alpha 0.1 leave an opaque disc across a textured
    # background: at 2 % noise no energy cue sees them, but they are sharp in
    # both I_P - I_B and I_F - I_B (x) disk(r_B).
    rng = np.random.default_rng(1)
    disc = disc_alpha((SIZE, SIZE), CENTRE, DISC_RADIUS)
    strands = np.zeros((SIZE, SIZE))
    cy, cx = CENTRE
    for ang in STRAND_ANGLES:
        p0 = (cy + 0.2 * SIZE * math.sin(ang), cx + 0.2 * SIZE * math.cos(ang))
        p1 = (cy + 0.8 * SIZE * math.sin(ang + 0.1), cx + 0.8 * SIZE * math.cos(ang + 0.1))
        strands = np.maximum(strands, strand_alpha((SIZE, SIZE), p0, p1, 1.5, 0.1))
    alpha = np.maximum(disc, np.where(disc > 0, 0.0, strands))
    fg = rng.uniform(0.2, 0.9, (SIZE, SIZE, 3))
    bg = rng.uniform(0.05, 0.6, (SIZE, SIZE, 3))
    images = render(alpha, fg, bg, 6.7, rng, 0.02)
    faint = strand_pixels(alpha, 4.0) & (alpha > 0.05)
    plain = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(cross_snr=0.0))
    crossed = trimap_from_defocus(*images, 6.7, 6.7)
    assert np.count_nonzero(plain[faint] == BACKGROUND) > 0.5 * faint.sum()
    # (with the default 2-px margin some strand edges stay background: about a quarter)
    assert np.count_nonzero(crossed[faint] == BACKGROUND) < 0.4 * np.count_nonzero(plain[faint] == BACKGROUND)
    assert known_wrong(crossed, alpha) < 0.45 * known_wrong(plain, alpha)
    # background far from every strand keeps its label
    far = ndimage.distance_transform_edt(alpha == 0) > 12
    assert np.count_nonzero(crossed[far] == BACKGROUND) > 0.9 * np.count_nonzero(plain[far] == BACKGROUND)
    # and so does background with nothing faint in front (noise hardly trips the test)
    images = render(disc, fg, bg, 6.7, rng, 0.02)
    plain = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(cross_snr=0.0))
    crossed = trimap_from_defocus(*images, 6.7, 6.7)
    assert np.count_nonzero(crossed == BACKGROUND) > 0.8 * np.count_nonzero(plain == BACKGROUND)


@pytest.mark.parametrize("r", [3.0, 6.7])
def test_literal_paper_method_misses_strands(r):
    alpha, images = noise_scene(r, True)
    tri = trimap_from_defocus(*images, r, r, TrimapOptions(method="paper"))
    assert np.any(tri[strand_pixels(alpha)] == BACKGROUND)


@pytest.mark.parametrize("r", [3.0, 6.7])
@pytest.mark.parametrize("strands", [False, True])
def test_paper_method_equals_transcription_of_eqs_8_to_12(r, strands):
    _, images = noise_scene(r, strands)
    tri = trimap_from_defocus(*images, r, r, TrimapOptions(method="paper"))
    np.testing.assert_array_equal(tri, paper_transcription(images[1], images[2], r, r))


def test_paper_method_uses_the_larger_radius():
    _, images = noise_scene(3.0, False)
    tri = trimap_from_defocus(*images, 3.0, 5.0, TrimapOptions(method="paper"))
    np.testing.assert_array_equal(tri, paper_transcription(images[1], images[2], 3.0, 5.0))


@pytest.mark.parametrize("r", [3.0, 6.7])
def test_paper_method_is_right_on_noise_on_noise(r):
    alpha, images = noise_scene(r, False)
    tri = trimap_from_defocus(*images, r, r, TrimapOptions(method="paper"))
    assert known_wrong(tri, alpha) < 0.01
    assert np.count_nonzero(tri == FOREGROUND) > 0 and np.count_nonzero(tri == BACKGROUND) > 0


def test_border_strip_is_unknown_paper_by_default_robust_on_request():
    _, images = noise_scene(6.7, False)
    paper = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(method="paper"))
    assert np.all(paper[:7] == UNKNOWN) and np.all(paper[:, -7:] == UNKNOWN)
    robust = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(border=5))
    assert np.all(robust[:5] == UNKNOWN) and np.all(robust[-5:] == UNKNOWN)
    assert np.all(robust[:, :5] == UNKNOWN) and np.all(robust[:, -5:] == UNKNOWN)
    assert np.any(trimap_from_defocus(*images, 6.7, 6.7)[:5] != UNKNOWN)


def test_robust_accepts_a_given_noise_level_and_noise_free_images():
    alpha, images = noise_scene(3.0, True)
    tri = trimap_from_defocus(*images, 3.0, 3.0, TrimapOptions(noise_sigma=0.005))
    assert known_wrong(tri, alpha) < 0.02
    alpha, images = noise_scene(3.0, True, noise=0.0)
    tri = trimap_from_defocus(*images, 3.0, 3.0)
    assert known_wrong(tri, alpha) < 0.02
    assert np.any(tri == FOREGROUND) and np.any(tri == BACKGROUND)


@pytest.mark.parametrize("r", [3.0, 6.7])
def test_cross_cue_on_noise_free_images_keeps_background_away_from_the_strands(r):
    # With no noise the tails of the strands' high-pass and window correlate
    # in both differences far above the noise floor; judged at the energy
    # cues' noise level, background clear of the strands keeps its label.
    alpha, images = noise_scene(r, True, noise=0.0)
    far = ndimage.distance_transform_edt(alpha <= 0) > 2 * r + 2
    plain = trimap_from_defocus(*images, r, r, TrimapOptions(cross_snr=0.0))
    crossed = trimap_from_defocus(*images, r, r)
    assert np.count_nonzero(crossed[far] == BACKGROUND) > 0.9 * np.count_nonzero(plain[far] == BACKGROUND)
    assert known_wrong(crossed, alpha) <= known_wrong(plain, alpha)


def test_grey_images_work():
    alpha, images = noise_scene(3.0, False)
    grey = [i.mean(axis=2) for i in images]
    tri = trimap_from_defocus(*grey, 3.0, 3.0)
    assert tri.shape == alpha.shape
    assert known_wrong(tri, alpha) < 0.02


def test_inputs_are_not_modified():
    _, images = noise_scene(3.0, False)
    copies = [i.copy() for i in images]
    trimap_from_defocus(*images, 3.0, 3.0)
    trimap_from_defocus(*images, 3.0, 3.0, TrimapOptions(method="paper"))
    for i, c in zip(images, copies):
        np.testing.assert_array_equal(i, c)


def test_bad_inputs_raise_value_error():
    _, images = noise_scene(3.0, False)
    p, f, b = images
    with pytest.raises(ValueError, match="same shape"):
        trimap_from_defocus(p, f, b[:-1], 3.0, 3.0)
    with pytest.raises(ValueError, match="rf must be a finite number of pixels >= 0"):
        trimap_from_defocus(p, f, b, -1.0, 3.0)
    with pytest.raises(ValueError, match="rb must be a finite number of pixels >= 0"):
        trimap_from_defocus(p, f, b, 3.0, float("nan"))
    with pytest.raises(ValueError, match="method"):
        trimap_from_defocus(p, f, b, 3.0, 3.0, TrimapOptions(method="magic"))
    with pytest.raises(ValueError, match="NaN"):
        bad = p.copy()
        bad[3, 3, 0] = np.nan
        trimap_from_defocus(bad, f, b, 3.0, 3.0)
    with pytest.raises(ValueError):
        trimap_from_defocus(p[..., :2], f[..., :2], b[..., :2], 3.0, 3.0)
    with pytest.raises(ValueError):
        TrimapOptions(fg_erosion=-1.0).check()
    with pytest.raises(ValueError, match="grow_reach"):
        TrimapOptions(grow_reach=-1.0).check()
    with pytest.raises(ValueError, match="pinhole_bg_radius"):
        TrimapOptions(pinhole_bg_radius=-1.0).check()
    with pytest.raises(ValueError, match="grow_bg_ratio"):
        TrimapOptions(grow_bg_ratio=-1.0).check()
    with pytest.raises(ValueError, match="grow_ratio_sigma"):
        TrimapOptions(grow_ratio_sigma=0.0).check()
    with pytest.raises(ValueError, match="cross_snr"):
        TrimapOptions(cross_snr=-1.0).check()
    with pytest.raises(ValueError, match="cross_window"):
        TrimapOptions(cross_window=0.0).check()
    with pytest.raises(ValueError, match="cross_snr"):
        TrimapOptions(cross_snr=None).check()
    for value in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="mixed_alpha"):
            TrimapOptions(mixed_alpha=value).check()
    with pytest.raises(ValueError, match="mixed_scale"):
        TrimapOptions(mixed_scale=0.0).check()


# ----------------------------------------------------------------------------
# refine_trimap


def test_refine_trimap_marks_fractional_alpha_and_its_neighbourhood_unknown():
    alpha = disc_alpha((96, 96), (48, 48), 25)
    alpha = ndimage.gaussian_filter(alpha, 1.5)  # a soft edge
    alpha[10, 10] = 0.5  # an isolated fractional pixel in the background
    opts = TrimapOptions(refine_margin=4.0)
    tri = refine_trimap(alpha, opts)
    fractional = (alpha >= opts.refine_low) & (alpha <= opts.refine_high)
    assert np.all(tri[fractional] == UNKNOWN)
    near = ndimage.distance_transform_edt(~fractional) <= opts.refine_margin
    assert np.all(tri[near] == UNKNOWN)
    assert np.all(tri[ndimage.distance_transform_edt(alpha > opts.refine_high) > 5] == FOREGROUND)
    assert np.all(tri[ndimage.distance_transform_edt(alpha < opts.refine_low) > 5] == BACKGROUND)
    assert tri[48, 48] == FOREGROUND and tri[90, 90] == BACKGROUND


def test_refine_trimap_margin_and_small_regions():
    alpha = np.zeros((80, 80))
    alpha[20:60, 20:60] = 1.0
    alpha[2:10, 68:76] = 1.0  # 64 opaque pixels: too few left known after a margin of 1
    wide = refine_trimap(alpha, TrimapOptions(refine_margin=10.0))
    narrow = refine_trimap(alpha, TrimapOptions(refine_margin=1.0))
    assert np.count_nonzero(wide == UNKNOWN) > np.count_nonzero(narrow == UNKNOWN)
    assert wide[40, 40] == FOREGROUND and wide[40, 25] == UNKNOWN and wide[40, 14] == UNKNOWN
    assert narrow[40, 25] == FOREGROUND and narrow[40, 14] == BACKGROUND
    assert np.all(narrow[2:10, 68:76] == UNKNOWN)
    kept = refine_trimap(alpha, TrimapOptions(refine_margin=1.0, min_region=1))
    assert kept[5, 71] == FOREGROUND
    # With the PSF radius a border strip of that width is unknown.
    strip = refine_trimap(alpha, TrimapOptions(refine_margin=1.0), radius=6.7)
    assert np.all(strip[:7] == UNKNOWN) and np.all(strip[:, -7:] == UNKNOWN) and strip[10, 10] == BACKGROUND
    assert np.all(refine_trimap(alpha, TrimapOptions(border=2.0), radius=6.7)[2:7, 10] == BACKGROUND)


def test_refine_trimap_after_a_first_trimap_is_tighter():
    alpha, images = noise_scene(6.7, True)
    first = trimap_from_defocus(*images, 6.7, 6.7)
    second = refine_trimap(alpha)  # as if the first solve had been exact
    assert np.count_nonzero(second == UNKNOWN) < np.count_nonzero(first == UNKNOWN)
    assert known_wrong(second, alpha) == 0.0
    with pytest.raises(ValueError):
        refine_trimap(alpha[..., None])


# ----------------------------------------------------------------------------
# read_trimap / validate_trimap


def test_read_trimap_uint8_anything_but_0_and_255_is_unknown():
    raw = np.array([[0, 1, 127, 128], [129, 200, 254, 255]], np.uint8)
    out = read_trimap(raw)
    assert out.dtype == np.uint8
    np.testing.assert_array_equal(out, [[0, 128, 128, 128], [128, 128, 128, 255]])


def test_read_trimap_other_types():
    np.testing.assert_array_equal(read_trimap(np.array([[0, 300, 65535]], np.uint16)), [[0, 128, 255]])
    np.testing.assert_array_equal(read_trimap(np.array([[0.0, 0.5, 1.0]])), [[0, 128, 255]])
    np.testing.assert_array_equal(read_trimap(np.array([[0.0, 128.0, 255.0]], np.float32)), [[0, 128, 255]])
    np.testing.assert_array_equal(read_trimap(np.array([[False, True]])), [[0, 255]])
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[0, 0] = 255
    rgb[1, 1] = 100
    np.testing.assert_array_equal(read_trimap(rgb), [[255, 0], [0, 128]])
    with pytest.raises(ValueError):
        read_trimap(np.zeros(5, np.uint8))
    with pytest.raises(ValueError, match="NaN"):
        read_trimap(np.array([[0.0, np.nan]]))


def test_validate_trimap_accepts_three_labels_and_rejects_the_rest():
    good = np.array([[0, 128], [255, 128]], np.uint8)
    assert validate_trimap(good) is good
    assert validate_trimap(good.astype(np.int32)).dtype == np.uint8
    validate_trimap(good, shape=(2, 2, 3))
    with pytest.raises(ValueError, match="trimap has no unknown pixels"):
        validate_trimap(np.array([[0, 255]], np.uint8))
    with pytest.raises(ValueError, match="trimap has no known pixels"):
        validate_trimap(np.full((3, 3), 128, np.uint8))
    with pytest.raises(ValueError, match="0, 128 or 255"):
        validate_trimap(np.array([[0, 100, 128]], np.uint8))
    with pytest.raises(ValueError, match="2-D"):
        validate_trimap(np.zeros((2, 2, 3), np.uint8))
    with pytest.raises(ValueError, match="shape"):
        validate_trimap(good, shape=(3, 2))
    # An automatic trimap of a real scene is valid.
    _, images = noise_scene(3.0, False)
    validate_trimap(trimap_from_defocus(*images, 3.0, 3.0), shape=images[0].shape)


def test_segmentation_takes_its_background_label_where_only_the_background_cue_shows():
    # Over a smooth background with faint texture of its own (a curved
    # gradient), the background cue is present but below a seed's threshold:
    # the pixels are not silent.  The segmentation's background label agrees
    # with that cue and is taken where no foreground structure is seen; its
    # foreground label still needs both cues silent.
    from defocusmatte.trimap import _channels, _segment_undecided

    alpha, images = smooth_background_scene(6.7)
    cues_only = trimap_from_defocus(*images, 6.7, 6.7, TrimapOptions(segment=False))
    P = _channels(images[0])
    not_silent = np.zeros(alpha.shape, bool)
    from_fg = ndimage.distance_transform_edt(alpha < 0.01)
    only_bg_shows = from_fg > 3  # no foreground structure farther out
    far = from_fg > 2 * 6.7
    opts = TrimapOptions(segment_ratio_test=False)
    taken = _segment_undecided(P, cues_only, not_silent, 6.7, opts, None, only_bg_shows)
    np.testing.assert_array_equal(_segment_undecided(P, cues_only, not_silent, 6.7, opts), cues_only)
    assert np.mean(taken[far & (cues_only == UNKNOWN)] == BACKGROUND) > 0.7
    assert not np.any((taken == FOREGROUND) & (cues_only != FOREGROUND))
    assert known_wrong(taken, alpha) < 0.005


def test_colour_foreground_probability_follows_each_layer_s_colours():
    from defocusmatte.trimap import colour_foreground_probability
    rng = np.random.default_rng(0)
    image = np.empty((40, 60, 3), np.float32)
    image[:, :30] = [0.8, 0.1, 0.1]  # red foreground on the left, blue background on the right
    image[:, 30:] = [0.1, 0.1, 0.8]
    image += rng.normal(0, 0.01, image.shape).astype(np.float32)
    tri = np.full((40, 60), 128, np.uint8)
    tri[:, :10] = 255
    tri[:, -10:] = 0
    prob = colour_foreground_probability(np.clip(image, 0, 1), tri)
    assert prob.dtype == np.float32 and prob.shape == (40, 60)
    assert prob[:, 10:30].min() > 0.9 and prob[:, 30:50].max() < 0.1
    tri[:, -10:] = 128
    tri[:2, -2:] = 0  # too few background pixels to fit a mixture
    assert colour_foreground_probability(image, tri) is None


# ----------------------------------------------------------------------------
# each robust stage earns its place: a scene where switching it off breaks the trimap
# (found by benchmarks/adhoc/trimap_ablation.py on the tuning scenes and a search over the
# synthetic scenes below; known wrong share and unknown share, default -> stage off)


def _dark_base_scene(background):
    """The noise scene (seed 3) with an opaque, flat, near-black base along
    the bottom of its logo and a near-black patch in the background at the
    left: the base is texture-less, so only growth from the textured
    foreground reaches it, and colour alone would call it background."""
    from defocusmatte import synth
    from defocusmatte.synth.scenes.scene import Scene
    base = synth.make_scene("noise", 120, 160, seed=3, background=background)
    alpha, fg, bg = base.alpha.copy(), base.foreground.copy(), base.background.copy()
    height, width = alpha.shape
    yy, xx = np.mgrid[:height, :width]
    dark_base = (yy > 0.8 * height) & (np.abs(xx - width / 2) < 0.3 * width)
    alpha[dark_base] = 1.0
    fg[dark_base] = 0.02
    bg[(xx < 0.15 * width) & (yy > 0.5 * height)] = 0.03
    return Scene("dark_base", alpha, fg, bg, 3)


@functools.lru_cache(maxsize=None)
def _thin_lens_scene(name, background, r, noise, seed=3):
    from defocusmatte import synth
    if name == "dark_base":
        scene = _dark_base_scene(background)
    else:
        scene = synth.make_scene(name, 120, 160, seed=seed, background=background)
    camera = synth.camera_for_radius(r)
    sensors = synth.render_thin_lens(scene, camera, seed=seed)
    if noise:
        sensors = synth.degrade(sensors, synth.DegradeOptions(shot_noise=noise, read_noise=noise / 4), seed=seed)
    return scene.alpha, sensors, camera.radii()


STAGES = [
    # (the stage off, scene, what is measured, bound; measured default / off)
    # fg seeds with faint background over a wide window dropped: hair over a smooth background
    ({"translucency_sigma": 0.0}, ("hair", "smooth", 3.0, 0.0), "known_wrong", 0.01),  # 0.0000 / 0.130
    # definite fg eroded: the noise disc's edge over a smooth background
    ({"fg_erosion": 0.0}, ("noise", "smooth", 3.0, 0.0), "known_wrong", 0.005),  # 0.0027 / 0.0083
    # farther still from pixels with no bg cue: strands over a smooth background
    ({"smooth_erosion": 0.0}, ("hair", "smooth", 10.0, 0.003), "known_wrong", 0.10),  # 0.080 / 0.127
    # the segmentation's background label also where no cue sees foreground structure
    ({"segment_visible_bg": False}, ("noise", "smooth", 10.0, 0.003), "unknown_share", 0.42),  # 0.315 / 0.533
    # fg seeds grow through flat pixels: a flat near-black base, with near-black background beside it
    ({"grow_fg": 0.0}, ("dark_base", "texture", 6.7, 0.01), "known_wrong", 0.01),  # 0 / 0.041
    # definite fg whose colour is a mix with the smooth background's: hair over it, 1 % noise
    ({"mixed_alpha": 0.0}, ("hair", "smooth", 10.0, 0.01, 4), "known_wrong", 0.15),  # 0.090 / 0.218
]


@pytest.mark.parametrize("off, scene, measure, bound", STAGES, ids=[next(iter(s[0])) for s in STAGES])
def test_each_robust_stage_is_needed_on_some_scene(off, scene, measure, bound):
    from defocusmatte import metrics
    import dataclasses
    alpha, sensors, (rf, rb) = _thin_lens_scene(*scene)
    options = TrimapOptions(pinhole_bg_radius=rb * 1.6 / 12)  # the rig's pinhole f/12 blur, as pull passes it
    on = metrics.trimap_errors(trimap_from_defocus(*sensors, rf, rb, options), alpha)[measure]
    without = metrics.trimap_errors(trimap_from_defocus(*sensors, rf, rb, dataclasses.replace(options, **off)),
                                    alpha)[measure]
    assert on < bound < without, (on, without)



def _gap_over_fine_weave(noise):
    """`solver_scenes.arch_over_fine_weave` with its 40 px gap: (alpha, sensors, rf, rb, pinhole blur, gap)."""
    from solver_scenes import arch_over_fine_weave
    alpha, sensors, camera, gap = arch_over_fine_weave(noise)
    return (alpha, sensors, *camera.radii(), camera.pinhole_background_radius(), gap)


def test_background_textured_in_the_background_focused_image_alone_is_labelled_background():
    # Tuning x19 (GT03 over the fine weave, pinhole blur 1.37 px, 1.5 % noise): the bg cue |I_P - I_F|^2
    # found no background anywhere and the colour segmentation alone labelled it, leaving the face unknown
    # (SAD 2.99x closed form's; with the I_B test 0.93x).  The cues alone here (no segmentation), at 1.5 %
    # noise: without the I_B test they label no background at all.
    from defocusmatte import metrics
    alpha, sensors, rf, rb, blur, gap = _gap_over_fine_weave(0.015)
    options = TrimapOptions(pinhole_bg_radius=blur, segment=False)
    with_test = trimap_from_defocus(*sensors, rf, rb, options)
    without = trimap_from_defocus(*sensors, rf, rb, dataclasses.replace(options, fine_background=False))
    background = alpha == 0
    assert np.mean(without[background] == BACKGROUND) < 0.05  # measured 0
    assert np.mean(with_test[background] == BACKGROUND) > 0.5  # measured 0.68
    assert np.mean(with_test[gap] == BACKGROUND) > 0.4  # the gap's middle, beyond r_F of both legs: 0.53
    assert metrics.trimap_errors(with_test, alpha)["known_wrong"] < 0.002  # measured 0
    # A registered rig (sensors resampled: `pinholes` given, here the identity round trip) is read alike, with
    # its registration's allowance (tuning --align, 16 scenes: mean ratio to the ideal rig the same either way,
    # better on the fine weave behind a wide pinhole blur)
    registered = trimap_from_defocus(*sensors, rf, rb, options, pinholes=(sensors[0], sensors[0]))
    assert np.mean(registered[background] == BACKGROUND) > 0.5

def test_segmentation_does_not_trust_the_colours_of_a_small_patch_of_smooth_background(monkeypatch):
    # Tuning g10 / g2 / g4: over a smooth sky the cues label only a small patch of background (0.3 % of
    # the frame) and a little sky as foreground.  A colour mixture fitted to that patch holds one of the
    # sky's colours; the foreground's, with its few sky pixels, explains the rest of the sky better, so the
    # segmentation started the sky as foreground and kept it.  Each layer's definite pixels must now cover
    # COLOUR_MIN_SHARE of the frame before its colours are modelled.
    from defocusmatte.trimap import segmentation

    h, w = 120, 160
    y, x = np.mgrid[0:h, 0:w] / np.array([h, w], float)[:, None, None]
    image = np.stack([0.10 + 0.25 * x, 0.25 + 0.35 * y, 0.6 + 0.1 * x], axis=-1)  # a smooth sky gradient
    opaque = np.zeros((h, w), bool)
    opaque[30:110, 50:110] = True
    rng = np.random.default_rng(0)
    image[opaque] = np.clip(rng.normal((0.7, 0.45, 0.2), 0.08, (opaque.sum(), 3)), 0, 1)
    tri = np.full((h, w), UNKNOWN, np.uint8)
    tri[40:100, 60:100] = FOREGROUND
    tri[35:40, 40:60] = FOREGROUND  # sky the cues called foreground
    tri[0:8, 0:12] = BACKGROUND  # the definite background: 0.5 % of the frame, in one corner
    silent = np.ones((h, w), bool)
    image = image.astype(np.float32)
    labels = segmentation._segment_undecided(image, tri, silent, 3.0, TrimapOptions())
    sky = ~opaque
    assert np.mean(labels[sky] == FOREGROUND) < 0.01  # measured 0
    assert np.mean(labels[sky] == BACKGROUND) > 0.8  # measured 0.876
    monkeypatch.setattr(segmentation, "COLOUR_MIN_SHARE", 0.0)  # trusting the patch: the sky is foreground
    trusting = segmentation._segment_undecided(image, tri, silent, 3.0, TrimapOptions())
    assert np.mean(trusting[sky] == FOREGROUND) > 0.9  # measured 0.981


def test_segmentation_runs_on_threads_give_the_serial_runs_labels(monkeypatch):
    # The GrabCut runs (and the two colour mixtures) go on threads; OpenCV's random generator is per
    # thread, so each run must still give what it gives alone.  The image's layers overlap in colour
    # so that the seed changes the labels (a shared generator would mix the runs' draws).
    import cv2

    from defocusmatte.trimap import segmentation

    rng = np.random.default_rng(3)
    h, w = 120, 160
    image = np.clip(rng.normal(0.4, 0.2, (h, w, 3)), 0, 1)
    image[:, : w // 2] = np.clip(image[:, : w // 2] * [1.2, 0.9, 0.8], 0, 1)
    image8 = segmentation._srgb8(image.astype(np.float32))
    mask = np.full((h, w), cv2.GC_PR_BGD, np.uint8)
    mask[40:80, 10:50] = cv2.GC_FGD
    mask[40:80, 120:150] = cv2.GC_BGD
    seeds = list(range(6))
    alone = [segmentation._grabcut_foreground(image8, mask, seed, 5) for seed in seeds]
    assert any(np.any(run != alone[0]) for run in alone[1:])
    from defocusmatte.video import executors

    monkeypatch.setattr(executors, "available_cores", lambda: 4)
    for _ in range(3):
        threaded = segmentation._in_parallel(
            [lambda seed=seed: segmentation._grabcut_foreground(image8, mask, seed, 5) for seed in seeds])
        for run, serial in zip(threaded, alone):
            np.testing.assert_array_equal(run, serial)
    fg, bg = mask == cv2.GC_FGD, mask == cv2.GC_BGD
    threaded_ratio = segmentation._colour_log_likelihood_ratio(image8, fg, bg)
    monkeypatch.setattr(executors, "available_cores", lambda: 1)
    np.testing.assert_array_equal(threaded_ratio, segmentation._colour_log_likelihood_ratio(image8, fg, bg))


def test_segmentation_keeps_only_the_labels_every_random_start_agrees_on(monkeypatch):
    # GrabCut's colour mixtures start from a random k-means; where colours barely separate the layers a
    # different start flips whole regions (tuning x48, demosaiced: 0.06 % or 3.76 % of the frame called
    # background over the foreground, by the seed alone).  With segment_runs starts, an undecided
    # pixel keeps a label only where all runs give it.  Here a stand-in GrabCut labels the left half
    # foreground from every start and a block next to it foreground only from the first.
    import cv2

    from defocusmatte.trimap import segmentation

    import threading

    h, w = 60, 80
    seeds = threading.local()  # the runs may go on threads: each its own seed, as OpenCV's generator
    monkeypatch.setattr(cv2, "setRNGSeed", lambda seed: setattr(seeds, "last", seed))

    def grab_cut(image, mask, *args):
        mask[:] = cv2.GC_PR_BGD
        mask[:, : w // 2] = cv2.GC_PR_FGD
        if seeds.last == 0:
            mask[10:30, 40:70] = cv2.GC_PR_FGD
        return mask

    monkeypatch.setattr(cv2, "grabCut", grab_cut)
    tri = np.full((h, w), UNKNOWN, np.uint8)
    tri[20:40, 5:25] = FOREGROUND
    silent = np.ones((h, w), bool)
    image = np.full((h, w, 3), 0.3)
    block = np.zeros((h, w), bool)
    block[14:26, 44:66] = True  # (the block, away from its own boundary band)
    opts = TrimapOptions(segment_colour_start=False, segment_band=2.0)
    one = segmentation._segment_undecided(image, tri, silent, 3.0, dataclasses.replace(opts, segment_runs=1))
    three = segmentation._segment_undecided(image, tri, silent, 3.0, opts)
    assert np.all(one[block] == FOREGROUND)
    assert np.all(three[block] == UNKNOWN)
    settled = np.zeros((h, w), bool)
    settled[5:55, 5:33] = True  # the left half, away from the band
    assert np.all(three[settled] == FOREGROUND) and np.all(one[settled] == FOREGROUND)
    assert np.all(three[40:55, 45:75] == BACKGROUND) and np.all(one[40:55, 45:75] == BACKGROUND)
