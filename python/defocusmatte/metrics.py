"""Error measures for alpha mattes, as the alpha matting benchmark defines them.

The four benchmark errors -- SAD, MSE, gradient and connectivity -- follow
Rhemann et al., "A Perceptually Motivated Online Benchmark for Image Matting"
(CVPR 2009) and, where the paper leaves details open, the reference MATLAB
code people compare against (``compute_sad_loss.m``, ``compute_mse_loss.m``,
``compute_gradient_loss.m``, ``compute_connectivity_error.m`` with
``gaussgradient.m``).  Every error is computed on the whole frame and then
summed (or averaged) over ``region``; the benchmark's region is the unknown
band of the user trimap (:func:`unknown_region`).

Scaling of the returned numbers (the benchmark's reporting convention):

==============================  ===========================================
function                        returns
==============================  ===========================================
:func:`sad`                     ``sum |a - g|`` / 1000
:func:`mse`                     ``mean (a - g)^2`` (no extra factor)
:func:`gradient_error`          ``sum (|grad a| - |grad g|)^2`` / 1000
:func:`connectivity_error`      ``sum |phi(a) - phi(g)|`` / 1000
==============================  ===========================================

``sad``, ``gradient_error`` and ``connectivity_error`` take ``scaled=False``
for the raw sums (the MATLAB files return the raw gradient and connectivity
sums and divide only SAD by 1000; the published tables divide all three).

Inputs are H x W alpha mattes: floating-point arrays with values in [0, 1],
or ``uint8`` (0-255) / ``uint16`` (0-65535) arrays, converted by dividing by
the largest code value.  Arithmetic is done in float64.

Two project measures live here too: :func:`band_error` (mean absolute error
over a region) and :func:`trimap_errors` (how often a trimap's known pixels
contradict the ground truth).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

__all__ = [
    "sad",
    "mse",
    "gradient_error",
    "connectivity_error",
    "all_metrics",
    "band_error",
    "trimap_errors",
    "unknown_region",
    "gaussian_gradient_kernels",
]

#: Benchmark constants.
GRADIENT_SIGMA = 1.4
CONNECTIVITY_STEP = 0.1
CONNECTIVITY_THETA = 0.15
#: The published SAD, gradient and connectivity numbers are sums divided by this.
REPORT_DIVISOR = 1000.0

#: Trimap codes (NOTES §4): 0 = background, 255 = foreground, anything else unknown.
TRIMAP_BACKGROUND = 0
TRIMAP_FOREGROUND = 255
#: Ground-truth limits for "definitely foreground / background" in trimap_errors.
FOREGROUND_MIN_ALPHA = 0.95
BACKGROUND_MAX_ALPHA = 0.05

_FOUR_CONNECTED = ndimage.generate_binary_structure(2, 1)


# --------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------

def _as_alpha(values, name):
    """Return ``values`` as a float64 H x W matte in [0, 1], or raise."""
    array = np.asarray(values)
    if array.ndim == 3 and array.shape[2] == 1:
        array = array[:, :, 0]
    if array.ndim != 2:
        raise ValueError(f"{name} must be an H x W matte, got shape {array.shape}")
    if array.size == 0:
        raise ValueError(f"{name} is empty")
    if array.dtype == np.uint8:
        return array.astype(np.float64) / 255.0
    if array.dtype == np.uint16:
        return array.astype(np.float64) / 65535.0
    if array.dtype == np.bool_:
        return array.astype(np.float64)
    if not np.issubdtype(array.dtype, np.floating):
        raise TypeError(
            f"{name} must be float in [0, 1], uint8 or uint16, got dtype {array.dtype}"
        )
    array = array.astype(np.float64)
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} contains NaN or infinite values")
    low, high = float(array.min()), float(array.max())
    if low < 0.0 or high > 1.0:
        raise ValueError(f"{name} must lie in [0, 1], got values in [{low}, {high}]")
    return array


def _as_pair(alpha, alpha_gt):
    estimate = _as_alpha(alpha, "alpha")
    truth = _as_alpha(alpha_gt, "alpha_gt")
    if estimate.shape != truth.shape:
        raise ValueError(
            f"alpha has shape {estimate.shape} but alpha_gt has shape {truth.shape}"
        )
    return estimate, truth


def _as_region(region, shape):
    """Return a boolean mask of ``shape`` (all True for None), or raise."""
    if region is None:
        return np.ones(shape, dtype=bool)
    mask = np.asarray(region)
    if mask.dtype != np.bool_:
        raise TypeError(
            f"region must be a boolean mask, got dtype {mask.dtype} "
            "(for a trimap use unknown_region(trimap))"
        )
    if mask.shape != shape:
        raise ValueError(f"region has shape {mask.shape}, the mattes {shape}")
    if not mask.any():
        raise ValueError("region is empty")
    return mask


def _as_trimap(trimap):
    array = np.asarray(trimap)
    if array.ndim == 3 and array.shape[2] == 1:
        array = array[:, :, 0]
    if array.ndim != 2 or array.size == 0:
        raise ValueError(f"trimap must be a non-empty H x W array, got shape {array.shape}")
    if not np.issubdtype(array.dtype, np.integer):
        raise TypeError(
            f"trimap must hold integer codes 0 / 255 / other, got dtype {array.dtype}"
        )
    from .trimap import read_trimap
    return read_trimap(array)  # the one rule (uint16: 65535 is foreground)


def _report(total, scaled):
    return float(total / REPORT_DIVISOR) if scaled else float(total)


# --------------------------------------------------------------------------
# Benchmark errors
# --------------------------------------------------------------------------

def unknown_region(trimap):
    """The benchmark's evaluation region: pixels a trimap leaves unknown.

    Parameters
    ----------
    trimap : array_like of int, shape (H, W)
        0 = background, 255 = foreground, any other value unknown.

    Returns
    -------
    numpy.ndarray of bool, shape (H, W)
    """
    codes = _as_trimap(trimap)
    return (codes != TRIMAP_BACKGROUND) & (codes != TRIMAP_FOREGROUND)


def sad(alpha, alpha_gt, region=None, *, scaled=True):
    """Sum of absolute differences, in thousands by default.

    Parameters
    ----------
    alpha, alpha_gt : array_like, shape (H, W)
        Estimated and ground-truth mattes (float in [0, 1], uint8 or uint16).
    region : array_like of bool, shape (H, W), optional
        Pixels to sum over; None means the whole frame.
    scaled : bool, default True
        Divide the sum by 1000, as the benchmark reports it.

    Returns
    -------
    float
        ``sum over region of |alpha - alpha_gt|``, divided by 1000 if ``scaled``.

    Raises
    ------
    ValueError
        On mismatched shapes, NaN / infinite / out-of-range values, or an
        empty region.
    """
    estimate, truth = _as_pair(alpha, alpha_gt)
    mask = _as_region(region, estimate.shape)
    return _report(np.abs(estimate - truth)[mask].sum(), scaled)


def mse(alpha, alpha_gt, region=None):
    """Mean squared error over a region (no extra scale factor).

    Parameters
    ----------
    alpha, alpha_gt : array_like, shape (H, W)
        Estimated and ground-truth mattes (float in [0, 1], uint8 or uint16).
    region : array_like of bool, shape (H, W), optional
        Pixels to average over; None means the whole frame.

    Returns
    -------
    float
        ``mean over region of (alpha - alpha_gt)^2``, in alpha units squared.
    """
    estimate, truth = _as_pair(alpha, alpha_gt)
    mask = _as_region(region, estimate.shape)
    return float(np.mean((estimate - truth)[mask] ** 2))


def gaussian_gradient_kernels(sigma=GRADIENT_SIGMA):
    """The 1-D factors of the benchmark's derivative-of-Gaussian filter.

    ``gaussgradient.m`` builds the 2-D kernel ``hx[i, j] = G(i) * G'(j)``
    on ``[-h, h]^2`` with ``h = ceil(sigma * sqrt(-2 ln(sqrt(2 pi) sigma
    0.01)))`` (4 for sigma = 1.4) and divides it by its L2 norm; ``hy`` is
    its transpose.  The kernel is separable, so it is returned as factors.

    Parameters
    ----------
    sigma : float
        Standard deviation of the Gaussian, in pixels.

    Returns
    -------
    smoothing : numpy.ndarray, shape (2h + 1,)
        Sampled Gaussian ``G(u) = exp(-u^2 / 2 sigma^2) / (sigma sqrt(2 pi))``.
    derivative : numpy.ndarray, shape (2h + 1,)
        Sampled ``G'(u) = -u G(u) / sigma^2`` divided by the L2 norm of the
        2-D kernel, so that ``outer(smoothing, derivative)`` is ``hx``.
    """
    if not sigma > 0:
        raise ValueError(f"sigma must be positive, got {sigma}")
    epsilon = 1e-2
    half_size = math.ceil(sigma * math.sqrt(-2.0 * math.log(math.sqrt(2.0 * math.pi) * sigma * epsilon)))
    offsets = np.arange(-half_size, half_size + 1, dtype=np.float64)
    smoothing = np.exp(-(offsets ** 2) / (2.0 * sigma ** 2)) / (sigma * math.sqrt(2.0 * math.pi))
    derivative = -offsets * smoothing / sigma ** 2
    # ||outer(g, d)||_2 = ||g||_2 * ||d||_2
    norm = math.sqrt(float(np.sum(smoothing ** 2)) * float(np.sum(derivative ** 2)))
    return smoothing, derivative / norm


def _gradient_magnitude(matte, sigma):
    """|grad| by ``gaussgradient.m``: true convolution, replicated borders."""
    smoothing, derivative = gaussian_gradient_kernels(sigma)
    # hx = outer(smoothing over rows, derivative over columns); hy = hx^T.
    gradient_x = ndimage.convolve1d(
        ndimage.convolve1d(matte, smoothing, axis=0, mode="nearest"),
        derivative, axis=1, mode="nearest")
    gradient_y = ndimage.convolve1d(
        ndimage.convolve1d(matte, derivative, axis=0, mode="nearest"),
        smoothing, axis=1, mode="nearest")
    return np.hypot(gradient_x, gradient_y)


def gradient_error(alpha, alpha_gt, region=None, *, sigma=GRADIENT_SIGMA, scaled=True):
    """Gradient error of the benchmark, in thousands by default.

    Both mattes are filtered with the normalised first-derivative-of-Gaussian
    kernels of :func:`gaussian_gradient_kernels` (sigma = 1.4, replicated
    borders, whole frame); the error is ``sum over region of
    (|grad alpha| - |grad alpha_gt|)^2``.

    The MATLAB code first applies ``mat2gray`` (a min-max stretch) to 8-bit
    mattes; this function divides by the code maximum instead, as the
    widely used Python ports do.  The two agree whenever each matte reaches
    both 0 and 1 (every benchmark ground truth does).

    Parameters
    ----------
    alpha, alpha_gt : array_like, shape (H, W)
        Estimated and ground-truth mattes (float in [0, 1], uint8 or uint16).
    region : array_like of bool, shape (H, W), optional
        Pixels to sum over; None means the whole frame.
    sigma : float, default 1.4
        Standard deviation of the derivative-of-Gaussian filter.
    scaled : bool, default True
        Divide the sum by 1000, as the benchmark reports it.

    Returns
    -------
    float
    """
    estimate, truth = _as_pair(alpha, alpha_gt)
    mask = _as_region(region, estimate.shape)
    difference = _gradient_magnitude(estimate, sigma) - _gradient_magnitude(truth, sigma)
    return _report(np.sum(difference[mask] ** 2), scaled)


def _largest_component(mask):
    """The largest 4-connected component of ``mask`` (all False if none).

    Ties go to the component met first in column-major order, as MATLAB's
    ``bwconncomp`` numbers components and ``max`` returns the first maximum.
    Labelling the transpose numbers components in that order.
    """
    labels_transposed, count = ndimage.label(mask.T, structure=_FOUR_CONNECTED)
    if count == 0:
        return np.zeros_like(mask)
    sizes = np.bincount(labels_transposed.ravel())[1:]
    largest = int(np.argmax(sizes)) + 1
    return (labels_transposed == largest).T


def _connectivity_thresholds(step):
    count = round(1.0 / step)
    if count < 1 or not math.isclose(count * step, 1.0, rel_tol=0.0, abs_tol=1e-9):
        raise ValueError(f"1 / step must be a whole number, got step = {step}")
    # k / count, correctly rounded: MATLAB's 0:0.1:1 gives these values
    # (np.arange(0, 1.1, 0.1) does not: its 0.3 is 0.30000000000000004).
    return np.arange(count + 1, dtype=np.float64) / count


def _connectivity_levels(estimate, truth, thresholds):
    """``l_i``: the last threshold at which pixel i was still connected.

    For each threshold t_k (k >= 1), omega_k is the largest 4-connected
    component of ``estimate >= t_k & truth >= t_k``; a pixel first missing
    from omega_k gets ``l = t_{k-1}``.  Pixels never missing get 1.
    """
    level = np.full(estimate.shape, -1.0)
    for previous, threshold in zip(thresholds[:-1], thresholds[1:]):
        connected = _largest_component((estimate >= threshold) & (truth >= threshold))
        newly_lost = (level == -1.0) & ~connected
        level[newly_lost] = previous
    level[level == -1.0] = 1.0
    return level


def connectivity_error(alpha, alpha_gt, region=None, *, step=CONNECTIVITY_STEP,
                       theta=CONNECTIVITY_THETA, scaled=True):
    """Connectivity error of the benchmark, in thousands by default.

    With ``l_i`` the threshold (in steps of ``step``) at which pixel i lost
    4-connectivity to the largest component of pixels where both mattes are
    >= the threshold, ``d_i = alpha_i - l_i`` and ``phi = 1 - d * (d >=
    theta)``; the error is ``sum over region of |phi(alpha) - phi(alpha_gt)|``.
    Connectivity is decided on the whole frame, then summed over ``region``.

    Parameters
    ----------
    alpha, alpha_gt : array_like, shape (H, W)
        Estimated and ground-truth mattes (float in [0, 1], uint8 or uint16).
    region : array_like of bool, shape (H, W), optional
        Pixels to sum over; None means the whole frame.
    step : float, default 0.1
        Threshold spacing; 1 / step must be a whole number.
    theta : float, default 0.15
        Distances ``d`` below this are not penalised.
    scaled : bool, default True
        Divide the sum by 1000, as the benchmark reports it.

    Returns
    -------
    float

    Notes
    -----
    A pixel counts as above a threshold when its value is >= it; thresholds
    are the correctly rounded ``k * step`` values.  Among equal largest
    components the first in column-major order wins, as in MATLAB.
    """
    estimate, truth = _as_pair(alpha, alpha_gt)
    mask = _as_region(region, estimate.shape)
    level = _connectivity_levels(estimate, truth, _connectivity_thresholds(step))
    distance_estimate = estimate - level
    distance_truth = truth - level
    phi_estimate = 1.0 - distance_estimate * (distance_estimate >= theta)
    phi_truth = 1.0 - distance_truth * (distance_truth >= theta)
    return _report(np.abs(phi_estimate - phi_truth)[mask].sum(), scaled)


def all_metrics(alpha, alpha_gt, region=None):
    """The four benchmark errors at the benchmark's reporting scale.

    Parameters
    ----------
    alpha, alpha_gt : array_like, shape (H, W)
        Estimated and ground-truth mattes (float in [0, 1], uint8 or uint16).
    region : array_like of bool, shape (H, W), optional
        Evaluation region; None means the whole frame.

    Returns
    -------
    dict
        ``{"sad": sum/1000, "mse": mean, "gradient": sum/1000,
        "connectivity": sum/1000}``, as returned by :func:`sad`, :func:`mse`,
        :func:`gradient_error` and :func:`connectivity_error`.
    """
    estimate, truth = _as_pair(alpha, alpha_gt)
    mask = _as_region(region, estimate.shape)
    return {
        "sad": sad(estimate, truth, mask),
        "mse": mse(estimate, truth, mask),
        "gradient": gradient_error(estimate, truth, mask),
        "connectivity": connectivity_error(estimate, truth, mask),
    }


# --------------------------------------------------------------------------
# Project measures
# --------------------------------------------------------------------------

def band_error(alpha, alpha_gt, region):
    """Mean absolute error over a region (usually the unknown band).

    Parameters
    ----------
    alpha, alpha_gt : array_like, shape (H, W)
        Estimated and ground-truth mattes (float in [0, 1], uint8 or uint16).
    region : array_like of bool, shape (H, W) or None
        Pixels to average over; None means the whole frame.

    Returns
    -------
    float
        ``mean over region of |alpha - alpha_gt|``, in alpha units.
    """
    estimate, truth = _as_pair(alpha, alpha_gt)
    mask = _as_region(region, estimate.shape)
    return float(np.mean(np.abs(estimate - truth)[mask]))


def trimap_errors(trimap, alpha_gt):
    """How often a trimap's known pixels contradict the ground truth.

    A foreground pixel (code 255) is wrong where ``alpha_gt < 0.95``; a
    background pixel (code 0) is wrong where ``alpha_gt > 0.05``.

    Parameters
    ----------
    trimap : array_like of int, shape (H, W)
        0 = background, 255 = foreground, any other value unknown.
    alpha_gt : array_like, shape (H, W)
        Ground-truth matte (float in [0, 1], uint8 or uint16).

    Returns
    -------
    dict
        ``fg_wrong``: wrong share of the pixels called foreground;
        ``bg_wrong``: wrong share of the pixels called background;
        ``known_wrong``: wrong share of all known pixels;
        ``unknown_share``: unknown pixels / all pixels.
        A share whose denominator is empty is 0.0.
    """
    codes = _as_trimap(trimap)
    truth = _as_alpha(alpha_gt, "alpha_gt")
    if codes.shape != truth.shape:
        raise ValueError(f"trimap has shape {codes.shape} but alpha_gt has shape {truth.shape}")
    foreground = codes == TRIMAP_FOREGROUND
    background = codes == TRIMAP_BACKGROUND
    foreground_wrong = int(np.count_nonzero(foreground & (truth < FOREGROUND_MIN_ALPHA)))
    background_wrong = int(np.count_nonzero(background & (truth > BACKGROUND_MAX_ALPHA)))
    foreground_count = int(np.count_nonzero(foreground))
    background_count = int(np.count_nonzero(background))
    known_count = foreground_count + background_count

    def share(part, whole):
        return part / whole if whole else 0.0

    return {
        "fg_wrong": share(foreground_wrong, foreground_count),
        "bg_wrong": share(background_wrong, background_count),
        "known_wrong": share(foreground_wrong + background_wrong, known_count),
        "unknown_share": share(codes.size - known_count, codes.size),
    }
