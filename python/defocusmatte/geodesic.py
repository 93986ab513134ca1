"""Which layer an undecided pixel belongs to, from how it connects to the
trimap's definite pixels through the pinhole image (issue 19 §4).

Where the background has no texture, defocus does not say whether a pixel is
foreground or background (paper §8.3): the solver's alpha there stays where it
starts.  A colour model of each layer cannot extrapolate to colours its
definite pixels never showed (a sky's gradient away from its few definite
patches).  What does hold is connectivity: a smooth region belongs to the
layer it reaches without crossing an edge.  The distance here is the
geodesic one of geodesic matting (Bai and Sapiro, 2007) with a cost per step
of the squared colour gradient, so that a slow ramp of colour (n steps of
Δ/n cost Δ²/n) is cheap and an edge (Δ in a step or two) is dear; the plain
gradient norm would charge a ramp as much as an edge of the same contrast.
"""
from __future__ import annotations

import cv2
import numpy as np
import scipy.sparse
from scipy.sparse.csgraph import dijkstra

from .io import linear_to_srgb

FOREGROUND, BACKGROUND = 255, 0


def edge_cost(pinhole, sigma=2.0):
    """Per-pixel cost of a step: the squared norm of the colour gradient of the
    sRGB `pinhole` image smoothed by a Gaussian of `sigma` px (sensor noise
    would otherwise make every step dear)."""
    image = np.asarray(pinhole, np.float32)
    if image.ndim == 2:
        image = image[..., None]
    smooth = linear_to_srgb(np.clip(image, 0.0, 1.0)).astype(np.float32)
    smooth = cv2.GaussianBlur(smooth, (0, 0), sigma).reshape(image.shape)
    gy, gx = np.gradient(smooth, axis=(0, 1))
    return (gx ** 2 + gy ** 2).sum(axis=-1)


def _grid_graph(cost):
    """The 8-connected pixel grid, each edge weighted by its length times the
    mean cost of its two ends (a tiny floor keeps every weight positive)."""
    h, w = cost.shape
    index = np.arange(h * w).reshape(h, w)
    c = cost + 1e-6
    rows, cols, weights = [], [], []
    for a, b, step in ((np.s_[:, :-1], np.s_[:, 1:], 1.0), (np.s_[:-1, :], np.s_[1:, :], 1.0),
                       (np.s_[:-1, :-1], np.s_[1:, 1:], np.sqrt(2.0)), (np.s_[:-1, 1:], np.s_[1:, :-1], np.sqrt(2.0))):
        rows.append(index[a].ravel())
        cols.append(index[b].ravel())
        weights.append((0.5 * step * (c[a] + c[b])).ravel())
    return scipy.sparse.csr_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                                   shape=(h * w, h * w))


def geodesic_distances(cost, *seed_masks):
    """Per seed mask, every pixel's least summed cost to reach one of its
    pixels (``inf`` where the mask is empty); float64 H x W each."""
    graph = _grid_graph(np.asarray(cost, np.float64))
    out = []
    for mask in seed_masks:
        seeds = np.flatnonzero(np.asarray(mask).ravel())
        if seeds.size == 0:
            out.append(np.full(cost.shape, np.inf))
            continue
        out.append(dijkstra(graph, directed=False, indices=seeds, min_only=True).reshape(cost.shape))
    return out


def geodesic_foreground_probability(pinhole, trimap, *, sigma=2.0, sharpness=8.0):
    """P(foreground) per pixel from the geodesic distances d_F, d_B to the
    trimap's definite foreground and background (`edge_cost`): the logistic of
    ``sharpness * log(d_B / d_F)``, so a pixel much nearer one layer takes it
    and one about as near both stays near 0.5; float32 H x W, or None when
    either layer has no definite pixel."""
    tri = np.asarray(trimap)
    fg, bg = tri == FOREGROUND, tri == BACKGROUND
    if not fg.any() or not bg.any():
        return None
    return probability_from_distances(*geodesic_distances(edge_cost(pinhole, sigma), fg, bg), sharpness)


def probability_from_distances(d_fg, d_bg, sharpness=8.0):
    """P(foreground) = logistic(sharpness * log(d_bg / d_fg)), float32."""
    logit = sharpness * (np.log(d_bg + 1e-9) - np.log(d_fg + 1e-9))
    return (1.0 / (1.0 + np.exp(-np.clip(logit, -50.0, 50.0)))).astype(np.float32)
