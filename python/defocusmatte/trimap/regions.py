"""The robust method's regions: small components dropped, closing, growth through flat pixels,
likeness to the nearest seed's colour."""
from __future__ import annotations

import cv2
import numpy as np

from .helpers import _blur_channels, _dilate, _erode, _sq, disk_footprint


def _drop_small(mask, min_size):
    """Remove 8-connected components with fewer than ``min_size`` pixels."""
    if min_size <= 1 or not mask.any():
        return mask
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    keep = stats[:, cv2.CC_STAT_AREA] >= min_size
    keep[0] = False
    return keep[labels]


def _disk_close(mask, radius):
    """Binary closing with `disk_footprint` (radius); outside the image counts as set."""
    footprint = disk_footprint(radius)
    return _erode(_dilate(mask, footprint), footprint) | mask


def _grow(seed, allowed, flat):
    """4-connected components of ``allowed & flat`` that hold a flat seed pixel.

    Growth only continues a seed region's own flat part, so it never jumps
    from a textured seed across its edge into an adjacent flat area.
    """
    region = allowed & flat
    n, labels = cv2.connectedComponents(region.astype(np.uint8), connectivity=4)
    hit = np.zeros(n, bool)
    hit[np.unique(labels[seed & region])] = True
    hit[0] = False
    return hit[labels]


def _like_nearest_seed(image, seed, energy, reach):
    """Pixels within ``reach`` of ``seed`` whose colour (Gaussian sigma 1)
    differs from that of their nearest seed pixel by less than ``energy``
    (squared, summed over channels; per pixel or scalar)."""
    dist, labels = cv2.distanceTransformWithLabels((~seed).astype(np.uint8), cv2.DIST_L2, 5,
                                                   labelType=cv2.DIST_LABEL_PIXEL)
    ys, xs = np.nonzero(seed)
    index = np.zeros(labels.max() + 1, np.int64)
    index[labels[ys, xs]] = np.arange(len(ys))
    smooth = _blur_channels(image, 1.0)
    nearest = smooth[ys, xs][index[labels]]
    return (_sq(smooth - nearest) < energy) & (dist <= reach)
