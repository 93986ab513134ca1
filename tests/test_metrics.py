"""Tests of defocusmatte.metrics: hand-computed cases and an independent transcription."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage

from defocusmatte import metrics

# --------------------------------------------------------------------------
# SAD, MSE, band error
# --------------------------------------------------------------------------

# |alpha - gt| = [[0, .5, 0], [.25, .25, .25], [0, 1, 0]]  -> sum 2.25
# (alpha - gt)^2 = [[0, .25, 0], [.0625] * 3, [0, 1, 0]]  -> sum 1.4375, mean 1.4375 / 9
ALPHA_3X3 = np.array([[0.0, 0.5, 1.0], [0.25, 0.25, 0.75], [1.0, 1.0, 0.0]])
GT_3X3 = np.array([[0.0, 1.0, 1.0], [0.0, 0.5, 0.5], [1.0, 0.0, 0.0]])
MIDDLE_ROW = np.array([[False] * 3, [True] * 3, [False] * 3])


def test_sad_by_hand():
    assert metrics.sad(ALPHA_3X3, GT_3X3, scaled=False) == pytest.approx(2.25)
    assert metrics.sad(ALPHA_3X3, GT_3X3) == pytest.approx(2.25 / 1000)
    # middle row: 0.25 + 0.25 + 0.25
    assert metrics.sad(ALPHA_3X3, GT_3X3, MIDDLE_ROW, scaled=False) == pytest.approx(0.75)


def test_mse_by_hand():
    assert metrics.mse(ALPHA_3X3, GT_3X3) == pytest.approx(1.4375 / 9)
    # middle row: three squared errors of 0.0625
    assert metrics.mse(ALPHA_3X3, GT_3X3, MIDDLE_ROW) == pytest.approx(0.0625)


def test_band_error_by_hand():
    assert metrics.band_error(ALPHA_3X3, GT_3X3, MIDDLE_ROW) == pytest.approx(0.25)
    assert metrics.band_error(ALPHA_3X3, GT_3X3, None) == pytest.approx(2.25 / 9)


def test_integer_mattes_are_converted():
    truth = np.array([[0.0, 1.0], [0.2, 0.6]])
    as_uint8 = np.array([[0, 255], [51, 153]], dtype=np.uint8)
    as_uint16 = np.array([[0, 65535], [13107, 39321]], dtype=np.uint16)
    assert metrics.sad(as_uint8, truth, scaled=False) == pytest.approx(0.0, abs=1e-12)
    assert metrics.sad(as_uint16, truth, scaled=False) == pytest.approx(0.0, abs=1e-12)
    # a trailing channel of one is accepted
    assert metrics.mse(as_uint8[:, :, None], truth) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    "function",
    [metrics.sad, metrics.mse, metrics.gradient_error, metrics.connectivity_error,
     metrics.all_metrics, metrics.band_error],
)
def test_bad_inputs_raise(function):
    good = np.zeros((4, 5))
    everywhere = np.ones((4, 5), dtype=bool)
    with pytest.raises(ValueError, match="shape"):
        function(good, np.zeros((5, 4)), everywhere)
    with_nan = good.copy()
    with_nan[1, 2] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        function(with_nan, good, everywhere)
    with pytest.raises(ValueError, match="NaN"):
        function(good, with_nan, everywhere)
    with pytest.raises(ValueError, match="empty"):
        function(good, good, np.zeros((4, 5), dtype=bool))
    with pytest.raises(ValueError, match="region has shape"):
        function(good, good, np.ones((4, 4), dtype=bool))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        function(good + 1.5, good, everywhere)
    with pytest.raises(TypeError, match="boolean"):
        function(good, good, np.ones((4, 5), dtype=np.uint8))
    with pytest.raises(ValueError, match="H x W"):
        function(np.zeros((4, 5, 3)), np.zeros((4, 5, 3)), everywhere)


# --------------------------------------------------------------------------
# Gradient error
# --------------------------------------------------------------------------

def test_gradient_error_zero_for_identical_and_positive_otherwise():
    rng = np.random.default_rng(1)
    matte = ndimage.gaussian_filter(rng.random((30, 40)), 2.0)
    matte = (matte - matte.min()) / (matte.max() - matte.min())
    assert metrics.gradient_error(matte, matte) == 0.0
    assert metrics.gradient_error(matte, 0.5 * matte) > 0.0
    assert metrics.gradient_error(matte, np.clip(matte + 0.01 * rng.random(matte.shape), 0, 1)) > 0.0


def test_gradient_kernel_size_for_benchmark_sigma():
    # halfsize = ceil(1.4 * sqrt(-2 ln(sqrt(2 pi) * 1.4 * 0.01))) = ceil(3.62) = 4
    smoothing, derivative = metrics.gaussian_gradient_kernels(1.4)
    assert smoothing.shape == derivative.shape == (9,)
    assert np.sqrt(np.sum(np.outer(smoothing, derivative) ** 2)) == pytest.approx(1.0)


def _ramp_gradient_gain(sigma, half_size):
    """|grad| of the unit ramp a(x, y) = x under the L2-normalised kernel.

    Away from the border, convolving x with hx[i, j] = G(i) G'(j) / N gives
    -(sum_i G(i)) (sum_j j G'(j)) / N, and N = sqrt(sum G^2 * sum G'^2).
    """
    offsets = np.arange(-half_size, half_size + 1, dtype=np.float64)
    gauss = np.exp(-offsets ** 2 / (2 * sigma ** 2)) / (sigma * math.sqrt(2 * math.pi))
    dgauss = -offsets * gauss / sigma ** 2
    norm = math.sqrt(np.sum(gauss ** 2) * np.sum(dgauss ** 2))
    return abs(np.sum(gauss) * np.sum(offsets * dgauss)) / norm


def test_gradient_error_on_linear_ramp():
    height, width, half_size, sigma = 12, 40, 4, 1.4
    columns = np.arange(width, dtype=np.float64)
    slope_estimate, slope_truth = 1.0 / width, 0.5 / width
    estimate = np.tile(slope_estimate * columns, (height, 1))
    truth = np.tile(slope_truth * columns, (height, 1))
    interior = np.zeros((height, width), dtype=bool)
    interior[:, half_size:width - half_size] = True  # the ramp is constant along y
    gain = _ramp_gradient_gain(sigma, half_size)
    # continuous limit: 1 / (||G||_2 ||G'||_2) = sigma^2 sqrt(8 pi) = 9.826
    assert gain == pytest.approx(sigma ** 2 * math.sqrt(8 * math.pi), rel=0.02)
    expected = interior.sum() * ((slope_estimate - slope_truth) * gain) ** 2
    assert metrics.gradient_error(estimate, truth, interior, scaled=False) == pytest.approx(expected, rel=1e-10)
    assert metrics.gradient_error(estimate, truth, interior) == pytest.approx(expected / 1000, rel=1e-10)


# --------------------------------------------------------------------------
# Connectivity error
# --------------------------------------------------------------------------

def _square_scene(blob_position, blob_estimate, blob_truth):
    """A 3x3 opaque square in the top-left corner plus one extra pixel."""
    estimate = np.zeros((6, 8))
    truth = np.zeros((6, 8))
    estimate[:3, :3] = truth[:3, :3] = 1.0
    estimate[blob_position] = blob_estimate
    truth[blob_position] = blob_truth
    return estimate, truth


def test_connectivity_zero_for_identical():
    rng = np.random.default_rng(2)
    matte = rng.random((20, 25))
    assert metrics.connectivity_error(matte, matte) == 0.0
    estimate, truth = _square_scene((4, 6), 1.0, 1.0)
    assert metrics.connectivity_error(estimate, truth) == 0.0


def test_connectivity_isolated_blob():
    # The pixel (4, 6) is cut off from the square, so it loses connectivity
    # at the first threshold: l = 0.  Estimate 0.5: d = 0.5 >= 0.15, phi = 0.5;
    # truth 1.0: d = 1, phi = 0.  Every other pixel has d = 0 (phi = 1) in both.
    estimate, truth = _square_scene((4, 6), 0.5, 1.0)
    assert metrics.connectivity_error(estimate, truth, scaled=False) == pytest.approx(0.5)
    assert metrics.connectivity_error(estimate, truth) == pytest.approx(0.5 / 1000)


def test_connectivity_penalises_disconnection():
    # Blob with estimate 0.1, truth 0.3.
    # Isolated (4, 6): l = 0; estimate d = 0.1 < 0.15 -> phi 1; truth d = 0.3 -> phi 0.7.
    estimate, truth = _square_scene((4, 6), 0.1, 0.3)
    assert metrics.connectivity_error(estimate, truth, scaled=False) == pytest.approx(0.3)
    # Touching the square (1, 3): connected at t = 0.1, lost at t = 0.2, so l = 0.1;
    # estimate d = 0 -> phi 1; truth d = 0.2 -> phi 0.8.
    estimate, truth = _square_scene((1, 3), 0.1, 0.3)
    assert metrics.connectivity_error(estimate, truth, scaled=False) == pytest.approx(0.2)


def test_connectivity_ties_go_to_first_component_in_column_major_order():
    # Two single-pixel components, equal in size at t = 0.1 (none at t = 0.2):
    # A = (0, 5) top right (estimate 0.1, truth 0.3), B = (4, 0) bottom left
    # (0.1 in both).  MATLAB's bwconncomp numbers B first (column-major), so B
    # wins and A gets l = 0: the error is 0.3 (it would be 0.2 if A won).
    estimate = np.zeros((5, 6))
    truth = np.zeros((5, 6))
    estimate[0, 5], truth[0, 5] = 0.1, 0.3
    estimate[4, 0], truth[4, 0] = 0.1, 0.1
    assert metrics.connectivity_error(estimate, truth, scaled=False) == pytest.approx(0.3)


def test_connectivity_rejects_uneven_step():
    with pytest.raises(ValueError, match="step"):
        metrics.connectivity_error(np.zeros((3, 3)), np.zeros((3, 3)), step=0.3)


# --------------------------------------------------------------------------
# Against a plain transcription of the MATLAB reference
# --------------------------------------------------------------------------

def _transcribed_gradient_loss(pred, target, region, sigma=1.4):
    """gaussgradient.m + compute_gradient_loss.m, loop by loop."""
    epsilon = 1e-2
    half = int(math.ceil(sigma * math.sqrt(-2 * math.log(math.sqrt(2 * math.pi) * sigma * epsilon))))
    size = 2 * half + 1

    def gauss(x):
        return math.exp(-x ** 2 / (2 * sigma ** 2)) / (sigma * math.sqrt(2 * math.pi))

    def dgauss(x):
        return -x * gauss(x) / sigma ** 2

    hx = np.zeros((size, size))
    for i in range(size):
        for j in range(size):
            hx[i, j] = gauss(i - half) * dgauss(j - half)
    hx /= math.sqrt(np.sum(np.abs(hx) * np.abs(hx)))
    hy = hx.T

    def imfilter_replicate_conv(image, kernel):
        height, width = image.shape
        padded = np.pad(image, half, mode="edge")
        out = np.zeros_like(image)
        for i in range(size):
            for j in range(size):
                # out[y, x] += k[i, j] * image[y - (i - half), x - (j - half)]
                out += kernel[i, j] * padded[2 * half - i:2 * half - i + height,
                                             2 * half - j:2 * half - j + width]
        return out

    def amplitude(image):
        return np.sqrt(imfilter_replicate_conv(image, hx) ** 2 + imfilter_replicate_conv(image, hy) ** 2)

    error_map = (amplitude(pred) - amplitude(target)) ** 2
    return float(np.sum(error_map * region))


def _transcribed_connectivity_loss(pred, target, region, step=0.1):
    """compute_connectivity_error.m with scipy.ndimage.label for bwconncomp."""
    height, width = pred.shape
    steps = round(1 / step)
    thresholds = [k / steps for k in range(steps + 1)]
    l_map = -np.ones((height, width))
    for ii in range(1, len(thresholds)):
        both = (pred >= thresholds[ii]) & (target >= thresholds[ii])
        labels, count = ndimage.label(both, structure=[[0, 1, 0], [1, 1, 1], [0, 1, 0]])
        omega = np.zeros((height, width), dtype=bool)
        if count:
            best_label, best_size, best_first = 0, -1, None
            for label in range(1, count + 1):
                rows, cols = np.nonzero(labels == label)
                first_column_major = int(np.min(cols * height + rows))
                if len(rows) > best_size or (len(rows) == best_size and first_column_major < best_first):
                    best_label, best_size, best_first = label, len(rows), first_column_major
            omega = labels == best_label
        for y in range(height):
            for x in range(width):
                if l_map[y, x] == -1 and not omega[y, x]:
                    l_map[y, x] = thresholds[ii - 1]
    l_map[l_map == -1] = 1
    pred_d = pred - l_map
    target_d = target - l_map
    pred_phi = 1 - pred_d * (pred_d >= 0.15)
    target_phi = 1 - target_d * (target_d >= 0.15)
    return float(np.sum(np.abs(pred_phi - target_phi) * region))


def _random_matte_pair(rng, shape):
    """8-bit-quantised mattes with opaque, clear and soft parts, loosely correlated."""
    smooth = ndimage.gaussian_filter(rng.random(shape), 1.5)
    smooth = (smooth - smooth.min()) / (smooth.max() - smooth.min())
    truth = np.clip(3.0 * smooth - 1.0, 0.0, 1.0)
    estimate = np.clip(truth + 0.3 * (rng.random(shape) - 0.5), 0.0, 1.0)
    return np.round(estimate * 255) / 255, np.round(truth * 255) / 255


@pytest.mark.parametrize("seed", range(6))
def test_against_transcription_on_random_mattes(seed):
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(8, 30)), int(rng.integers(8, 30)))
    estimate, truth = _random_matte_pair(rng, shape)
    region = rng.random(shape) < 0.6
    region[0, 0] = True
    assert metrics.sad(estimate, truth, region, scaled=False) == pytest.approx(
        np.sum(np.abs(estimate - truth) * region), rel=1e-12)
    assert metrics.mse(estimate, truth, region) == pytest.approx(
        np.sum((estimate - truth) ** 2 * region) / region.sum(), rel=1e-12)
    assert metrics.gradient_error(estimate, truth, region, scaled=False) == pytest.approx(
        _transcribed_gradient_loss(estimate, truth, region), rel=1e-9)
    assert metrics.connectivity_error(estimate, truth, region, scaled=False) == pytest.approx(
        _transcribed_connectivity_loss(estimate, truth, region), rel=1e-9, abs=1e-12)
    # the same mattes as 8-bit codes give the same numbers
    as_uint8 = np.round(estimate * 255).astype(np.uint8)
    assert metrics.connectivity_error(as_uint8, truth, region) == pytest.approx(
        metrics.connectivity_error(estimate, truth, region), rel=1e-12)


def test_against_transcription_on_uniform_noise():
    rng = np.random.default_rng(7)
    estimate, truth = rng.random((15, 18)), rng.random((15, 18))
    region = np.ones((15, 18), dtype=bool)
    assert metrics.gradient_error(estimate, truth, scaled=False) == pytest.approx(
        _transcribed_gradient_loss(estimate, truth, region), rel=1e-9)
    assert metrics.connectivity_error(estimate, truth, scaled=False) == pytest.approx(
        _transcribed_connectivity_loss(estimate, truth, region), rel=1e-9)


def test_all_metrics_matches_the_single_functions():
    rng = np.random.default_rng(3)
    estimate, truth = _random_matte_pair(rng, (20, 24))
    region = rng.random((20, 24)) < 0.5
    result = metrics.all_metrics(estimate, truth, region)
    assert set(result) == {"sad", "mse", "gradient", "connectivity"}
    assert result["sad"] == metrics.sad(estimate, truth, region)
    assert result["mse"] == metrics.mse(estimate, truth, region)
    assert result["gradient"] == metrics.gradient_error(estimate, truth, region)
    assert result["connectivity"] == metrics.connectivity_error(estimate, truth, region)
    assert all(isinstance(value, float) for value in result.values())


# --------------------------------------------------------------------------
# Trimaps
# --------------------------------------------------------------------------

def test_unknown_region():
    trimap = np.array([[0, 128, 255], [1, 254, 0]], dtype=np.uint8)
    expected = np.array([[False, True, False], [True, True, False]])
    np.testing.assert_array_equal(metrics.unknown_region(trimap), expected)


def test_trimap_errors_by_hand():
    trimap = np.array([[255, 255, 128], [0, 0, 0]], dtype=np.uint8)
    truth = np.array([[1.0, 0.9, 0.5], [0.0, 0.1, 0.04]])
    # foreground: 2 pixels, 0.9 < 0.95 is wrong -> 1/2
    # background: 3 pixels, 0.1 > 0.05 is wrong -> 1/3
    # known: 2 wrong of 5; unknown: 1 of 6
    result = metrics.trimap_errors(trimap, truth)
    assert result == pytest.approx(
        {"fg_wrong": 0.5, "bg_wrong": 1 / 3, "known_wrong": 0.4, "unknown_share": 1 / 6})


def test_trimap_errors_empty_classes_and_bad_input():
    all_unknown = np.full((3, 3), 128, dtype=np.uint8)
    result = metrics.trimap_errors(all_unknown, np.zeros((3, 3)))
    assert result == {"fg_wrong": 0.0, "bg_wrong": 0.0, "known_wrong": 0.0, "unknown_share": 1.0}
    with pytest.raises(ValueError, match="shape"):
        metrics.trimap_errors(all_unknown, np.zeros((3, 4)))
    with pytest.raises(TypeError, match="integer"):
        metrics.trimap_errors(all_unknown / 255.0, np.zeros((3, 3)))
