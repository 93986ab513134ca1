"""The colour model of the definite layers and the GrabCut segmentation of the undecided pixels."""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np

from .helpers import distance_to
from .labels import BACKGROUND, FOREGROUND, UNKNOWN


def _srgb8(image):
    """H x W x 3 uint8 sRGB of a linear H x W x C image (C = 1 is repeated)."""
    from ..io import linear_to_srgb8

    if image.shape[2] == 1:
        image = np.repeat(image, 3, axis=2)
    return np.ascontiguousarray(linear_to_srgb8(image))


COLOUR_COMPONENTS = 5  # Gaussians per layer's colour mixture (GrabCut's own number)
COLOUR_SAMPLES = 20000  # at most about this many known pixels fit the k-means of a layer's colours (robust.py)
# ... and at most about this many each layer's mixture (OpenCV's EM, the trimap's slowest step): against 20000,
# the trimap stage over the 58 tuning scenes 42.7 -> 31.9 s, 48 with the same figures, wrong known
# pixels mean 0.815 -> 0.813 %; `pull` on the 10 that moved within 0.01 of closed form but x8 0.70 -> 0.81
# (docs/tuning_history.md, session 31)
COLOUR_EM_SAMPLES = 5000
# A layer's colour mixture stands for the layer only when its definite pixels cover at least this share of
# the frame: a small patch of a smooth background (the cues label little of a texture-less one) holds one
# of its colours, so the foreground's mixture, with its few wrongly labelled background pixels, explains
# the rest of the background better and the segmentation starts it as foreground (tuning g10: 48 % of the
# known pixels wrong from 0.33 % of the frame as definite background).  Chosen on the tuning split
# (0.005, 0.01 and 0.02 give the same trimaps there; docs/tuning_history.md, session 21).
COLOUR_MIN_SHARE = 0.01


def _can_model_colours(fg, bg):
    """Whether both layers' definite pixels are enough to fit their colour mixtures to."""
    need = max(10 * COLOUR_COMPONENTS, COLOUR_MIN_SHARE * fg.size)
    return min(np.count_nonzero(fg), np.count_nonzero(bg)) >= need


def _in_parallel(tasks):
    """The zero-argument callables' results, in order, run at once on the cores: OpenCV releases the GIL,
    and its random generator (cv2.setRNGSeed) is per thread, so each task seeds its own."""
    from ..video import executors  # (here: the video package imports the pipeline, which imports this)

    workers = min(len(tasks), executors.available_cores())
    if workers <= 1:
        return [task() for task in tasks]
    with ThreadPoolExecutor(workers) as pool:
        return list(pool.map(lambda task: task(), tasks))


def colour_foreground_probability(pinhole, trimap):
    """P(foreground | colour) per pixel of the linear `pinhole` image, from a
    Gaussian mixture of each layer's colours fitted to the trimap's definite
    pixels (`_colour_log_likelihood_ratio`, equal priors); float32 H x W, or
    None when either layer has too few definite pixels to fit.  One of the
    solver's starts where the background has no texture
    (`pipeline.PullOptions.untextured_start` "colour")."""
    tri = np.asarray(trimap)
    fg, bg = tri == FOREGROUND, tri == BACKGROUND
    if not _can_model_colours(fg, bg):
        return None
    ratio = _colour_log_likelihood_ratio(_srgb8(np.asarray(pinhole, np.float32)), fg, bg)
    return (1.0 / (1.0 + np.exp(-np.clip(ratio, -50.0, 50.0)))).astype(np.float32)


def _colour_log_likelihood_ratio(image, fg, bg):
    """log p(colour | foreground) - log p(colour | background) per pixel of
    the 8-bit `image`, each layer a Gaussian mixture (diagonal covariances,
    OpenCV's EM) fitted to its definite pixels only; 0 everywhere when either
    layer has too few pixels to stand for its colours (`_can_model_colours`).

    GrabCut fits its mixtures to every pixel it currently labels, so a large
    undecided region started as probable background teaches the background
    mixture the foreground's colours (a dark coat left undecided becomes
    background); starting each undecided pixel on the side its colour favours
    keeps both mixtures honest."""
    colours = image.reshape(-1, image.shape[-1]).astype(np.float64)
    if not _can_model_colours(fg, bg):
        return np.zeros(fg.shape)
    known = [np.flatnonzero(layer) for layer in (fg.ravel(), bg.ravel())]

    def log_likelihood(known):
        samples = colours[known[:: max(1, known.size // COLOUR_EM_SAMPLES)]]
        cv2.setRNGSeed(0)  # EM starts from k-means: seeded, so the trimap is reproducible
        em = cv2.ml.EM_create()
        em.setClustersNumber(COLOUR_COMPONENTS)
        em.setCovarianceMatrixType(cv2.ml.EM_COV_MAT_DIAGONAL)
        em.setTermCriteria((cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 30, 1e-3))
        em.trainEM(samples.astype(np.float32))
        weights = em.getWeights().ravel()
        per_component = []
        for mean, cov, weight in zip(em.getMeans(), em.getCovs(), weights):
            var = np.diag(cov) + 1.0  # at least one 8-bit level of spread
            per_component.append(np.log(max(weight, 1e-12)) - 0.5 * np.sum(np.log(2 * np.pi * var))
                                 - 0.5 * np.sum((colours - mean) ** 2 / var, axis=1))
        per_component = np.array(per_component)
        top = per_component.max(axis=0)
        return top + np.log(np.exp(per_component - top).sum(axis=0))

    fg_score, bg_score = _in_parallel([lambda k=k: log_likelihood(k) for k in known])
    return (fg_score - bg_score).reshape(fg.shape)


def _grabcut_foreground(image, mask, seed, iterations):
    """GrabCut's foreground (definite or probable) from the GC_* `mask` over the 8-bit `image`, its
    colour mixtures' k-means started from `seed` (this thread's OpenCV generator)."""
    cv2.setRNGSeed(seed)
    labels = mask.copy()
    cv2.grabCut(image, labels, None, np.zeros((1, 65)), np.zeros((1, 65)), iterations, cv2.GC_INIT_WITH_MASK)
    return (labels == cv2.GC_FGD) | (labels == cv2.GC_PR_FGD)


def _segment_undecided(P, tri, silent, r, opts, may_be_bg=None, no_fg_structure=None):
    """Label the undecided pixels of `tri` by a two-layer colour segmentation of the pinhole image.

    Where neither cue is present (`silent`: a texture-less background, a
    smooth patch of the foreground) defocus cannot say which layer a pixel
    belongs to (paper Section 8.3), and leaving all of it unknown hands the
    solver regions it cannot constrain.  OpenCV's GrabCut (colour mixtures
    per layer and a contrast-sensitive smoothness term, solved by graph cut)
    is seeded with the evidence: definite background, definite foreground
    (its core, farther than r from anything else, fixed; the rest probable)
    and the unknown pixels as probable foreground where the definite
    foreground's colours explain them better than the definite background's
    (`segment_colour_start`), else as probable background.  Its labels are
    taken on unknown pixels farther than `segment_band` from its boundary:
    the foreground label where both cues are silent, the background label
    also where `no_fg_structure` (no cue sees foreground structure near:
    the background the cues show agrees with it; `segment_visible_bg`);
    pixels the cues found mixed stay unknown, and so do those it calls
    background where `may_be_bg` (None: everywhere) is false farther from its
    foreground than the spill reaches; a segmentation contradicting a
    definite label leaves that pixel unknown, and a known region must hold
    evidence of its own layer (a background region also counts if it reaches
    the frame border), so enclosed islands stay unknown.
    """
    fg = tri == FOREGROUND
    bg = tri == BACKGROUND
    undecided = tri == UNKNOWN
    quiet_bg = silent if no_fg_structure is None else (silent | no_fg_structure)
    if not fg.any() or not (bg | undecided).any() or not (quiet_bg & undecided).any():
        return tri
    mask = np.full(tri.shape, cv2.GC_PR_BGD, np.uint8)
    mask[fg] = cv2.GC_PR_FGD
    mask[fg & (distance_to(~fg) > r)] = cv2.GC_FGD
    mask[bg] = cv2.GC_BGD
    image = _srgb8(P)
    if opts.segment_colour_start:
        mask[undecided & (_colour_log_likelihood_ratio(image, fg, bg) > 0)] = cv2.GC_PR_FGD
    # GrabCut's colour mixtures start from a k-means with random centres: seeded, so the trimap is
    # reproducible.  Where the colours barely separate the layers, another start can flip whole regions;
    # a label holds only where every run agrees (`segment_runs`).
    runs = _in_parallel([lambda seed=seed: _grabcut_foreground(image, mask, seed, opts.segment_iterations)
                         for seed in range(opts.segment_runs)])
    seg = runs[0]
    unsettled = np.zeros(seg.shape, bool)
    for other in runs[1:]:
        unsettled |= other != seg
    from_seg = distance_to(seg)
    from_boundary = np.where(seg, distance_to(~seg), from_seg)
    out = np.where(seg, FOREGROUND, BACKGROUND).astype(np.uint8)
    # undecided pixels take its foreground label where both cues are silent, its
    # background label also where only background shows (no foreground structure)
    keep_unknown = ((from_boundary <= opts.segment_band) | (undecided & unsettled) | (undecided & seg & ~silent)
                    | (undecided & ~seg & ~quiet_bg) | (fg & ~seg) | (bg & seg))
    if may_be_bg is not None:
        # (not within reach of the foreground's spill and the test's window: there I_P - I_B is spill)
        far = from_seg > r + opts.segment_band + 2.0 * opts.grow_ratio_sigma
        keep_unknown |= undecided & ~seg & ~may_be_bg & far
    out[keep_unknown] = UNKNOWN
    border = np.zeros(tri.shape, bool)
    border[0, :] = border[-1, :] = border[:, 0] = border[:, -1] = True
    for value, anchor in ((BACKGROUND, bg | border), (FOREGROUND, fg)):
        layer = out == value
        count, labels = cv2.connectedComponents(layer.astype(np.uint8), connectivity=8)
        anchored = np.zeros(count, bool)
        anchored[np.unique(labels[anchor & layer])] = True
        out[layer & ~anchored[labels]] = UNKNOWN
    return out
