"""alpha_sigma: the per-pixel standard deviation of alpha (NOTES §4, issue 18).

sigma(i) = min(cap, sqrt(sigma_n^2 [(H_i + ridge I)^-1]_alpha,alpha)), H_i the
pixel's block of J^T J of the data rows only, sigma_n^2 the mean squared
weighted data residual over the unknown region, then bounded: the standard
deviation of N(alpha_i, sigma(i)^2) truncated to [0, 1] (cpp/solver/confidence.h)."""
import cv2
import numpy as np
import pytest
from scipy import stats

from defocusmatte import _core, reference, simulate_sensors, solver, synth

RIDGE, CAP = 1e-6, 0.5


def band_trimap(alpha, grow=4):
    mixed = (alpha > 0.004) & (alpha < 0.996)
    band = cv2.dilate(mixed.astype(np.uint8), np.ones((2 * grow + 1, 2 * grow + 1), np.uint8)) > 0
    return np.where(band, 128, np.where(alpha > 0.5, 255, 0)).astype(np.uint8)


def noisy(images, sigma, seed):
    rng = np.random.default_rng(seed)
    return [np.clip(i + rng.normal(0, sigma, i.shape), 0, 1).astype(np.float32) for i in images]


def bounded(alpha, sigma):
    """The standard deviation of N(alpha, sigma^2) truncated to [0, 1] (SciPy's truncnorm)."""
    return float(stats.truncnorm.std(-alpha / sigma, (1.0 - alpha) / sigma, loc=alpha, scale=sigma))


def test_bounded_sigma_is_the_truncated_normal_s_standard_deviation():
    alpha = np.array([0.0, 0.02, 0.3, 0.5, 0.97, 1.0, 0.5, 0.0])
    sigma = np.array([0.05, 0.1, 0.2, 0.01, 0.3, 0.5, 0.5, 1e-4])
    for a, s in zip(alpha, sigma):
        assert _core._testing.bounded_sigma(float(a), float(s)) == pytest.approx(bounded(a, s), rel=1e-6)
    assert _core._testing.bounded_sigma(0.5, 1e-3) == pytest.approx(1e-3, rel=1e-6)  # far from the bounds: sigma


def oracle_sigma(point, images, trimap, rig, pixels):
    """sigma_alpha at `pixels` from the NumPy model: residuals at `point`, the
    data block of each pixel from central differences of every residual with
    respect to its 7 variables (exact: the model is bilinear in them)."""
    alpha, fg, bg = (np.asarray(a, np.float64) for a in point)
    res = reference.residuals(alpha, fg, bg, images, rig)
    unknown = (trimap != 0) & (trimap != 255)
    noise_variance = sum(float(np.sum(r[unknown] ** 2)) for r in res) / (len(res) * 3 * unknown.sum())
    eps = 1e-3
    out = []
    for y, x in pixels:
        columns = []
        for k in range(7):
            moved = []
            for sign in (1, -1):
                a, f, b = alpha.copy(), fg.copy(), bg.copy()
                if k == 0:
                    a[y, x] += sign * eps
                elif k <= 3:
                    f[y, x, k - 1] += sign * eps
                else:
                    b[y, x, k - 4] += sign * eps
                moved.append(np.concatenate([r.ravel() for r in reference.residuals(a, f, b, images, rig)]))
            columns.append((moved[0] - moved[1]) / (2 * eps))
        J = np.stack(columns, axis=1)
        H = J.T @ J + RIDGE * np.eye(7)
        out.append(bounded(alpha[y, x], min(CAP, np.sqrt(noise_variance * np.linalg.inv(H)[0, 0]))))
    return np.array(out), noise_variance


def tiny_problem(rf=2.5, rb=3.0, seed=4):
    scene = synth.noise_scene(28, 36, seed=seed)
    images = noisy(simulate_sensors(scene.alpha, scene.foreground, scene.background, rf, rb), 0.01, seed)
    trimap = np.full(scene.alpha.shape, 128, np.uint8)
    trimap[:, :3] = 0
    trimap[:3, :] = 0
    return scene, images, trimap


def test_sigma_matches_the_numpy_data_block_at_the_solution():
    rf, rb = 2.5, 3.0
    scene, images, trimap = tiny_problem(rf, rb)
    options = solver.make_options(dict(levels=1, max_iterations=8))
    result = solver.solve(*images, trimap, rf, rb, options)
    rig = reference.three_sensor_rig(rf, rb, options.pinhole_weight)
    # interior pixels (more than a blur radius from the border): the clamped border is not modelled
    rng = np.random.default_rng(0)
    pixels = [(int(y), int(x)) for y, x in zip(rng.integers(8, 20, 8), rng.integers(8, 28, 8))]
    want, noise_variance = oracle_sigma((result.alpha, result.foreground, result.background), images, trimap,
                                        rig, pixels)
    assert result.noise_variance == pytest.approx(noise_variance, rel=1e-4)
    got = np.array([result.alpha_sigma[p] for p in pixels])
    assert np.all(want > 0) and np.all(want < CAP)
    np.testing.assert_allclose(got, want, rtol=1e-3)


def test_sigma_matches_at_any_point_and_uses_no_regularisation(rng):
    """At a random point, with strong regularisation and the Laplacian on: the
    data block alone (a regularisation diagonal would shrink sigma)."""
    rf, rb = 2.5, 3.0
    _, images, trimap = tiny_problem(rf, rb, seed=7)
    # random in the unknown region, what the solver fixes elsewhere (its start: max_iterations=0)
    start = solver.solve(*images, trimap, rf, rb, dict(levels=1, max_iterations=0))
    unknown = trimap == 128
    point = tuple(np.where(unknown if a.ndim == 2 else unknown[..., None], rng.random(a.shape), a)
                  .astype(np.float32) for a in (start.alpha, start.foreground, start.background))
    options = solver.make_options(dict(alpha_coherence=3.0, discrimination=1.0, matting_laplacian=1.0))
    sigma, noise_variance = _core._testing.alpha_sigma_check(*images, trimap, rf, rb, options, *point)
    rig = reference.three_sensor_rig(rf, rb, options.pinhole_weight)
    pixels = [(10, 12), (14, 20), (18, 25), (9, 9)]
    want, want_noise = oracle_sigma(point, images, trimap, rig, pixels)
    assert noise_variance == pytest.approx(want_noise, rel=1e-4)
    np.testing.assert_allclose([sigma[p] for p in pixels], want, rtol=1e-3)


def test_sigma_is_zero_where_known_and_capped():
    scene, images, trimap = tiny_problem()
    result = solver.solve(*images, trimap, 2.5, 3.0, dict(levels=1, max_iterations=3))
    known = (trimap == 0) | (trimap == 255)
    assert result.alpha_sigma.shape == trimap.shape and result.alpha_sigma.dtype == np.float32
    assert np.all(result.alpha_sigma[known] == 0)
    assert np.all(result.alpha_sigma[~known] > 0) and result.alpha_sigma.max() <= CAP
    assert "alpha_sigma" in result.seconds


def test_sigma_is_larger_over_a_textureless_background():
    """Same foreground and matte, over a textured and over a flat background:
    the data say less about alpha over the flat one."""
    scene = synth.noise_scene(64, 80, seed=2)
    flat = np.broadcast_to(scene.background.reshape(-1, 3).mean(axis=0), scene.background.shape)
    trimap = band_trimap(scene.alpha)
    unknown = trimap == 128
    means = {}
    for name, back in (("texture", scene.background), ("flat", np.ascontiguousarray(flat, np.float32))):
        images = noisy(simulate_sensors(scene.alpha, scene.foreground, back, 3.0, 3.0), 0.005, 1)
        result = solver.solve(*images, trimap, 3.0, 3.0)
        assert np.all(result.alpha_sigma[~unknown] == 0)
        means[name] = float(np.median(result.alpha_sigma[unknown]))
    assert means["flat"] > 2 * means["texture"], means
