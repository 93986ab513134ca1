"""Tests of defocusmatte.post (the paper's Section 8.3) on hand-built mattes."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from defocusmatte.post import PostOptions, crop_box, post_process, refit_foreground

H, W = 80, 100


def only(step, **extra):
    """Options with every step off except ``step``."""
    flags = dict(clamp_known=False, clip=False, bg_ramp=False, remove_specks=False, fill_holes=False,
                 crop=False)
    flags[step] = True
    flags.update(extra)
    return PostOptions(**flags)


ALL_OFF = PostOptions(clamp_known=False, clip=False, bg_ramp=False, remove_specks=False, fill_holes=False,
                      crop=False)


def square_scene():
    """An opaque 40 x 40 square with a 3-px soft edge, its trimap, and the pieces' positions."""
    alpha = np.zeros((H, W), np.float32)
    alpha[20:60, 30:70] = 1.0
    alpha = ndimage.uniform_filter(alpha, 3).astype(np.float32)
    tri = np.full((H, W), 128, np.uint8)
    tri[28:52, 38:62] = 255  # Omega_F well inside
    outside = ndimage.distance_transform_edt(alpha == 0) > 4
    tri[outside] = 0  # Omega_B well outside
    return alpha, tri


def test_all_steps_off_returns_an_equal_copy():
    alpha, tri = square_scene()
    rng = np.random.default_rng(1)
    alpha = np.clip(alpha + rng.uniform(0, 0.2, alpha.shape), 0, 1).astype(np.float32)
    before = alpha.copy()
    out = post_process(alpha, tri, ALL_OFF)
    np.testing.assert_array_equal(out, alpha)
    assert out is not alpha
    np.testing.assert_array_equal(alpha, before)


def test_defaults_keep_range_and_never_mutate_the_input():
    alpha, tri = square_scene()
    alpha = alpha * 1.3 - 0.1  # out of range on purpose
    before = alpha.copy()
    out = post_process(alpha, tri)
    np.testing.assert_array_equal(alpha, before)
    assert out.dtype == np.float32 and out.shape == alpha.shape
    assert out.min() >= 0.0 and out.max() <= 1.0


def test_clamp_known():
    alpha = np.full((H, W), 0.5, np.float32)
    tri = np.full((H, W), 128, np.uint8)
    tri[:10] = 0
    tri[-10:] = 255
    out = post_process(alpha, tri, only("clamp_known"))
    assert np.all(out[:10] == 0.0) and np.all(out[-10:] == 1.0) and np.all(out[10:-10] == 0.5)
    np.testing.assert_array_equal(post_process(alpha, tri, ALL_OFF), alpha)


def test_values_within_3_px_of_background_are_pulled_to_zero():
    alpha = np.full((H, W), 0.8, np.float32)
    tri = np.full((H, W), 128, np.uint8)
    tri[:, :20] = 0  # Omega_B: columns 0..19
    out = post_process(alpha, tri, only("bg_ramp"))
    row = out[40]
    assert np.all(row[:20] == 0.0)  # on Omega_B
    ramp = row[20:23]  # 1, 2, 3 px from Omega_B
    assert np.all(np.diff(ramp) > 0) and ramp[0] < 0.3 * 0.8 and row[22] <= 0.8
    assert np.all(row[23:] == pytest.approx(0.8))  # from 3 px on: unchanged
    np.testing.assert_allclose(out, out[:1].repeat(H, 0))  # a function of the distance only
    # The ramp width is an option.
    wide = post_process(alpha, tri, only("bg_ramp", bg_ramp_width=6.0))[40]
    assert wide[24] < 0.8 and wide[26] == pytest.approx(0.8)
    np.testing.assert_array_equal(post_process(alpha, tri, ALL_OFF), alpha)


def test_no_background_means_no_ramp():
    alpha = np.full((H, W), 0.7, np.float32)
    tri = np.full((H, W), 128, np.uint8)
    np.testing.assert_array_equal(post_process(alpha, tri, only("bg_ramp")), alpha)


def test_speck_far_from_foreground_is_removed_and_speck_touching_it_is_kept():
    alpha, tri = square_scene()
    alpha[5:9, 5:9] = 0.9  # far from the square
    alpha[4:10, 4:10] = np.maximum(alpha[4:10, 4:10], 0.3)  # with a faint fringe
    alpha[38:42, 70:74] = 0.9  # a bump on the square's right edge: touches it
    tri[4:10, 4:10] = 128
    tri[36:44, 68:76] = 128
    out = post_process(alpha, tri, only("remove_specks"))
    assert np.all(out[4:10, 4:10] == 0.0)  # speck and fringe gone
    np.testing.assert_array_equal(out[38:42, 70:74], alpha[38:42, 70:74])  # kept
    np.testing.assert_array_equal(out[20:60, 30:70], alpha[20:60, 30:70])  # the object untouched
    np.testing.assert_array_equal(post_process(alpha, tri, ALL_OFF), alpha)


def test_speck_size_limit_and_faint_specks():
    alpha, tri = square_scene()
    alpha[2:14, 2:14] = 0.9  # 144 pixels
    alpha[60:64, 2:6] = 0.3  # faint: not "bright"
    tri[:16, :16] = 128
    tri[58:66, :8] = 128
    small_limit = post_process(alpha, tri, only("remove_specks", speck_max_area=100))
    assert np.all(small_limit[2:14, 2:14] == 0.9)
    no_limit = post_process(alpha, tri, only("remove_specks", speck_max_area=None))
    assert np.all(no_limit[2:14, 2:14] == 0.0)
    assert np.all(no_limit[60:64, 2:6] == 0.3)


def test_without_foreground_the_largest_component_is_kept():
    alpha, _ = square_scene()
    alpha[5:9, 5:9] = 0.9
    out = post_process(alpha, None, only("remove_specks"))
    assert np.all(out[5:9, 5:9] == 0.0)
    assert out[40, 50] == 1.0


def test_hole_deep_inside_is_filled_and_hole_near_the_edge_is_kept():
    alpha = np.zeros((H, W), np.float32)
    alpha[10:70, 10:90] = 1.0  # a 60 x 80 object
    alpha[38:42, 48:52] = 0.5  # a shallow hole deep inside (>= 28 px from the alpha < 0.1 curve)
    alpha[12:16, 40:44] = 0.5  # a shallow hole 2 px inside the edge
    tri = np.full((H, W), 128, np.uint8)
    out = post_process(alpha, tri, only("fill_holes"))
    assert np.all(out[38:42, 48:52] == 1.0)
    np.testing.assert_array_equal(out[12:16, 40:44], alpha[12:16, 40:44])
    np.testing.assert_array_equal(out[alpha < 0.1], 0.0)
    # A hole below the isocurve level is part of the boundary: its
    # surroundings within hole_depth are not touched.
    deep = alpha.copy()
    deep[36:44, 46:54] = 0.0
    out = post_process(deep, tri, only("fill_holes"))
    assert np.all(out[36:44, 46:54] == 0.0)
    np.testing.assert_array_equal(post_process(alpha, tri, ALL_OFF), alpha)


def test_fill_depth_is_an_option():
    alpha = np.zeros((H, W), np.float32)
    alpha[10:70, 10:90] = 1.0
    alpha[18:22, 48:52] = 0.5  # 8..11 px inside
    tri = np.full((H, W), 128, np.uint8)
    assert np.all(post_process(alpha, tri, only("fill_holes"))[18:22, 48:52] == 0.5)
    assert np.all(post_process(alpha, tri, only("fill_holes", hole_depth=6.0))[18:22, 48:52] == 1.0)


def test_crop_sets_the_border_strip():
    rng = np.random.default_rng(0)
    alpha = rng.uniform(0.2, 0.8, (H, W)).astype(np.float32)
    tri = np.full((H, W), 128, np.uint8)
    tri[:, :30] = 0
    tri[:, -30:] = 255
    out = post_process(alpha, tri, only("crop"), radius=6.7)
    y0, y1, x0, x1 = crop_box(alpha.shape, 6.7)
    assert (y0, y1, x0, x1) == (7, H - 7, 7, W - 7)
    np.testing.assert_array_equal(out[y0:y1, x0:x1], alpha[y0:y1, x0:x1])
    assert np.all(out[:, :7] == 0.0) and np.all(out[:, -7:] == 1.0)
    # Where the trimap is unknown the strip repeats the nearest inside value.
    np.testing.assert_array_equal(out[:7, 50], np.full(7, alpha[7, 50]))
    np.testing.assert_array_equal(out[-7:, 40], np.full(7, alpha[H - 8, 40]))
    with pytest.raises(ValueError, match="radius"):
        post_process(alpha, tri, only("crop"))
    np.testing.assert_array_equal(post_process(alpha, tri, ALL_OFF, radius=6.7), alpha)


def test_crop_box_of_a_tiny_frame_is_empty():
    y0, y1, x0, x1 = crop_box((10, 12), 6.0)
    assert y1 == y0 and x1 == x0
    assert crop_box((10, 12, 3), 0.0) == (0, 10, 0, 12)


def test_clip_levels_map_black_to_0_white_to_1_and_linearly_between():
    alpha = np.linspace(0.0, 1.0, H * W, dtype=np.float32).reshape(H, W)
    tri = np.full((H, W), 128, np.uint8)
    out = post_process(alpha, tri, only("clip", clip_black=0.2, clip_white=0.8))
    expected = np.clip((alpha.astype(np.float64) - 0.2) / 0.6, 0.0, 1.0)
    np.testing.assert_allclose(out, expected, atol=1e-6)
    assert np.all(out[alpha <= 0.2] == 0.0) and np.all(out[alpha >= 0.8] == 1.0)
    np.testing.assert_array_equal(post_process(alpha, tri, only("clip", clip_black=0.0, clip_white=1.0)), alpha)
    with pytest.raises(ValueError, match="clip_black"):
        post_process(alpha, tri, PostOptions(clip_black=0.5, clip_white=0.5))


def test_clip_removes_a_faint_positive_bias_over_the_background():
    alpha, tri = square_scene()
    tri[:] = 128  # nothing known: only the clip can act
    rng = np.random.default_rng(3)
    # a bias of a few hundredths, below the default black level (0.05)
    biased = np.clip(alpha + np.abs(rng.normal(0.0, 0.02, alpha.shape)), 0, 1).astype(np.float32)
    out = post_process(biased, tri, only("clip"))
    background = alpha == 0
    assert np.mean(out[background]) < 0.2 * np.mean(biased[background])
    assert np.abs(out - alpha).sum() < 0.5 * np.abs(biased - alpha).sum()


def test_bad_post_process_input_raises_value_error():
    alpha, tri = square_scene()
    with pytest.raises(ValueError, match="shape"):
        post_process(alpha, tri[:-1])
    with pytest.raises(ValueError):
        post_process(alpha[..., None], tri)
    bad = alpha.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        post_process(bad, tri)
    with pytest.raises(ValueError):
        post_process(alpha, tri, PostOptions(hole_level=0.0))


def test_default_pipeline_cleans_a_noisy_matte():
    alpha, tri = square_scene()
    rng = np.random.default_rng(2)
    noisy = alpha.copy()
    noisy[tri == 128] += rng.uniform(0.0, 0.15, np.count_nonzero(tri == 128)).astype(np.float32)
    noisy[6:9, 6:9] = 1.0  # a speck
    noisy[35:45, 45:55] = 0.6  # a shallow hole inside Omega_F's region
    tri[6:9, 6:9] = 128
    tri[35:45, 45:55] = 128
    out = post_process(np.clip(noisy, 0, 1), tri)
    assert np.all(out[6:9, 6:9] == 0.0)
    assert np.all(out[35:45, 45:55] == 1.0)
    assert np.abs(out - alpha).sum() < np.abs(np.clip(noisy, 0, 1) - alpha).sum()


def test_pull_ships_the_post_processed_matte_unless_told_not_to():
    # pull's alpha is post_process of its raw solve, snapped to the bounds (snap_to_bounds), with its options
    # and the trimap it solved with; --no-post (post_process=False) ships the raw solve.
    from defocusmatte import pipeline, simulate_sensors, synth

    scene = synth.noise_scene(72, 96, seed=3)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 3.0, 3.0)
    low = ndimage.minimum_filter(scene.alpha, 9)
    high = ndimage.maximum_filter(scene.alpha, 9)
    tri = np.where(high <= 0, 0, np.where(low >= 1, 255, 128)).astype(np.uint8)
    solve = dict(levels=1, max_iterations=3, num_threads=1)
    post_options = PostOptions(clip_black=0.3)
    shipped = pipeline.pull(*images, rf=3.0, rb=3.0, trimap=tri,
                            options=pipeline.PullOptions(solve=solve, post=post_options))
    from defocusmatte.post import snap_to_bounds

    snapped = snap_to_bounds(shipped.raw_alpha, shipped.solve.foreground, shipped.solve.background, images[0],
                             images[1], tri, 3.0, 3.0, post_options.bound_evidence)
    expected = post_process(snapped, tri, post_options, radius=3.0)
    np.testing.assert_array_equal(shipped.alpha, expected)
    assert np.abs(shipped.alpha - shipped.raw_alpha).max() > 0.05
    raw = pipeline.pull(*images, rf=3.0, rb=3.0, trimap=tri,
                        options=pipeline.PullOptions(solve=solve, post_process=False))
    np.testing.assert_array_equal(raw.alpha, raw.raw_alpha)
    np.testing.assert_array_equal(raw.raw_alpha, shipped.raw_alpha)
    # the shipped F is the solver's refitted to the shipped alpha; the raw pull ships the solver's F
    np.testing.assert_array_equal(shipped.foreground, refit_foreground(
        shipped.alpha, shipped.raw_alpha, raw.foreground, raw.background, images[0]))
    # alpha_sigma about the shipped alpha (the snap's mixture); the raw pull ships the solver's own figure
    from defocusmatte.post import bound_gap, shipped_alpha_sigma

    gap = bound_gap(shipped.raw_alpha, shipped.solve.foreground, shipped.solve.background, images[0], images[1],
                    tri, 3.0, 3.0)
    np.testing.assert_array_equal(shipped.alpha_sigma, shipped_alpha_sigma(
        shipped.raw_alpha, shipped.solve.alpha_sigma, shipped.alpha, gap, post_options.bound_evidence))
    assert not np.array_equal(shipped.alpha_sigma, shipped.solve.alpha_sigma)
    np.testing.assert_array_equal(raw.alpha_sigma, raw.solve.alpha_sigma)
    np.testing.assert_array_equal(raw.foreground, raw.solve.foreground)


def test_refit_foreground_composites_back_to_the_pinhole_where_alpha_moved():
    rng = np.random.default_rng(4)
    solved = rng.uniform(0, 1, (H, W)).astype(np.float32)
    f = rng.uniform(0, 1, (H, W, 3)).astype(np.float32)
    b = rng.uniform(0, 1, (H, W, 3)).astype(np.float32)
    pinhole = solved[..., None] * f + (1 - solved[..., None]) * b  # the solver's layers fit the image
    alpha = post_process(solved, None, only("clip", clip_black=0.2, clip_white=0.8))
    refit = refit_foreground(alpha, solved, f, b, pinhole)
    a = alpha[..., None]
    moved = np.abs(alpha - solved) > 1e-4
    kept = (alpha > 0.2) & moved  # (the pull towards the solver's F weighs 1e-4 against alpha^2)
    want = np.clip((pinhole - (1 - a) * b) / np.maximum(a, 1e-6), 0, 1)  # Eq. 5 solved for F
    np.testing.assert_allclose(refit[kept], want[kept], atol=5e-3)
    np.testing.assert_array_equal(refit[~moved], f[~moved])  # untouched where alpha stayed
    inside = kept & np.all((want > 0) & (want < 1), axis=2)
    composite = a * refit + (1 - a) * b
    assert np.abs(composite - pinhole)[inside].max() < 2e-3
    assert np.abs(a * f + (1 - a) * b - pinhole)[inside].max() > 0.05  # the solver's F does not
    # the pinhole's own background blur enters through B (x) disk(r_p)
    from defocusmatte.model import disk_filter
    blurred = disk_filter(b, 1.5)
    pinhole = solved[..., None] * f + (1 - solved[..., None]) * blurred
    refit = refit_foreground(alpha, solved, f, b, pinhole, pinhole_bg_radius=1.5)
    want = (pinhole - (1 - a) * blurred) / np.maximum(a, 1e-6)
    inside = kept & np.all((want > 0) & (want < 1), axis=2)
    assert np.abs(a * refit + (1 - a) * blurred - pinhole)[inside].max() < 2e-3
    with pytest.raises(ValueError, match="one frame size"):
        refit_foreground(alpha, solved, f[:-1], b, pinhole)


def test_pull_starts_untextured_alpha_from_its_automatic_trimap_only(monkeypatch):
    # PullOptions.untextured_start: the geodesic P(foreground) of the automatic trimap (by default)
    # or its colour model's is the solver's start over texture-less background
    # (solver.solve(untextured_alpha=)); with a user trimap pull stays the twin of
    # defocusmatte-cli solve, and "paint" lets the solver paint as before
    from defocusmatte import geodesic, pipeline, simulate_sensors, solver, synth

    scene = synth.noise_scene(72, 96, seed=3)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 3.0, 3.0)
    starts = []
    real_solve = solver.solve

    def recording_solve(*args, untextured_alpha=None, **kwargs):
        starts.append(untextured_alpha)
        return real_solve(*args, untextured_alpha=untextured_alpha, **kwargs)

    monkeypatch.setattr(solver, "solve", recording_solve)
    solve = dict(levels=1, max_iterations=1, num_threads=1)
    auto = pipeline.pull(*images, rf=3.0, rb=3.0, options=pipeline.PullOptions(solve=solve))
    expected = geodesic.geodesic_foreground_probability(images[0], auto.trimap)
    assert expected is not None
    np.testing.assert_array_equal(starts[-1], expected)
    pipeline.pull(*images, rf=3.0, rb=3.0, options=pipeline.PullOptions(solve=solve, untextured_start="colour"))
    np.testing.assert_array_equal(starts[-1], pipeline.trimap_module.colour_foreground_probability(images[0],
                                                                                                   auto.trimap))
    pipeline.pull(*images, rf=3.0, rb=3.0, options=pipeline.PullOptions(solve=solve, untextured_start="paint"))
    assert starts[-1] is None
    pipeline.pull(*images, rf=3.0, rb=3.0, trimap=auto.trimap, options=pipeline.PullOptions(solve=solve))
    assert starts[-1] is None
    for given in (None, auto.trimap):
        with pytest.raises(ValueError, match="untextured_start"):
            pipeline.pull(*images, rf=3.0, rb=3.0, trimap=given,
                          options=pipeline.PullOptions(solve=solve, untextured_start="flat"))


def _noisy_disc_scene(noise=0.01, seed=0):
    """A soft disc of textured foreground over a textured background, the filter model's three images with
    Gaussian noise, and a trimap whose unknown ring holds clear, mixed and opaque pixels."""
    from defocusmatte import simulate_sensors, synth

    H, W = 48, 64
    yy, xx = np.mgrid[:H, :W]
    d = np.hypot(yy - 24, xx - 32)
    alpha = np.clip((16.0 - d) / 3.0, 0, 1).astype(np.float32)  # a 3 px soft edge
    fg = (0.3 + 0.5 * synth.background_texture(H, W, seed=5, kind="texture")).astype(np.float32)
    bg = synth.background_texture(H, W, seed=3, kind="texture").astype(np.float32)
    images = simulate_sensors(alpha, fg, bg, 2.0, 2.0)
    rng = np.random.default_rng(seed)
    images = [np.clip(i + rng.normal(0, noise, i.shape), 0, 1).astype(np.float32) for i in images]
    trimap = np.full((H, W), 128, np.uint8)
    trimap[d > 22] = 0
    trimap[d < 8] = 255
    return alpha, fg, bg, images, trimap


@pytest.mark.parametrize("blind", [False, True])
def test_snap_to_bounds_matches_a_numpy_computation_of_its_rule(blind):
    # blind: the foreground-focused sensor did not see the left third (focused_weights 0 there, as
    # `pull` passes for the border a registration warp moved in): its row drops out of C(a) there
    from defocusmatte import reference
    from defocusmatte.post import snap_to_bounds

    alpha_gt, fg, bg, images, trimap = _noisy_disc_scene()
    rng = np.random.default_rng(3)
    unknown = trimap == 128
    # a solve's point: the truth disturbed (alpha off its bounds by up to 0.08, F and B by noise)
    alpha = np.clip(alpha_gt + np.where(unknown, rng.uniform(-0.08, 0.08, alpha_gt.shape), 0), 0, 1).astype(np.float32)
    F = np.clip(fg + rng.normal(0, 0.01, fg.shape), 0, 1).astype(np.float32)
    B = np.clip(bg + rng.normal(0, 0.01, bg.shape), 0, 1).astype(np.float32)
    seen = np.ones(alpha.shape, np.float32)
    if blind:
        seen[:, : alpha.shape[1] // 3] = 0.0
        images = [images[0], np.where(seen[..., None] > 0, images[1], 0.5).astype(np.float32), images[2]]
    ours = snap_to_bounds(alpha, F, B, images[0], images[1], trimap, 2.0, 2.0, 32.0,
                          focused_weights=seen if blind else None)

    a, F64, B64 = alpha.astype(np.float64), F.astype(np.float64), B.astype(np.float64)
    model = reference.composite(a, F64, B64, reference.three_sensor_rig(2.0, 2.0))
    spreads = [1.4826 * np.median(np.abs(images[k] - model[k])[unknown & (seen > 0 if k else True)])
               for k in (0, 1)]
    blurred = reference.convolve(B64, 2.0)

    def cost(level):
        t = np.broadcast_to(level, a.shape)[..., None]
        return (((images[0] - t * F64 - (1 - t) * B64) ** 2).sum(axis=2) / spreads[0] ** 2
                + seen * ((images[1] - t * F64 - (1 - t) * blurred) ** 2).sum(axis=2) / spreads[1] ** 2)

    expected = a.copy()
    expected[unknown & (a < 0.5) & (cost(0.0) - cost(a) < 32.0)] = 0.0
    expected[unknown & (a >= 0.5) & (cost(1.0) - cost(a) < 32.0)] = 1.0
    changed = expected != a
    assert changed.sum() > 50 and (~changed & unknown).sum() > 50  # the rule both snaps and keeps here
    np.testing.assert_array_equal(ours, expected.astype(np.float32))
    assert np.array_equal(ours[~unknown], alpha[~unknown])  # known pixels never change
    np.testing.assert_array_equal(snap_to_bounds(alpha, F, B, images[0], images[1], trimap, 2.0, 2.0, 0.0), alpha)


def test_snapping_to_the_bounds_removes_the_solve_s_noise_bias_over_pure_pixels():
    # issue 19 §4: with 2 % noise the raw solve leaves alpha a little off 0 over clear pixels and off 1
    # over opaque ones (a free F or B fits the noise); the snap removes most of that and leaves the
    # mixed ring no worse
    from defocusmatte import pipeline, solver
    from defocusmatte.post import snap_to_bounds

    alpha_gt, fg, bg, images, trimap = _noisy_disc_scene(noise=0.02)
    result = solver.solve(*images, trimap, 2.0, 2.0, pipeline.real_camera_solve_options())
    snapped = snap_to_bounds(result.alpha, result.foreground, result.background, images[0], images[1], trimap,
                             2.0, 2.0, PostOptions().bound_evidence)
    unknown = trimap == 128
    pure = unknown & ((alpha_gt == 0) | (alpha_gt == 1))
    mixed = unknown & (alpha_gt > 0) & (alpha_gt < 1)
    before, after = (np.abs(a - alpha_gt) for a in (result.alpha, snapped))
    assert after[pure].mean() < 0.6 * before[pure].mean()  # measured 0.043 against 0.095
    assert after[mixed].mean() <= before[mixed].mean() * 1.1  # measured 0.096 against 0.093


def test_shipped_alpha_sigma_matches_a_numpy_computation_of_the_snap_mixture():
    # sigma' = sqrt(p (b - a')^2 + (1 - p) (s^2 + (a - a')^2)), b the bound on a's side and p the weight
    # 1 / (1 + exp((gap - evidence) / 2)) of the point mass there, at most 0.5 (the solve's cap); no mass
    # (p = 0) with the snap off
    from defocusmatte.post import shipped_alpha_sigma

    rng = np.random.default_rng(4)
    shape = (30, 40)
    a = rng.uniform(0, 1, shape).astype(np.float32)
    s = rng.uniform(0, 0.3, shape).astype(np.float32)
    shipped = np.where(rng.uniform(size=shape) < 0.5, np.round(a), np.clip(a + rng.normal(0, 0.05, shape), 0, 1))
    gap = rng.uniform(-5, 80, shape)
    gap[:3] = np.inf  # off the unknown region
    s[:3], shipped[:3] = 0.0, a[:3]
    for evidence in (32.0, 8.0, 0.0):
        ours = shipped_alpha_sigma(a, s, shipped, gap, evidence)
        expected = np.empty(shape)
        for (y, x), alpha in np.ndenumerate(a.astype(np.float64)):
            bound = 1.0 if alpha >= 0.5 else 0.0
            p = 0.0 if evidence <= 0 or gap[y, x] == np.inf else 1.0 / (1.0 + np.exp((gap[y, x] - evidence) / 2))
            expected[y, x] = min(0.5, np.sqrt(p * (bound - shipped[y, x]) ** 2
                                              + (1 - p) * (float(s[y, x]) ** 2 + (alpha - shipped[y, x]) ** 2)))
        np.testing.assert_allclose(ours, expected, rtol=1e-5, atol=1e-7)
        assert np.all(ours[:3] == 0)  # known pixels, alpha unmoved: no spread
    with pytest.raises(ValueError, match="one frame size"):
        shipped_alpha_sigma(a, s[:, 1:], shipped, gap, 32.0)


def test_shipped_alpha_sigma_ranks_the_shipped_error_where_the_solve_s_figure_does_not():
    # issue 18: after the post step has snapped most pure pixels to their bound, the solve's own figure
    # (its spread about the raw alpha) no longer says where the shipped alpha is wrong; the snap's mixture does
    from scipy import stats

    from defocusmatte import pipeline, solver
    from defocusmatte.post import bound_gap, shipped_alpha_sigma, snapped

    alpha_gt, fg, bg, images, trimap = _noisy_disc_scene(noise=0.02)
    result = solver.solve(*images, trimap, 2.0, 2.0, pipeline.real_camera_solve_options())
    evidence = PostOptions().bound_evidence
    gap = bound_gap(result.alpha, result.foreground, result.background, images[0], images[1], trimap, 2.0, 2.0)
    shipped = post_process(snapped(result.alpha, gap, evidence), trimap, PostOptions(), radius=2.0)
    unknown = trimap == 128
    error = np.abs(shipped - alpha_gt)[unknown]
    ours = shipped_alpha_sigma(result.alpha, result.alpha_sigma, shipped, gap, evidence)
    rho_ours = stats.spearmanr(ours[unknown], error).statistic
    rho_solve = stats.spearmanr(result.alpha_sigma[unknown], error).statistic
    # measured 0.757 against 0.278
    assert rho_ours > 0.6 and rho_ours > rho_solve + 0.25, (rho_ours, rho_solve)
