"""Image and mask helpers every stage shares: luminance, filters, morphology, distances, input checks."""
from __future__ import annotations

import math

import cv2
import numpy as np

from ..model import check_radius, disk_filter


_LUMA = np.array([0.2126, 0.7152, 0.0722])  # Rec. 709 weights on linear RGB


def disk_footprint(r):
    """The binary disk ``{(x, y) : x^2 + y^2 <= r^2}`` on integer offsets.

    Parameters
    ----------
    r : float
        Radius in pixels; ``r < 1`` gives the single centre pixel.

    Returns
    -------
    numpy.ndarray
        ``uint8`` array of shape ``(2R + 1, 2R + 1)`` with ``R = floor(r)``.
    """
    R = int(math.floor(max(float(r), 0.0)))
    y, x = np.mgrid[-R:R + 1, -R:R + 1]
    return ((x * x + y * y) <= float(r) ** 2 + 1e-9).astype(np.uint8)


def _luminance(image):
    image = np.asarray(image, np.float64)
    if image.ndim == 2:
        return image
    if image.ndim == 3 and image.shape[2] == 3:
        return image @ _LUMA
    if image.ndim == 3 and image.shape[2] == 1:
        return image[..., 0]
    raise ValueError(f"expected an H x W or H x W x 3 image, got shape {image.shape}")


def _channels(image):
    image = np.asarray(image, np.float64)
    return image[..., None] if image.ndim == 2 else image


def _sobel_magnitude(lum):
    gx = cv2.Sobel(lum, cv2.CV_64F, 1, 0, ksize=3, borderType=cv2.BORDER_REFLECT_101)
    gy = cv2.Sobel(lum, cv2.CV_64F, 0, 1, ksize=3, borderType=cv2.BORDER_REFLECT_101)
    return np.sqrt(gx * gx + gy * gy)


def _erode(mask, footprint):
    """Binary erosion; pixels outside the image count as set (no erosion from the border)."""
    if footprint.shape == (1, 1):
        return mask.copy()
    return cv2.erode(mask.astype(np.uint8), footprint, borderType=cv2.BORDER_CONSTANT,
                     borderValue=1).astype(bool)


def _dilate(mask, footprint):
    """Binary dilation; pixels outside the image count as unset."""
    if footprint.shape == (1, 1):
        return mask.copy()
    return cv2.dilate(mask.astype(np.uint8), footprint, borderType=cv2.BORDER_CONSTANT,
                      borderValue=0).astype(bool)


def distance_to(mask):
    """Euclidean distance (float32 px) of every pixel to the nearest set pixel of ``mask`` (inf if none)."""
    if not mask.any():
        return np.full(mask.shape, np.inf, np.float32)
    return cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def _check_images(pinhole, foreground_focused, background_focused):
    shapes = {np.shape(pinhole), np.shape(foreground_focused), np.shape(background_focused)}
    if len(shapes) != 1:
        raise ValueError(f"the three images must have the same shape, got {sorted(shapes)}")
    shape = shapes.pop()
    if len(shape) not in (2, 3) or (len(shape) == 3 and shape[2] not in (1, 3)):
        raise ValueError(f"expected H x W or H x W x 3 images, got shape {shape}")
    if shape[0] < 3 or shape[1] < 3:
        raise ValueError(f"images of shape {shape} are too small for a trimap")
    for image in (pinhole, foreground_focused, background_focused):
        if not np.all(np.isfinite(image)):
            raise ValueError("images hold NaN or infinite values")


def _check_radii(rf, rb):
    return check_radius("rf", rf), check_radius("rb", rb)


def _blur(image, sigma):
    """Gaussian blur of an H x W array (reflect-101 border)."""
    return cv2.GaussianBlur(image, (0, 0), sigma, borderType=cv2.BORDER_REFLECT_101)


def _blur_channels(image, sigma):
    """`_blur` of each channel of an H x W x C array, channels last."""
    return np.stack([_blur(image[..., c], sigma) for c in range(image.shape[2])], axis=-1)


def _sq(diff):
    """Per-pixel sum over channels of diff^2."""
    return np.sum(diff * diff, axis=2)


def _highpass(image, sigma):
    """image - G_sigma(image), channel by channel."""
    return image - _blur_channels(image, sigma)


def _impulse(half, dtype=np.float64):
    """A (2 half + 1)^2 x 1 image, 1 at its centre and 0 elsewhere."""
    impulse = np.zeros((2 * half + 1, 2 * half + 1, 1), dtype)
    impulse[half, half, 0] = 1.0
    return impulse


def _highpass_kernel(sigma):
    """The 2-D impulse response of `_highpass` (support +-4 sigma)."""
    return _highpass(_impulse(int(math.ceil(4 * sigma))), sigma)[..., 0]


def _highpass_noise_gain(sigma):
    """Share of white-noise energy that `_highpass` keeps."""
    return float(np.sum(_highpass_kernel(sigma) ** 2))


def _disk(image, radius):
    """`disk_filter` of an H x W x C float64 array, in float64."""
    return np.asarray(disk_filter(np.ascontiguousarray(image, dtype=np.float32), radius), np.float64)
