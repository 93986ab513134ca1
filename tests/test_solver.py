"""The matting solver on the filter model's own noise-free scenes (true trimap)."""
import cv2
import numpy as np
import pytest

from defocusmatte import _core, reference, simulate_sensors, solver, synth

SIZE = (96, 128)


def true_trimap(alpha, grow=4):
    mixed = (alpha > 0.004) & (alpha < 0.996)
    band = cv2.dilate(mixed.astype(np.uint8), np.ones((2 * grow + 1, 2 * grow + 1), np.uint8)) > 0
    return np.where(band, 128, np.where(alpha > 0.5, 255, 0)).astype(np.uint8), band


def own_data(kind, r, background="texture", seed=1):
    scene = synth.make_scene(kind, *SIZE, seed=seed, background=background)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, r, r)
    trimap, band = true_trimap(scene.alpha)
    return scene, images, trimap, band


def solve_seeds(kind, r, options=None, seeds=(1, 2, 3)):
    """The solve on own_data(kind, r, seed) for each seed: (results, median mean |alpha - gt| over the
    unknown band, median final / initial cost).  A median over scenes, because a single one can stall
    in the gaps between strands, where F is barely seen (at r = 3 up to 0.036 on seed 1, 0.004 on seed 3)."""
    total = lambda costs: sum(costs.values())  # noqa: E731
    results, errors, reductions = [], [], []
    for seed in seeds:
        scene, images, trimap, band = own_data(kind, r, seed=seed)
        result = solver.solve(*images, trimap, r, r, options)
        results.append((result, trimap))
        errors.append(float(np.abs(result.alpha - scene.alpha)[band].mean()))
        reductions.append(total(result.final_costs) / total(result.initial_costs))
    return results, float(np.median(errors)), float(np.median(reductions))


@pytest.mark.parametrize("kind", ["hair", "noise"])
@pytest.mark.parametrize("r", [3.0, 6.7])
def test_recovers_alpha_on_own_data(kind, r):
    results, error, reduction = solve_seeds(kind, r)
    assert error <= 0.02, f"median mean |alpha - gt| over the unknown region = {error:.4f}"  # measured at most 0.012
    # at r = 3 the strands' gaps leave the cost higher (hair: measured 1.8e-4; r = 6.7: at most 1.0e-5)
    assert reduction < (1e-3 if r < 5 else 4e-5), f"median final / initial cost = {reduction:.2e}"
    for result, trimap in results:
        # known pixels stay fixed, every unknown stays in [0, 1]
        assert np.all(result.alpha[trimap == 255] == 1) and np.all(result.alpha[trimap == 0] == 0)
        for a in (result.alpha, result.foreground, result.background):
            assert a.dtype == np.float32 and a.min() >= 0 and a.max() <= 1
        assert result.termination in ("function_tolerance", "alpha_tolerance", "step_tolerance",
                                      "gradient_tolerance", "max_iterations")
        assert result.iterations > 0 and result.seconds["total"] > 0


def test_converges_from_noise(rng):
    """Paper Fig. 11: F and B (and alpha) in the unknown region seeded with noise."""
    scene, images, trimap, band = own_data("noise", 6.7)
    result = solver.solve(*images, trimap, 6.7, 6.7, dict(initial="noise", seed=3))
    assert np.abs(result.alpha - scene.alpha)[band].mean() <= 0.0075  # measured 0.0024


def test_start_point_is_used():
    scene, images, trimap, band = own_data("hair", 6.7)
    truth = (scene.alpha, scene.foreground, scene.background)
    result = solver.solve(*images, trimap, 6.7, 6.7, dict(max_iterations=0), initial=truth)
    np.testing.assert_array_equal(result.alpha, scene.alpha)


def test_more_iterations_lower_the_cost():
    _, images, trimap, _ = own_data("hair", 3.0)
    costs = [sum(solver.solve(*images, trimap, 3.0, 3.0, dict(max_iterations=k, levels=1)).final_costs.values())
             for k in (0, 2, 6)]
    assert costs[0] > costs[1] > costs[2]


def test_regularisation_terms_are_reported_and_switchable():
    _, images, trimap, _ = own_data("noise", 3.0)
    on = solver.solve(*images, trimap, 3.0, 3.0, dict(max_iterations=1, levels=1, discrimination=0.1))
    off = solver.solve(*images, trimap, 3.0, 3.0, dict(max_iterations=1, levels=1, discrimination=0.0,
                                                       alpha_coherence=0.0))
    assert on.initial_costs["discrimination"] > 0
    assert off.initial_costs["discrimination"] == 0 and off.initial_costs["alpha_coherence"] == 0
    assert {"data_pinhole", "data_foreground", "data_background"} <= set(on.final_costs)


@pytest.mark.parametrize("change, message", [
    (lambda p, f, b, t: (p, f, b, np.zeros_like(t)), "no unknown"),
    (lambda p, f, b, t: (p, f, b, np.full_like(t, 255)), "no unknown"),
    (lambda p, f, b, t: (p.astype(np.float64), f, b, t), "float32"),
    (lambda p, f, b, t: (p, f[:-1], b, t), "shape"),
    (lambda p, f, b, t: (p, f, b, t[:-1]), "trimap"),
    (lambda p, f, b, t: (np.where(p > 0.5, np.nan, p).astype(np.float32), f, b, t), "non-finite"),
])
def test_bad_input_raises_value_error(change, message):
    _, images, trimap, _ = own_data("noise", 3.0)
    with pytest.raises(ValueError, match=message):
        solver.solve(*change(*images, trimap), 3.0, 3.0)


@pytest.mark.parametrize("options", [dict(levels=0), dict(max_cg_iterations=0), dict(cg_tolerance=2.0),
                                     dict(alpha_coherence=-1.0), dict(no_such_option=1),
                                     dict(initial="guess"), dict(pinhole_weight=float("nan")),
                                     dict(backtracking_steps=-1), dict(bound_margin=0.5),
                                     dict(bound_margin=float("nan")), dict(laplacian_textured=1.5),
                                     dict(laplacian_textured=float("nan"))])
def test_bad_options_raise_value_error(options):
    _, images, trimap, _ = own_data("noise", 3.0)
    with pytest.raises(ValueError):
        solver.solve(*images, trimap, 3.0, 3.0, options)


@pytest.mark.parametrize("r", [-1.0, float("nan"), 2000.0])
def test_bad_radius_raises_value_error(r):
    _, images, trimap, _ = own_data("noise", 3.0)
    with pytest.raises(ValueError):
        solver.solve(*images, trimap, r, 3.0)


def test_matting_laplacian_prior_helps_over_a_smooth_background():
    """Where B has no texture the data say little more than alpha (F - B); the
    closed-form matting Laplacian (Levin et al. 2008) as a prior decides."""
    scene, images, trimap, band = own_data("hair", 6.7, background="smooth")
    plain = solver.solve(*images, trimap, 6.7, 6.7)
    prior = solver.solve(*images, trimap, 6.7, 6.7, dict(matting_laplacian=0.01))
    error = lambda r: np.abs(r.alpha - scene.alpha)[band].mean()  # noqa: E731
    assert prior.final_costs["matting_laplacian"] > 0 and plain.final_costs["matting_laplacian"] == 0
    assert error(prior) < 0.2 * error(plain)  # measured 0.0057 against 0.085 (0.067)
    with pytest.raises(ValueError, match="matrix-free"):
        solver.solve(*images, trimap, 6.7, 6.7, dict(matting_laplacian=0.01, path="ceres"))


# --- the matrix-free objective's products ------------------------------------

ROWS = dict(alpha_coherence=0.05, foreground_coherence=0.05, background_coherence=0.05,
            background_frequency=0.05)


def small_problem(r=2.5, seed=4):
    scene = synth.make_scene("hair", 24, 32, seed=seed)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, r, r)
    trimap, _ = true_trimap(scene.alpha, grow=2)
    return scene, images, trimap


def test_matrix_free_gradient_matches_the_ceres_problem(rng):
    """Both paths build the same rows; the Ceres gradient is checked against the reference."""

    scene, images, trimap = small_problem()
    point = (rng.random(trimap.shape).astype(np.float32), rng.random(images[0].shape).astype(np.float32),
             rng.random(images[0].shape).astype(np.float32))
    options = solver.make_options(dict(ROWS, discrimination=0.05))
    cost, gradient, *_ = _core._testing.matrix_free_check(*images, trimap, 2.5, 2.5, options, *point, direction=point)
    ceres_cost, *ceres_gradient, _ = _core._testing.ceres_check(*images, trimap, 2.5, 2.5, options, *point)
    # Ceres leaves out the data rows that touch no free entry (constants), so its cost is lower
    assert ceres_cost <= cost
    for ours, theirs in zip(gradient, ceres_gradient):
        nonzero = theirs != 0
        np.testing.assert_allclose(ours[nonzero], theirs[nonzero], rtol=1e-3,
                                   atol=1e-5 * np.abs(theirs).max())


@pytest.mark.parametrize("laplacian", [0.0, 0.3])
def test_normal_times_is_the_gauss_newton_product(rng, laplacian):
    """At the truth of noise-free own data the data residuals vanish, and every
    regularisation row used here is linear, so J^T J d is the derivative of the
    gradient along d: compare with central differences.  (F coherence is left
    out: its weights switch with |grad alpha| between the two points.)"""

    scene, images, trimap = small_problem()
    options = solver.make_options(dict(ROWS, foreground_coherence=0.0, matting_laplacian=laplacian))
    truth = (scene.alpha, scene.foreground, scene.background)
    direction = tuple(rng.standard_normal(a.shape).astype(np.float32) for a in truth)
    _, _, normal_times, _ = _core._testing.matrix_free_check(*images, trimap, 2.5, 2.5, options, *truth, direction=direction)
    eps = 1e-2

    def gradient_at(sign):
        moved = tuple((a + sign * eps * d).astype(np.float32) for a, d in zip(truth, direction))
        return _core._testing.matrix_free_check(*images, trimap, 2.5, 2.5, options, *moved, direction=direction)[1]

    plus, minus = gradient_at(+1), gradient_at(-1)
    for ours, p, m in zip(normal_times, plus, minus):
        finite = (p - m) / (2 * eps)
        assert np.abs(ours).max() > 0
        np.testing.assert_allclose(ours, finite, rtol=0, atol=2e-3 * np.abs(finite).max())


# --- per-pixel sensor weights (MattingInput::pixel_weights) -------------------

def weighted_rig(rf, rb, options, weights):
    """reference.three_sensor_rig with each sensor's weight times its pixel weights (H x W x 1 arrays)."""
    rig = reference.three_sensor_rig(rf, rb, options.pinhole_weight)
    return [(rh, rg, w if m is None else w * np.asarray(m, np.float64)[..., None])
            for (rh, rg, w), m in zip(rig, weights)]


def test_pixel_weights_scale_each_sensor_s_rows_as_the_numpy_reference(rng):
    """Cost, gradient J^T e and J^T J d of the data rows with random per-pixel weights on two sensors, against
    the reference's rows w_s m_s (C_s - I_s) (the reference takes an array for w_s)."""
    scene, images, _ = small_problem()
    H, W = scene.alpha.shape
    trimap = np.full((H, W), 128, np.uint8)  # every entry free: the point is used as given everywhere
    point = (rng.random((H, W)).astype(np.float32), rng.random((H, W, 3)).astype(np.float32),
             rng.random((H, W, 3)).astype(np.float32))
    direction = tuple(rng.standard_normal(a.shape).astype(np.float32) for a in point)
    weights = (None, rng.random((H, W)).astype(np.float32), np.where(rng.random((H, W)) < 0.3, 0.0, 1.0)
               .astype(np.float32))
    options = solver.make_options(dict(TERMS_OFF))
    cost, gradient, normal_times, _ = _core._testing.matrix_free_check(
        *images, trimap, 2.5, 2.5, options, *point, direction=direction, pixel_weights=weights)
    rig = weighted_rig(2.5, 2.5, options, weights)
    assert cost == pytest.approx(reference.cost(*point, images, rig), rel=1e-4)
    want_gradient = reference.gradient(*point, images, rig)
    want_normal = reference.jacobian_transpose_times(*point, rig, reference.jacobian_times(*point, rig, *direction))
    free = trimap == 128
    for ours, want, got_normal, want_n in zip(gradient, want_gradient, normal_times, want_normal):
        region = free if ours.ndim == 2 else np.repeat(free[..., None], 3, axis=2)
        np.testing.assert_allclose(ours[region], want[region], rtol=1e-3, atol=1e-5 * np.abs(want).max())
        np.testing.assert_allclose(got_normal[region], want_n[region], rtol=1e-3, atol=1e-5 * np.abs(want_n).max())
    # the weights matter: without them the gradient is another
    unweighted = _core._testing.matrix_free_check(*images, trimap, 2.5, 2.5, options, *point, direction=direction)[1]
    assert np.abs(unweighted[0] - gradient[0])[free].max() > 1e-3 * np.abs(gradient[0]).max()


def test_a_zero_pixel_weight_makes_the_solve_blind_to_that_sensor_s_pixels():
    """What a sensor shows where its weight is 0 cannot change the solve (given its start: the solver's own
    estimate reads the images); without the weights the same corruption moves alpha by up to 1."""
    scene = synth.noise_scene(48, 64, seed=3)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 2.5, 3.0)
    trimap = np.full(scene.alpha.shape, 128, np.uint8)
    trimap[:, :3] = 0
    # no Laplacian: its windows' texture scale reads the background-focused image
    options = dict(levels=2, max_iterations=15, matting_laplacian=0.0)
    start = solver.solve(*images, trimap, 2.5, 3.0, dict(levels=1, max_iterations=0))
    initial = (start.alpha, start.foreground, start.background)
    seen = np.ones(trimap.shape, np.float32)
    seen[:, 40:] = 0.0
    corrupted = [np.array(i, copy=True) for i in images]
    corrupted[1][:, 40:] = np.random.default_rng(0).random(corrupted[1][:, 40:].shape)
    corrupted[2][:, 40:] = 0.3
    clean = solver.solve(*images, trimap, 2.5, 3.0, options, initial=initial, pixel_weights=(None, seen, seen))
    blind = solver.solve(*corrupted, trimap, 2.5, 3.0, options, initial=initial, pixel_weights=(None, seen, seen))
    np.testing.assert_array_equal(blind.alpha, clean.alpha)
    np.testing.assert_array_equal(blind.alpha_sigma, clean.alpha_sigma)
    assert blind.noise_variance == clean.noise_variance
    misled = solver.solve(*corrupted, trimap, 2.5, 3.0, options, initial=initial)
    assert np.abs(misled.alpha - clean.alpha).max() > 0.3


def test_a_uniform_pixel_weight_is_the_sensor_s_weight():
    """Weight 1/2 on every pinhole pixel is pinhole_weight halved: the same solve, sigma and noise level."""
    scene = synth.noise_scene(32, 40, seed=5)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 2.0, 2.5)
    trimap = np.full(scene.alpha.shape, 128, np.uint8)
    trimap[:3] = 0
    options = solver.make_options(dict(levels=1, max_iterations=10))
    half = np.full(trimap.shape, 0.5, np.float32)
    weighted = solver.solve(*images, trimap, 2.0, 2.5, options, pixel_weights=(half, None, None))
    scaled = solver.solve(*images, trimap, 2.0, 2.5, dict(levels=1, max_iterations=10,
                                                          pinhole_weight=0.5 * options.pinhole_weight))
    np.testing.assert_allclose(weighted.alpha, scaled.alpha, atol=1e-6)
    np.testing.assert_allclose(weighted.alpha_sigma, scaled.alpha_sigma, rtol=1e-5, atol=1e-7)
    assert weighted.noise_variance == pytest.approx(scaled.noise_variance, rel=1e-5)


@pytest.mark.parametrize("weights, message", [
    ("bad length", "pixel_weights must be"),
    ("out of range", r"\[0, 1\]"),
    ("nan", "non-finite"),
    ("wrong shape", "foreground pixel weights"),
    ("ceres", "matrix-free"),
])
def test_bad_pixel_weights_are_a_value_error(weights, message):
    scene, images, trimap = small_problem()
    H, W = trimap.shape
    ones = np.ones((H, W), np.float32)
    options = dict(levels=1, max_iterations=1)
    given = {"bad length": (ones, ones), "out of range": (None, ones * 1.5, None),
             "nan": (None, None, np.full((H, W), np.nan, np.float32)),
             "wrong shape": (None, np.ones((H, W + 1), np.float32), None), "ceres": (None, ones, ones)}[weights]
    if weights == "ceres":
        options["path"] = "ceres"
    with pytest.raises(ValueError, match=message):
        solver.solve(*images, trimap, 2.5, 2.5, options, pixel_weights=given)


def test_log_iterations_writes_one_line_per_step(capfd):
    scene, images, trimap = small_problem()
    result = solver.solve(*images, trimap, 2.5, 2.5, dict(log_iterations=True, max_iterations=3, levels=1,
                                                         alpha_tolerance=0.0))
    lines = [line for line in capfd.readouterr().err.splitlines() if line.startswith("[32x24] step")]
    assert len(lines) == result.iterations == 3
    first_cost = float(lines[0].split("cost ")[1].split(" ")[0])
    assert first_cost == pytest.approx(sum(result.initial_costs.values()), rel=1e-4)
    quiet = solver.solve(*images, trimap, 2.5, 2.5, dict(max_iterations=1, levels=1))
    assert "step" not in capfd.readouterr().err and quiet.iterations == 1
    # or to a callable of the caller's (issue 17: Python and the CLI route the solver's log)
    routed = []
    again = solver.solve(*images, trimap, 2.5, 2.5, dict(log_iterations=True, max_iterations=3, levels=1,
                                                        alpha_tolerance=0.0, log=routed.append))
    assert "step" not in capfd.readouterr().err
    assert [line.split("  ")[0] for line in routed] == [line.split("  ")[0] for line in lines]
    assert again.iterations == 3 and all(line.startswith("[32x24] step") for line in routed)


def test_projected_gradient_path_descends():
    """The paper's §7.1 minimiser: every accepted step lowers the cost, bounds and known pixels hold."""
    scene, images, trimap, band = own_data("noise", 3.0)
    start = solver.solve(*images, trimap, 3.0, 3.0, dict(max_iterations=0, levels=1))
    result = solver.solve(*images, trimap, 3.0, 3.0, dict(path="projected_gradient", max_iterations=40, levels=1,
                                                         function_tolerance=0.0))
    assert result.level_paths == ["projected_gradient"]
    costs = np.array(result.cost_history)
    assert len(costs) > 10 and np.all(np.diff(costs) < 0)
    assert sum(result.final_costs.values()) < 0.06 * sum(result.initial_costs.values())  # measured 0.021
    # (40 plain gradient steps lower the cost mostly through F and B: alpha itself
    # gets no better yet; BENCHMARKS.md compares the paths' SAD against time)
    assert not np.array_equal(result.alpha, start.alpha)
    assert np.all(result.alpha[trimap == 255] == 1) and np.all(result.alpha[trimap == 0] == 0)
    assert result.alpha.min() >= 0 and result.alpha.max() <= 1
    with pytest.raises(ValueError, match="alpha_step_weight"):
        solver.solve(*images, trimap, 3.0, 3.0, dict(path="projected_gradient", alpha_step_weight=0.0))


def test_block_preconditioner_needs_fewer_cg_iterations_than_scalar_jacobi():
    _, images, trimap, _ = own_data("hair", 3.0)
    options = dict(max_iterations=4, levels=1, alpha_tolerance=0.0, function_tolerance=0.0)
    block = solver.solve(*images, trimap, 3.0, 3.0, options)
    scalar = solver.solve(*images, trimap, 3.0, 3.0, dict(options, block_preconditioner=False))
    assert block.iterations == scalar.iterations == 4
    assert block.cg_iterations < scalar.cg_iterations  # measured 143 against 319


def _flat_patch_scene(r=6.7):
    """An opaque disc whose inner part is one flat colour over a textured
    background; the trimap leaves that flat part unknown, surrounded by a
    ring of known foreground, so only the start can tell it is opaque."""
    H, W = SIZE
    rng = np.random.default_rng(5)
    yy, xx = np.mgrid[0:H, 0:W]
    dist = np.hypot(yy - H / 2, xx - W / 2)
    alpha = np.clip(40.0 - dist, 0.0, 1.0).astype(np.float32)
    fg = rng.uniform(0.2, 0.9, (H, W, 3)).astype(np.float32)
    fg[dist < 30] = (0.7, 0.5, 0.3)
    bg = rng.uniform(0.05, 0.6, (H, W, 3)).astype(np.float32)
    images = simulate_sensors(alpha, fg, bg, r, r)
    trimap = np.full((H, W), 128, np.uint8)
    trimap[dist > 45] = 0
    trimap[(dist > 22) & (dist < 34)] = 255
    return alpha, images, trimap, dist < 18


def test_paint_untextured_starts_a_flat_unknown_patch_from_its_surroundings():
    alpha, images, trimap, patch = _flat_patch_scene()
    start = {k: solver.solve(*images, trimap, 6.7, 6.7, dict(max_iterations=0, levels=1, paint_untextured=k))
             for k in (False, True)}
    np.testing.assert_allclose(start[False].alpha[patch], 0.5, atol=0.003)  # measured 0.00097
    assert np.abs(start[True].alpha[patch] - 1.0).mean() < 0.03  # measured 0.0094
    # the textured band at the disc's edge starts from the defocus estimate either way
    band = (trimap == 128) & ~patch & (np.abs(alpha - 0.5) < 0.5)
    np.testing.assert_allclose(start[True].alpha[band], start[False].alpha[band], atol=0.2)  # measured 0.096


@pytest.mark.parametrize("options", [dict(backtracking_steps=3), dict(bound_margin=0.01),
                                     dict(backtracking_steps=3, bound_margin=0.01)])
def test_backtracking_and_bound_margin_keep_the_solution(options):
    # five seeds: which seed's solve stalls in the strands' gaps moves with the rounding (a change of the
    # products' floating-point order took one seed's reduction from 1.6e-5 to 2.4e-4), and three leave the
    # median to that one
    _, error, reduction = solve_seeds("hair", 6.7, options, seeds=(1, 2, 3, 4, 5))
    assert error <= 0.013  # measured at most 0.0047
    assert reduction < 2e-4  # measured at most 7.7e-5



@pytest.mark.parametrize("epsilon", [1e-7, 1e-3])
def test_matting_laplacian_cost_matches_the_numpy_reference(rng, epsilon):
    # The prior's cost at the start, 1/2 w^2 alpha^T L alpha, with L built
    # window by window in NumPy over the windows holding an unknown pixel.
    scene = synth.noise_scene(24, 32, seed=4)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 2.0, 2.0)
    trimap = np.full((24, 32), 128, np.uint8)
    trimap[:, :5] = 0
    trimap[:, -5:] = 255
    weight = 0.3
    result = solver.solve(*images, trimap, 2.0, 2.0, dict(levels=1, max_iterations=0, matting_laplacian=weight,
                                                          laplacian_epsilon=epsilon))
    L = reference.matting_laplacian(images[0], trimap == 128, epsilon)
    alpha = result.alpha.astype(np.float64).ravel()
    expected = 0.5 * weight ** 2 * alpha @ (L @ alpha)
    assert expected > 0
    np.testing.assert_allclose(result.initial_costs["matting_laplacian"], expected, rtol=2e-3)


def test_the_laplacian_keeps_laplacian_textured_of_its_weight_where_the_background_shows_texture(rng):
    # Each window's share of L is 1 - (1 - laplacian_textured) * texture at its centre, texture the
    # background-focused sensor's detail at r_B (reference.background_texture): the gradient of the
    # prior at a random point against NumPy.  Half the background is flat, so both ends of the scale occur.
    H, W, images, trimap, point = regularisation_problem(rng, seed=5)
    flat = np.array(images[2])
    flat[:, : W // 2] = flat[:, : W // 2].mean(axis=(0, 1))
    images = (images[0], images[1], flat)
    textured = 0.2
    options = [solver.make_options(dict(TERMS_OFF, levels=1, matting_laplacian=0.3, laplacian_textured=share))
               for share in (textured, 1.0)]
    off = solver.make_options(dict(TERMS_OFF, levels=1))
    grad_off = _core._testing.matrix_free_check(*images, trimap, 2.0, 2.0, off, *point, direction=point)[1][0]
    free = trimap == 128
    alpha = np.where(free, point[0], trimap / 255.0).astype(np.float64).ravel()
    texture = reference.background_texture(images[2], 2.0)
    assert texture[:, 3: W // 2 - 3].max() < 0.05 and texture[:, W // 2 + 3:].min() > 0.3
    for opts, scale in zip(options, (1.0 - (1.0 - textured) * texture, None)):
        ours = _core._testing.matrix_free_check(*images, trimap, 2.0, 2.0, opts, *point, direction=point)[1][0]
        L = reference.matting_laplacian(images[0], free, opts.regularization.laplacian_epsilon, scale)
        expected = 0.3 ** 2 * (L @ alpha).reshape(H, W)
        scale_max = np.abs(expected[free]).max()
        np.testing.assert_allclose((ours - grad_off)[free], expected[free], rtol=1e-3, atol=1e-4 * scale_max)


REGULARIZATION_TERMS = {
    "alpha_coherence": dict(alpha_coherence=0.3),
    "alpha_coherence_sharp_edges": dict(alpha_coherence=0.3, edge_scale=0.01),
    "foreground_coherence": dict(foreground_coherence=0.3, alpha_edge=0.3),
    "background_coherence": dict(background_coherence=0.3),
    "background_frequency": dict(background_frequency=0.3),
    "discrimination": dict(discrimination=0.3),
    "matting_laplacian": dict(matting_laplacian=0.3),
}
TERMS_OFF = dict(alpha_coherence=0.0, foreground_coherence=0.0, background_coherence=0.0, discrimination=0.0,
                 background_frequency=0.0, matting_laplacian=0.0)


def regularisation_problem(rng, seed):
    """A 24 x 32 noise scene, all unknown but three known columns each side, and a random point."""
    H, W = 24, 32
    scene = synth.noise_scene(H, W, seed=seed)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 2.0, 2.0)
    trimap = np.full((H, W), 128, np.uint8)
    trimap[:, :3] = 0
    trimap[:, -3:] = 255
    point = (rng.random((H, W)).astype(np.float32), rng.random((H, W, 3)).astype(np.float32),
             rng.random((H, W, 3)).astype(np.float32))
    return H, W, images, trimap, point


@pytest.mark.parametrize("term", sorted(REGULARIZATION_TERMS))
def test_each_regularisation_row_matches_the_numpy_reference(rng, term):
    # issue 17: the gradient of each term (C++ with the term on, less C++ with every term off: the
    # data term cancels) against reference.regularization / reference.matting_laplacian, at a random
    # point, over the free pixels whose rows touch only free entries (a row into a known pixel reads
    # the solver's own start there, not this point)

    H, W, images, trimap, point = regularisation_problem(rng, seed=4)
    weights = REGULARIZATION_TERMS[term]
    on = solver.make_options(dict(TERMS_OFF, levels=1, **weights))
    off = solver.make_options(dict(TERMS_OFF, levels=1))
    grad_on = _core._testing.matrix_free_check(*images, trimap, 2.0, 2.0, on, *point, direction=point)[1]
    grad_off = _core._testing.matrix_free_check(*images, trimap, 2.0, 2.0, off, *point, direction=point)[1]
    ours = [a - b for a, b in zip(grad_on, grad_off)]
    if term == "matting_laplacian":
        free = trimap == 128
        alpha = np.where(free, point[0], trimap / 255.0).astype(np.float64)
        L = reference.matting_laplacian(images[0], free, on.regularization.laplacian_epsilon)
        expected = [0.3 ** 2 * (L @ alpha.ravel()).reshape(H, W), np.zeros((H, W, 3)), np.zeros((H, W, 3))]
    else:
        _, expected = reference.regularization(*point, images, 2.0, weights)
    inner = np.zeros((H, W), bool)
    inner[1:-1, 4:-4] = True  # free, and so are its four neighbours
    if term == "matting_laplacian":
        inner = trimap == 128
    for plane, (a, b) in enumerate(zip(ours, expected)):
        region = inner if a.ndim == 2 else np.repeat(inner[..., None], 3, axis=2)
        scale = max(np.abs(b[region]).max(), 1e-12)
        np.testing.assert_allclose(a[region], b[region], rtol=1e-3, atol=1e-4 * scale, err_msg=f"plane {plane}")
    # the term reaches the plane it acts on
    acts_on = {"foreground_coherence": 1, "background_coherence": 2, "background_frequency": 2}.get(term, 0)
    assert np.abs(expected[acts_on][inner if acts_on == 0 else np.repeat(inner[..., None], 3, axis=2)]).max() > 0


@pytest.mark.parametrize("term", sorted(REGULARIZATION_TERMS))
def test_each_regularisation_row_s_gauss_newton_product_matches_the_numpy_reference(rng, term):
    # issue 17: J^T J d of each term (C++ normal_times with the term on, less with every term off)
    # against NumPy, over the free pixels whose rows touch only free entries.  The rows are linear
    # in the point except discrimination (J = w (1 - 2 alpha)) and the switch of F coherence's
    # weights with |d alpha| (the direction leaves alpha alone there), so for the others
    # J^T J d = grad(point + d) - grad(point) of reference.regularization exactly; the
    # Laplacian's is w^2 L d.
    H, W, images, trimap, point = regularisation_problem(rng, seed=6)
    weights = REGULARIZATION_TERMS[term]
    free = trimap == 128
    direction = [rng.standard_normal(a.shape).astype(np.float32) for a in point]
    if term == "foreground_coherence":
        direction[0][:] = 0.0
    for plane in direction:  # (a known pixel's entry is no unknown of the solve)
        plane[~free] = 0.0
    on = solver.make_options(dict(TERMS_OFF, levels=1, **weights))
    off = solver.make_options(dict(TERMS_OFF, levels=1))
    product_on = _core._testing.matrix_free_check(*images, trimap, 2.0, 2.0, on, *point, direction=tuple(direction))[2]
    product_off = _core._testing.matrix_free_check(*images, trimap, 2.0, 2.0, off, *point, direction=tuple(direction))[2]
    ours = [a - b for a, b in zip(product_on, product_off)]
    if term == "matting_laplacian":
        L = reference.matting_laplacian(images[0], free, on.regularization.laplacian_epsilon)
        expected = [0.3 ** 2 * (L @ direction[0].astype(np.float64).ravel()).reshape(H, W),
                    np.zeros((H, W, 3)), np.zeros((H, W, 3))]
        inner = free
    elif term == "discrimination":
        w = weights["discrimination"]
        expected = [w ** 2 * (1.0 - 2.0 * point[0].astype(np.float64)) ** 2 * direction[0],
                    np.zeros((H, W, 3)), np.zeros((H, W, 3))]
        inner = free
    else:
        moved = tuple(a.astype(np.float64) + d for a, d in zip(point, direction))
        _, at_moved = reference.regularization(*moved, images, 2.0, weights)
        _, at_point = reference.regularization(*point, images, 2.0, weights)
        expected = [a - b for a, b in zip(at_moved, at_point)]
        inner = np.zeros((H, W), bool)
        inner[1:-1, 4:-4] = True  # free, and so are its four neighbours
    assert max(np.abs(e).max() for e in expected) > 0
    for plane, (a, b) in enumerate(zip(ours, expected)):
        region = inner if a.ndim == 2 else np.repeat(inner[..., None], 3, axis=2)
        scale = max(np.abs(b[region]).max(), 1e-12)
        np.testing.assert_allclose(a[region], b[region], rtol=1e-3, atol=1e-4 * scale, err_msg=f"plane {plane}")


@pytest.mark.parametrize("term", sorted(REGULARIZATION_TERMS))
def test_the_preconditioner_diagonal_holds_each_regularisation_row(rng, term):
    # The regularisation's share of the block preconditioner's diagonal against J^T J e_k from
    # normal_times (itself checked against finite differences): with d the indicator of pixels 3
    # apart, no row couples two of them, so (J^T J d)_k is the diagonal entry at each.

    H, W, images, trimap, point = regularisation_problem(rng, seed=5)
    lattice = np.zeros((H, W), bool)
    lattice[1::3, 1::3] = True
    d = (lattice.astype(np.float32), np.repeat(lattice[..., None], 3, axis=2).astype(np.float32),
         np.repeat(lattice[..., None], 3, axis=2).astype(np.float32))
    on = solver.make_options(dict(TERMS_OFF, levels=1, **REGULARIZATION_TERMS[term]))
    off = solver.make_options(dict(TERMS_OFF, levels=1))
    _, _, jtj_on, diagonal = _core._testing.matrix_free_check(*images, trimap, 2.0, 2.0, on, *point, direction=d)
    _, _, jtj_off, no_diagonal = _core._testing.matrix_free_check(*images, trimap, 2.0, 2.0, off, *point,
                                                                   direction=d)
    assert all(np.abs(z).max() < 1e-6 for z in no_diagonal)
    checked = 0
    for plane, (a, b, c) in enumerate(zip(diagonal, jtj_on, jtj_off)):
        at = (lattice if a.ndim == 2 else np.repeat(lattice[..., None], 3, axis=2)) & (b - c != 0)
        checked += int(at.sum())
        np.testing.assert_allclose(a[at], (b - c)[at], rtol=2e-3, atol=1e-6, err_msg=f"plane {plane}")
    assert checked > 20


def untextured_scene(seed=2, r=4.0):
    """The hair scene over a smooth background with a 12 px unknown band: much of the band is
    texture-less background, where the data barely move alpha and its start decides."""
    scene = synth.make_scene("hair", *SIZE, seed=seed, background="smooth")
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, r, r)
    rng = np.random.default_rng(seed)
    images = [np.clip(i + rng.normal(0, 0.005, i.shape), 0, 1).astype(np.float32) for i in images]
    trimap, band = true_trimap(scene.alpha, grow=12)
    return scene, images, trimap, band


def test_untextured_alpha_is_the_start_where_the_background_has_no_texture():
    from defocusmatte import pipeline

    scene, images, trimap, band = untextured_scene()
    start = dict(pipeline.real_camera_solve_options(), max_iterations=0, levels=1)
    painted = solver.solve(*images, trimap, 4.0, 4.0, dict(start, paint_untextured=True))
    given = solver.solve(*images, trimap, 4.0, 4.0, start, untextured_alpha=np.zeros(SIZE, np.float32))
    clear = band & (scene.alpha < 0.004)
    # measured 0.11 against 0.89 painted
    assert given.alpha[clear].mean() < 0.2 and given.alpha[clear].mean() < 0.5 * painted.alpha[clear].mean()
    assert np.all(given.alpha[trimap == 255] == 1)  # known pixels keep their values
    # a given start wins over painting
    given_over_paint = solver.solve(*images, trimap, 4.0, 4.0, dict(start, paint_untextured=True),
                                    untextured_alpha=np.zeros(SIZE, np.float32))
    np.testing.assert_array_equal(given_over_paint.alpha, given.alpha)
    with pytest.raises(ValueError, match="untextured alpha"):
        solver.solve(*images, trimap, 4.0, 4.0, start, untextured_alpha=np.full(SIZE, 1.5, np.float32))
    with pytest.raises(ValueError, match="untextured alpha"):
        solver.solve(*images, trimap, 4.0, 4.0, start, untextured_alpha=np.zeros((4, 4), np.float32))


def test_a_band_over_texture_less_background_starts_at_half_not_painted_in():
    # The camera preset's start where the background has no texture and no start is given (a user's
    # trimap): 1/2.  Painted in from the known pixels, translucent hair starts (and stays) too opaque:
    # on the tuning split's 52 scenes with the user trimap it was worse on 8 and better on none
    # (docs/tuning_history.md, "Session 22").
    from defocusmatte import pipeline

    scene, images, trimap, band = untextured_scene()
    options = pipeline.real_camera_solve_options()
    half = solver.solve(*images, trimap, 4.0, 4.0, options)
    painted = solver.solve(*images, trimap, 4.0, 4.0, dict(options, paint_untextured=True))
    error = lambda r: np.abs(r.alpha - scene.alpha)[band].mean()  # noqa: E731
    assert error(half) < 0.8 * error(painted), (error(half), error(painted))  # measured 0.22 against 0.35


def test_the_colour_start_lowers_the_error_over_texture_less_background():
    # issue 19 §4: the trimap's colour model's P(foreground) as the start where the background
    # has no texture, against the preset's own start there (1/2)
    from defocusmatte import pipeline
    from defocusmatte import trimap as trimap_module

    scene, images, trimap, band = untextured_scene()
    options = pipeline.real_camera_solve_options()
    prob = trimap_module.colour_foreground_probability(images[0], trimap)
    half = solver.solve(*images, trimap, 4.0, 4.0, options)
    coloured = solver.solve(*images, trimap, 4.0, 4.0, options, untextured_alpha=prob)
    error = lambda r: np.abs(r.alpha - scene.alpha)[band].mean()  # noqa: E731
    assert error(coloured) < 0.75 * error(half), (error(coloured), error(half))  # measured 0.039 against 0.22
