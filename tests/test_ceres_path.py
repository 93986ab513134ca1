"""The Ceres path: analytic Jacobian blocks against the NumPy reference and
ceres::GradientChecker, and a solve through Ceres."""
import cv2
import numpy as np
import pytest

from defocusmatte import _core, reference, simulate_sensors, solver, synth

SIZE = (24, 32)
NO_REGULARISATION = dict(alpha_coherence=0.0, foreground_coherence=0.0, background_coherence=0.0,
                         discrimination=0.0)


def problem(r, seed=2):
    scene = synth.make_scene("noise", *SIZE, seed=seed)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, r, r)
    mixed = (scene.alpha > 0.004) & (scene.alpha < 0.996)
    band = cv2.dilate(mixed.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
    trimap = np.where(band, 128, np.where(scene.alpha > 0.5, 255, 0)).astype(np.uint8)
    return scene, images, trimap


@pytest.mark.parametrize("r", [0.4, 1.0, 2.5])
def test_ceres_gradient_matches_reference(rng, r):
    scene, images, trimap = problem(r)
    alpha = rng.random(SIZE).astype(np.float32)
    fg = rng.random(SIZE + (3,)).astype(np.float32)
    bg = rng.random(SIZE + (3,)).astype(np.float32)
    options = solver.make_options(NO_REGULARISATION)
    cost, ga, gf, gb, worst = _core._testing.ceres_check(*images, trimap, r, r, options, alpha, fg, bg)
    # the point's fixed entries come from the trimap: known alpha 0/1 etc.
    free = trimap == 128
    alpha_pt = np.where(trimap == 255, 1.0, np.where(trimap == 0, 0.0, alpha))
    rig = reference.three_sensor_rig(r, r, options.pinhole_weight)
    # the reference at the same point (F/B of known pixels as the solver fixes them)
    res = solver.solve(*images, trimap, r, r, dict(NO_REGULARISATION, max_iterations=0, levels=1),
                       initial=(alpha, fg, bg))
    ref_cost = reference.cost(res.alpha, res.foreground, res.background, images, rig)
    # Ceres drops the data rows that touch no free entry; they are constants
    ga_ref, gf_ref, gb_ref = reference.gradient(res.alpha, res.foreground, res.background, images, rig)
    assert cost <= ref_cost * (1 + 1e-6) and cost > 0
    np.testing.assert_allclose(ga[free], ga_ref[free], rtol=1e-4, atol=1e-5 * np.abs(ga_ref).max())
    np.testing.assert_allclose(gf[free], gf_ref[free], rtol=1e-4, atol=1e-5 * np.abs(gf_ref).max())
    bg_free = gb != 0
    np.testing.assert_allclose(gb[bg_free], gb_ref[bg_free], rtol=1e-4, atol=1e-5 * np.abs(gb_ref).max())
    assert np.allclose(alpha_pt[free], res.alpha[free])
    assert worst < 1e-6, f"GradientChecker: worst relative error {worst}"


def test_gradient_checker_catches_regularisation_rows_too(rng):
    scene, images, trimap = problem(1.0)
    options = solver.make_options(dict(alpha_coherence=0.1, discrimination=0.1, foreground_coherence=0.1))
    a = rng.random(SIZE).astype(np.float32)
    f = rng.random(SIZE + (3,)).astype(np.float32)
    b = rng.random(SIZE + (3,)).astype(np.float32)
    with_rows = _core._testing.ceres_check(*images, trimap, 1.0, 1.0, options, a, f, b)
    without = _core._testing.ceres_check(*images, trimap, 1.0, 1.0, solver.make_options(NO_REGULARISATION), a, f, b)
    assert with_rows[0] > without[0]  # the rows add cost
    assert with_rows[4] < 1e-6


@pytest.mark.parametrize("linear_solver, dogleg", [("cgnr", False), ("sparse_normal_cholesky", True)])
def test_ceres_solve_halves_the_start_band_error_and_cuts_the_cost_tenfold(linear_solver, dogleg):
    scene, images, trimap = problem(1.5)
    band = trimap == 128
    start = solver.solve(*images, trimap, 1.5, 1.5, dict(max_iterations=0, levels=1))
    result = solver.solve(*images, trimap, 1.5, 1.5, dict(path="ceres", ceres_linear_solver=linear_solver,
                                                          ceres_dogleg=dogleg, max_iterations=30, levels=1))
    assert result.level_paths == ["ceres"] and result.termination.startswith("ceres_")
    error = np.abs(result.alpha - scene.alpha)[band].mean()
    assert error < 0.5 * np.abs(start.alpha - scene.alpha)[band].mean()  # measured at most 0.082 against 0.26
    assert sum(result.final_costs.values()) < 0.004 * sum(result.initial_costs.values())  # measured at most 0.0014


def test_invalid_ceres_options_raise_before_solving():
    _, images, trimap = problem(1.0)
    with pytest.raises(ValueError, match="dogleg"):
        solver.solve(*images, trimap, 1.0, 1.0, dict(path="ceres", ceres_dogleg=True))
    with pytest.raises(ValueError, match="ceres_linear_solver"):
        solver.solve(*images, trimap, 1.0, 1.0, dict(path="ceres", ceres_linear_solver="magic"))
    with pytest.raises(ValueError, match="MB"):
        solver.solve(*images, trimap, 1.0, 1.0, dict(path="ceres", ceres_memory_limit_mb=0.001))


def test_auto_picks_the_matrix_free_path_by_default():
    _, images, trimap = problem(1.0)
    assert solver.solve(*images, trimap, 1.0, 1.0, dict(max_iterations=1)).level_paths == ["matrix_free"]
