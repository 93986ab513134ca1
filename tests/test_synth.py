"""defocusmatte.synth: scenes, the thin-lens renderer, degradations, the writer, clips and the CLI."""
import json
import math
import os
import sys

import cv2
import numpy as np
import pytest

from defocusmatte import reference, synth
from defocusmatte.synth import scenes as scenes_module
from defocusmatte.synth import writer as writer_module

SMALL = (48, 64)  # height, width


def scene_of_planes(alpha, foreground, background, name="planes"):
    return synth.Scene(name, np.asarray(alpha, np.float32), np.asarray(foreground, np.float32),
                       np.asarray(background, np.float32))


def point_scene(size, plane, value=1.0):
    """A single bright pixel in the middle of one plane; the other plane is black/empty."""
    alpha = np.zeros((size, size), np.float32)
    foreground = np.zeros((size, size, 3), np.float32)
    background = np.zeros((size, size, 3), np.float32)
    centre = size // 2
    if plane == "foreground":
        alpha[centre, centre] = 1.0
        foreground[centre, centre] = value
    else:
        background[centre, centre] = value
    return scene_of_planes(alpha, foreground, background, "point"), centre


def moments(image):
    """Total, centroid (y, x) and 2-D second central moment of one channel."""
    weight = np.asarray(image, np.float64)
    rows, cols = np.mgrid[0:weight.shape[0], 0:weight.shape[1]]
    total = weight.sum()
    cy = (weight * rows).sum() / total
    cx = (weight * cols).sum() / total
    second = (weight * ((rows - cy) ** 2 + (cols - cx) ** 2)).sum() / total
    return total, cy, cx, second


def high_frequency_std(image):
    return float(np.std(image - cv2.GaussianBlur(image, (0, 0), 1.0)))


# ---------------------------------------------------------------- scenes


@pytest.mark.parametrize("name", synth.SCENE_NAMES)
def test_scenes_are_deterministic_given_seed(name):
    first = synth.make_scene(name, *SMALL, seed=3)
    again = synth.make_scene(name, *SMALL, seed=3)
    other = synth.make_scene(name, *SMALL, seed=4)
    for plane in ("alpha", "foreground", "background"):
        np.testing.assert_array_equal(getattr(first, plane), getattr(again, plane))
    assert not np.array_equal(first.alpha, other.alpha)
    assert first.seed == 3 and first.name == name


@pytest.mark.parametrize("name,background", [("hair", "texture"), ("hair", "smooth"), ("noise", "texture"),
                                             ("noise", "smooth"), ("square", "texture")])
def test_scene_shapes_dtypes_and_range(name, background):
    scene = synth.make_scene(name, 37, 53, seed=1, background=background)
    assert scene.shape == (37, 53)
    assert scene.alpha.shape == (37, 53)
    assert scene.foreground.shape == scene.background.shape == (37, 53, 3)
    for plane in (scene.alpha, scene.foreground, scene.background):
        assert plane.dtype == np.float32
        assert plane.min() >= 0.0 and plane.max() <= 1.0


def test_default_size_is_320_by_240():
    assert synth.hair_scene().alpha.shape == (240, 320)
    assert synth.square_scene().foreground.shape == (240, 320, 3)


def test_hair_alpha_is_fractional_with_an_opaque_head():
    alpha = synth.hair_scene(120, 160, seed=0).alpha
    fractional = (alpha > 0.02) & (alpha < 0.98)
    assert fractional.mean() > 0.08  # many strand pixels
    assert ((alpha > 0.02) & (alpha < 0.5)).mean() > 0.02  # thin strands: partial coverage only
    assert (alpha >= 0.999).mean() > 0.1  # the head
    assert (alpha <= 0.001).mean() > 0.2  # gaps between strands
    shapes, _ = synth.foreground_layer("hair", 120, 160, seed=0)
    widths = [shape.size[0] for shape in shapes if shape.kind == "polyline"]
    assert len(widths) > 50 and 0.5 <= min(widths) and max(widths) <= 2.0
    strand = [shape for shape in shapes if shape.kind == "polyline" and shape.size[0] > 1.4][0]
    straight = type(strand)("polyline", np.array([[5.0, 20.3], [55.0, 23.3]]), strand.size)
    cross_section = synth.rasterise_coverage([straight], 40, 60)[:, 30].sum() * math.cos(math.atan(3 / 50))
    assert cross_section == pytest.approx(strand.size[0], abs=0.15)  # drawn as wide as asked (measured 0.054)


@pytest.mark.parametrize("make", [synth.hair_scene, synth.noise_scene])
def test_textured_background_has_strong_high_frequencies_and_smooth_has_none(make):
    textured = make(96, 128, seed=2, background="texture").background
    smooth = make(96, 128, seed=2, background="smooth").background
    assert high_frequency_std(textured) > 0.03
    assert high_frequency_std(smooth) < 0.003  # measured at most 0.00087
    assert textured.std() > 0.05 and smooth.std() > 0.02  # neither is flat


def test_noise_scene_foreground_and_background_share_colour_distribution():
    scene = synth.noise_scene(120, 160, seed=5)
    fg = scene.foreground.reshape(-1, 3)
    bg = scene.background.reshape(-1, 3)
    np.testing.assert_allclose(fg.mean(axis=0), bg.mean(axis=0), atol=0.0015)  # measured 0.00052
    np.testing.assert_allclose(fg.std(axis=0), bg.std(axis=0), rtol=0.1)  # measured 3.4 %
    alpha = scene.alpha
    fractional = (alpha > 0.02) & (alpha < 0.98)
    assert 0 < fractional.mean() < 0.05  # binary shape with anti-aliased edges
    assert 0.1 < (alpha >= 0.98).mean() < 0.6


def test_square_scene_is_textureless_with_exact_coverage():
    scene = synth.square_scene(60, 80, seed=7)
    side = 0.45 * 60
    assert abs(float(scene.alpha.sum(dtype=np.float64)) - side * side) < 1e-3
    assert ((scene.alpha > 0.0) & (scene.alpha < 1.0)).any()
    assert np.ptp(scene.foreground.reshape(-1, 3), axis=0).max() == 0.0
    assert np.ptp(scene.background.reshape(-1, 3), axis=0).max() == 0.0
    yellow, green = scene.foreground[0, 0], scene.background[0, 0]
    assert yellow[0] > yellow[2] and yellow[1] > yellow[2]
    assert green[1] > green[0] and green[1] > green[2]


def test_photo_scene_uses_the_photo_and_resizes_the_background(rng):
    alpha = rng.random((30, 40)).astype(np.float32)
    photo = rng.random((30, 40, 3)).astype(np.float32)
    background = rng.random((60, 80, 3)).astype(np.float32)
    scene = synth.photo_scene(alpha, photo, background, foreground="photo")
    np.testing.assert_array_equal(scene.alpha, alpha)
    np.testing.assert_array_equal(scene.foreground, photo)
    assert scene.background.shape == (30, 40, 3)
    # measured 3e-8: float32 rounding (an area average keeps the mean)
    np.testing.assert_allclose(scene.background.mean(), background.mean(), atol=1e-6)
    grey = synth.photo_scene(alpha[..., None], photo, rng.random((30, 40)), foreground="auto")
    assert grey.background.shape == (30, 40, 3)


def test_photo_scene_rejects_bad_input(rng):
    alpha = rng.random((30, 40)).astype(np.float32)
    photo = rng.random((30, 40, 3)).astype(np.float32)
    with pytest.raises(ValueError):
        synth.photo_scene(alpha[:20], photo, photo)
    with pytest.raises(ValueError):
        synth.photo_scene(alpha * 3.0, photo, photo)
    with pytest.raises(TypeError):
        synth.photo_scene(alpha, (photo * 255).astype(np.uint8), photo)
    with pytest.raises(ValueError):
        synth.photo_scene(alpha, photo, photo, foreground="magic")


def test_photo_scene_ml_needs_pymatting(rng, monkeypatch):
    monkeypatch.setitem(sys.modules, "pymatting", None)  # import fails whether installed or not
    alpha = rng.random((8, 8)).astype(np.float32)
    photo = rng.random((8, 8, 3)).astype(np.float32)
    with pytest.raises(ImportError):
        synth.photo_scene(alpha, photo, photo, foreground="ml")
    np.testing.assert_array_equal(synth.photo_scene(alpha, photo, photo).foreground, photo)


def test_moved_shapes_are_redrawn_where_warping_would_put_them():
    shapes, colour = synth.foreground_layer("hair", 120, 160, seed=1)
    alpha = synth.rasterise_coverage(shapes, 120, 160)
    np.testing.assert_array_equal(alpha, synth.hair_scene(120, 160, seed=1).alpha)
    assert colour.shape == (120, 160, 3)
    head = shapes[:1]  # an ellipse taller than wide: its rotation has a visible sign
    head_alpha = synth.rasterise_coverage(head, 120, 160)
    for angle in (25.0, -25.0):
        matrix = cv2.getRotationMatrix2D((80.0, 60.0), angle, 1.0)
        matrix[:, 2] += (3.3, -2.1)
        warped = cv2.warpAffine(head_alpha, matrix, (160, 120), flags=cv2.INTER_LINEAR)
        redrawn = synth.rasterise_coverage(head, 120, 160, matrix)
        assert np.abs(redrawn - warped)[:100].mean() < 0.005  # measured at most 0.0014
        wrong_way = cv2.getRotationMatrix2D((80.0, 60.0), -angle, 1.0)
        wrong_way[:, 2] += (3.3, -2.1)
        assert np.abs(redrawn - cv2.warpAffine(head_alpha, wrong_way, (160, 120)))[:100].mean() > 0.02
        # thin strands stay sharp when redrawn; a bilinear warp would soften them
        moved = synth.rasterise_coverage(shapes, 120, 160, matrix)
        assert np.abs(moved - cv2.warpAffine(alpha, matrix, (160, 120)))[:100].mean() < 0.05  # measured 0.029
        assert (moved >= 0.999).mean() > 0.9 * (alpha >= 0.999).mean()


def test_scene_validates_its_planes():
    with pytest.raises(ValueError):
        scene_of_planes(np.zeros((4, 5)), np.zeros((4, 5, 3)), np.zeros((4, 6, 3)))
    with pytest.raises(ValueError):
        scene_of_planes(np.full((4, 5), np.nan), np.zeros((4, 5, 3)), np.zeros((4, 5, 3)))


# ---------------------------------------------------------------- ideal images


def test_ideal_sensors_follow_the_reference_filter_model():
    scene = synth.hair_scene(40, 56, seed=1)
    images = synth.ideal_sensors(scene, 3.5, 2.5)
    expected = reference.composite(scene.alpha, scene.foreground, scene.background,
                                   reference.three_sensor_rig(3.5, 2.5))
    assert len(images) == 3
    for image, want in zip(images, expected):
        assert image.dtype == np.float32 and image.shape == (40, 56, 3)
        np.testing.assert_allclose(image, want, atol=1e-5)
    # the pinhole image is Eq. 1 exactly
    a = scene.alpha[..., None]
    np.testing.assert_allclose(images[0], a * scene.foreground + (1 - a) * scene.background, atol=1e-6)


def test_filter_model_falls_back_to_reference_without_the_core(monkeypatch):
    monkeypatch.setitem(sys.modules, "defocusmatte.model", None)  # makes the import raise ImportError
    scene = synth.noise_scene(24, 32, seed=0)
    images = scenes_module._filter_model(scene.alpha, scene.foreground, scene.background, 2.0, 3.0)
    expected = reference.composite(scene.alpha, scene.foreground, scene.background,
                                   reference.three_sensor_rig(2.0, 3.0))
    for image, want in zip(images, expected):
        np.testing.assert_allclose(image, want, atol=1e-6)


def test_ideal_sensors_reject_bad_radii():
    scene = synth.square_scene(16, 16)
    for rf, rb in ((-1.0, 2.0), (2.0, float("nan")), ("3", 2.0)):
        with pytest.raises(ValueError):
            synth.ideal_sensors(scene, rf, rb)


# ---------------------------------------------------------------- camera


def test_camera_radii_are_eq2():
    camera = synth.Camera()
    rf, rb = camera.radii()
    assert rf == pytest.approx(reference.psf_radius(50, 1.6, 19.8, 3.0, 2.0))
    assert rb == pytest.approx(reference.psf_radius(50, 1.6, 19.8, 2.0, 3.0))
    assert 6.6 < rb < rf < 6.8  # NOTES §1: r ≈ 6.7 px for 2 m / 3 m
    far = synth.Camera(bg_depth_m=6.0)
    assert 13.2 < far.radii()[1] < far.radii()[0] < 13.55  # NOTES §1: background at 6 m -> ≈ 13.4 px
    # the f/12 pinhole still blurs the far plane: ≈ 1.8 px in the 13 px case
    assert far.pinhole_background_radius() == pytest.approx(1.78, abs=0.05)  # measured 1.768


def test_signed_radius_has_opposite_signs_in_front_of_and_behind_focus():
    camera = synth.Camera()
    near = camera.signed_radius(1.6, 2.5, 2.0)
    far = camera.signed_radius(1.6, 2.5, 3.0)
    assert near < 0 < far
    assert abs(near) == pytest.approx(reference.psf_radius(50, 1.6, 19.8, 2.5, 2.0))
    assert camera.signed_radius(1.6, 2.0, 2.0) == 0.0


@pytest.mark.parametrize("rf", [1.0, 6.7, 13.4, 19.0])
def test_camera_for_radius_solves_for_the_background_depth(rf):
    camera = synth.camera_for_radius(rf)
    assert camera.radii()[0] == pytest.approx(rf, rel=1e-9)
    assert (camera.focal_mm, camera.pixel_um, camera.fg_depth_m, camera.lens_fnumber) == (50, 19.8, 2, 1.6)
    assert camera.bg_depth_m > camera.fg_depth_m
    rb = camera.radii()[1]
    assert rb < rf
    assert synth.camera_for_radius(rf, rb=rb).bg_depth_m == pytest.approx(camera.bg_depth_m)


def test_camera_for_radius_rejects_unreachable_radii():
    with pytest.raises(ValueError, match="out of reach"):
        synth.camera_for_radius(25.0)
    with pytest.raises(ValueError):
        synth.camera_for_radius(0.0)
    with pytest.raises(ValueError, match="filter renderer"):
        synth.camera_for_radius(7.0, rb=3.0)


def test_camera_validates_and_round_trips_through_a_dict():
    with pytest.raises(ValueError):
        synth.Camera(bg_depth_m=1.5)
    with pytest.raises(ValueError):
        synth.Camera(lens_fnumber=-1)
    camera = synth.camera_for_radius(9.0)
    info = dict(camera.to_dict(), unknown_key=1)
    assert synth.Camera.from_dict(info) == camera
    del info["pinhole_fnumber"]
    assert synth.Camera.from_dict(info).pinhole_fnumber == 12.0


# ---------------------------------------------------------------- thin-lens renderer


def test_aperture_samples_are_stratified_on_the_unit_disk():
    points = synth.aperture_samples(64, sets=3, seed=1)
    assert points.shape == (3, 64, 2)
    radius2 = (points ** 2).sum(axis=-1)
    assert radius2.max() <= 1.0 + 1e-12
    for one_set in points:
        assert np.abs(one_set.mean(axis=0)).max() < 0.03  # measured at most 0.009
        assert (one_set ** 2).sum(axis=-1).mean() == pytest.approx(0.5, abs=0.005)  # E|u|² of a disk (measured 0.0017)
        quadrants = np.histogram2d(one_set[:, 0], one_set[:, 1], bins=[[-1, 0, 1], [-1, 0, 1]])[0]
        assert quadrants.min() >= 12
    assert not np.array_equal(points[0], points[1])


def test_thin_lens_reproduces_constant_planes_exactly(rng):
    camera = synth.Camera(bg_depth_m=6.0)
    colour = np.array([0.3, 0.61, 0.07], np.float32)
    shape = (20, 24)
    constant = np.broadcast_to(colour, shape + (3,))
    textured = rng.random(shape + (3,)).astype(np.float32)
    empty_over_constant = scene_of_planes(np.zeros(shape), textured, constant)
    opaque_constant = scene_of_planes(np.ones(shape), constant, textured)
    for scene in (empty_over_constant, opaque_constant):
        for image in synth.render_thin_lens(scene, camera, samples=16):
            assert image.dtype == np.float32 and image.shape == shape + (3,)
            assert np.array_equal(image, constant)


def test_thin_lens_is_close_to_the_filter_model_but_not_identical():
    camera = synth.Camera()  # r ≈ 6.7 px
    rf, rb = camera.radii()
    scene = synth.hair_scene(96, 128, seed=1)
    traced = synth.render_thin_lens(scene, camera)
    model = synth.ideal_sensors(scene, rf, rb)
    # the focused sensors: the filter model is exact up to quadrature of the disk
    for image, want in zip(traced[1:], model[1:]):
        difference = float(np.abs(image.astype(np.float64) - want).mean())
        assert 1e-5 < difference < 0.01  # measured at most 0.0028
    # the pinhole blurs the background by ≈ 0.9 px: the model with that blur fits it ...
    r_pinhole = camera.pinhole_background_radius()
    blurred = reference.composite(scene.alpha, scene.foreground, scene.background, [(0.0, r_pinhole, 1.0)])[0]
    near = float(np.abs(traced[0] - blurred).mean())
    assert 1e-5 < near < 0.01  # measured 0.0025
    # ... and on a textured background it is visibly not Eq. 1 (the pinhole is not a delta)
    assert float(np.abs(traced[0] - model[0]).mean()) > 3 * near
    # on a smooth background all three sensors agree with the three-sensor model
    smooth = synth.hair_scene(96, 128, seed=1, background="smooth")
    for image, want in zip(synth.render_thin_lens(smooth, camera), synth.ideal_sensors(smooth, rf, rb)):
        assert 1e-6 < float(np.abs(image - want).mean()) < 0.003  # measured at most 0.00098


def test_thin_lens_render_is_deterministic_given_seed():
    scene = synth.noise_scene(32, 40, seed=2)
    camera = synth.Camera()
    first = synth.render_thin_lens(scene, camera, samples=16, seed=5)
    again = synth.render_thin_lens(scene, camera, samples=16, seed=5)
    other = synth.render_thin_lens(scene, camera, samples=16, seed=6)
    for a, b, c in zip(first, again, other):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(first[2], other[2])


# Per axis, on top of the disk's r²/4: the scene pixel (box, 1/12), the bilinear lookup on
# the 2× grid (tent, 1/24) and the 2×2 sub-pixel positions (1/16).
PIXEL_VARIANCE_2D = 2 * (1 / 12 + 1 / 24 + 1 / 16)


@pytest.mark.parametrize("bg_depth_m", [3.0, 6.0])
def test_background_point_renders_as_a_disk_of_eq2_radius(bg_depth_m):
    camera = synth.Camera(bg_depth_m=bg_depth_m)
    scene, centre = point_scene(61, "background")
    samples = synth.samples_for_radius(max(camera.radii()))
    assert samples == (64 if bg_depth_m == 3.0 else 215)
    pinhole, focused_fg, focused_bg = synth.render_thin_lens(scene, camera, samples=samples)
    for image, radius in ((focused_fg, camera.radii()[1]), (pinhole, camera.pinhole_background_radius())):
        total, cy, cx, second = moments(image[..., 0])
        assert total == pytest.approx(1.0, abs=1e-5)  # energy is conserved
        assert abs(cy - centre) < 0.1 and abs(cx - centre) < 0.1  # measured at most 0.032
        measured_radius = math.sqrt(2 * (second - PIXEL_VARIANCE_2D))
        assert measured_radius == pytest.approx(radius, rel=0.05)  # measured at most 1.6 %
        rows, cols = np.nonzero(image[..., 0] > 1e-7)
        assert np.hypot(rows - centre, cols - centre).max() <= radius + 1.5  # measured at most radius + 1.06
    big_radius = camera.radii()[1]
    lit = focused_fg[..., 0] > 0.1 / (math.pi * big_radius ** 2)
    # a filled disk, not a ring of dots (measured at most 8.2 %)
    assert lit.sum() == pytest.approx(math.pi * big_radius ** 2, rel=0.2)
    assert pinhole[centre, centre, 0] < 0.9  # not a delta
    # in the background-focused sensor the background point stays a point
    expected = np.zeros_like(focused_bg)
    expected[centre, centre] = 1.0
    assert np.array_equal(focused_bg, expected)


def test_foreground_point_blurs_by_rf_in_the_background_focused_sensor():
    camera = synth.Camera(bg_depth_m=6.0)
    scene, centre = point_scene(61, "foreground")
    _, focused_fg, focused_bg = synth.render_thin_lens(scene, camera)
    total, _, _, second = moments(focused_bg[..., 0])
    assert total == pytest.approx(1.0, abs=1e-5)
    # measured 0.08 %
    assert math.sqrt(2 * (second - PIXEL_VARIANCE_2D)) == pytest.approx(camera.radii()[0], rel=0.0025)
    assert focused_fg[centre, centre, 0] == pytest.approx(1.0)


def test_planes_in_front_of_and_behind_focus_shift_opposite_ways():
    camera = synth.Camera()
    focus = 2.45  # between the planes: both defocused
    aperture = np.array([[1.0, 0.0]])  # one ray, through the aperture's right edge
    k_fg, k_bg = camera.plane_offsets(1.6, focus)
    assert k_fg < 0 < k_bg
    shifts = []
    for plane, k in (("foreground", k_fg), ("background", k_bg)):
        scene, centre = point_scene(41, plane)
        image = synth.render_sensor(scene, camera, 1.6, focus, supersample=1, aperture=aperture)
        total, cy, cx, _ = moments(image[..., 0])
        assert total == pytest.approx(1.0, abs=1e-5)
        assert cy == pytest.approx(centre, abs=1e-6)  # measured 0.0
        # pixel x sees the plane at x + k u (measured at most 6.4e-7 px)
        assert cx - centre == pytest.approx(-k, abs=2e-6)
        shifts.append(cx - centre)
    assert shifts[0] > 0 > shifts[1]


def test_render_rejects_bad_sampling():
    scene = synth.square_scene(8, 8)
    with pytest.raises(ValueError):
        synth.render_thin_lens(scene, synth.Camera(), samples=0)
    with pytest.raises(ValueError):
        synth.render_thin_lens(scene, synth.Camera(), supersample=2.5)
    with pytest.raises(ValueError):
        synth.render_sensor(scene, synth.Camera(), 1.6, 2.0, aperture=np.zeros((3, 3)))


# ---------------------------------------------------------------- degradations


def flat_sensors(value, shape=(64, 64)):
    return tuple(np.full(shape + (3,), value, np.float32) for _ in range(3))


def test_default_degradation_changes_nothing(rng):
    sensors = tuple(rng.random((10, 12, 3)).astype(np.float32) for _ in range(3))
    for before, after in zip(sensors, synth.degrade(sensors)):
        assert after.dtype == np.float32
        np.testing.assert_array_equal(before, after)


def test_noise_is_shot_plus_read_and_the_pinhole_is_noisier():
    options = synth.DegradeOptions(shot_noise=0.02, read_noise=0.01, pinhole_noise_factor=3.0)
    noisy = synth.degrade(flat_sensors(0.5), options, seed=1)
    expected = math.sqrt(0.02 ** 2 * 0.5 + 0.01 ** 2)
    for index, image in enumerate(noisy):
        factor = 3.0 if index == 0 else 1.0
        assert image.std() == pytest.approx(factor * expected, rel=0.025)  # measured at most 0.79 %
        assert image.mean() == pytest.approx(0.5, abs=0.0015)  # measured at most 0.00046
    # shot noise grows with the signal
    dim = synth.degrade(flat_sensors(0.05), synth.DegradeOptions(shot_noise=0.02), seed=1)[1]
    bright = synth.degrade(flat_sensors(0.8), synth.DegradeOptions(shot_noise=0.02), seed=1)[1]
    assert bright.std() / dim.std() == pytest.approx(4.0, rel=0.004)  # measured 0.13 %
    # deterministic given the seed
    for a, b in zip(noisy, synth.degrade(flat_sensors(0.5), options, seed=1)):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(noisy[1], synth.degrade(flat_sensors(0.5), options, seed=2)[1])


def test_clipping_keeps_images_in_range():
    options = synth.DegradeOptions(read_noise=0.2)
    clipped = synth.degrade(flat_sensors(0.05), options, seed=0)
    assert all(image.min() >= 0.0 and image.max() <= 1.0 for image in clipped)
    unclipped = synth.degrade(flat_sensors(0.05), synth.DegradeOptions(read_noise=0.2, clip=False), seed=0)
    assert unclipped[1].min() < 0.0


def test_explicit_shift_and_rotation():
    ramp = np.tile(np.linspace(0.0, 1.0, 64, dtype=np.float32)[None, :, None], (48, 1, 3))
    options = synth.DegradeOptions(shift_px=((0, 0), (2.0, 0.0), (0.0, 0.0)), clip=False)
    pinhole, shifted, untouched = synth.degrade((ramp, ramp, ramp), options)
    np.testing.assert_array_equal(pinhole, ramp)
    np.testing.assert_array_equal(untouched, ramp)
    np.testing.assert_allclose(shifted[:, 2:], ramp[:, :-2], atol=1e-6)  # content moved right by 2 px
    # rotation about the centre: counter-clockwise on screen
    image = np.zeros((61, 61, 3), np.float32)
    image[30, 45] = 1.0
    rotated = synth.degrade((image, image, image), synth.DegradeOptions(rotation_deg=(0, 0, 10.0)))[2]
    _, cy, cx, _ = moments(rotated[..., 0])
    angle = math.radians(10.0)
    assert cx == pytest.approx(30 + 15 * math.cos(angle), abs=0.025)  # measured 0.0086
    assert cy == pytest.approx(30 - 15 * math.sin(angle), abs=0.005)  # measured 0.0016


def test_random_misalignment_and_gain_leave_the_pinhole_alone(rng):
    sensors = tuple(rng.random((40, 50, 3)).astype(np.float32) for _ in range(3))
    options = synth.DegradeOptions(random_shift_px=0.5, random_rotation_deg=0.3, random_gain=0.1)
    degraded = synth.degrade(sensors, options, seed=4)
    np.testing.assert_array_equal(degraded[0], sensors[0])
    assert all(np.abs(d - s).mean() > 1e-3 for d, s in zip(degraded[1:], sensors[1:]))
    transforms = synth.sensor_transforms(options, (40, 50), seed=4)
    assert np.array_equal(transforms[0], [[1, 0, 0], [0, 1, 0]])
    for matrix in transforms[1:]:
        assert np.abs(matrix[:, 2]).max() <= 0.5 + 40 * math.radians(0.3)
        assert 0 < abs(math.degrees(math.atan2(matrix[1, 0], matrix[0, 0]))) <= 0.3
    gains = synth.sensor_gains(options, seed=4)
    assert np.array_equal(gains[0], [1, 1, 1]) and np.all(np.abs(gains[1:] - 1) <= 0.1)
    # turning on noise does not change the geometry drawn from the same seed
    noisy = synth.DegradeOptions(random_shift_px=0.5, random_rotation_deg=0.3, random_gain=0.1,
                                 shot_noise=0.01)
    for a, b in zip(synth.sensor_transforms(noisy, (40, 50), seed=4), transforms):
        np.testing.assert_array_equal(a, b)


def test_gain_scales_each_channel():
    options = synth.DegradeOptions(gain=((1, 1, 1), (1.0, 0.5, 2.0), (0.9, 0.9, 0.9)), clip=False)
    _, second, third = synth.degrade(flat_sensors(0.4, (4, 4)), options)
    np.testing.assert_allclose(second[0, 0], [0.4, 0.2, 0.8], rtol=1e-6)
    np.testing.assert_allclose(third, 0.36, rtol=1e-6)


@pytest.mark.parametrize("options", [dict(shot_noise=-0.1), dict(shift_px=((0, 0), (1, 1))),
                                     dict(rotation_deg=(0, 0)), dict(gain=((1, 1), (1, 1), (1, 1))),
                                     dict(random_gain=1.5), dict(read_noise=float("nan"))])
def test_degrade_options_are_validated(options):
    with pytest.raises(ValueError):
        synth.DegradeOptions(**options)


# ---------------------------------------------------------------- writer


def test_write_and_read_scene_round_trip(tmp_path):
    scene = synth.noise_scene(30, 42, seed=9)
    sensors = synth.ideal_sensors(scene, 3.0, 2.9)
    camera = synth.camera_for_radius(3.0)
    out = synth.write_scene(tmp_path / "scene", sensors, scene, camera, radii=(3.0, 2.9),
                            metadata={"renderer": "filter"})
    assert sorted(os.listdir(out)) == sorted(writer_module.SENSOR_FILES + writer_module.GROUND_TRUTH_FILES
                                             + (writer_module.CAMERA_FILE, ".defocusmatte-output"))
    assert os.listdir(tmp_path) == ["scene"]  # no staging folder left behind
    record = synth.read_scene(out)
    step = 0.5 / 65535 + 1e-7
    for got, want in zip(record.sensors, sensors):
        np.testing.assert_allclose(got, want, atol=step)
    np.testing.assert_allclose(record.scene.alpha, scene.alpha, atol=step)
    np.testing.assert_allclose(record.scene.foreground, scene.foreground, atol=step)
    np.testing.assert_allclose(record.scene.background, scene.background, atol=step)
    assert record.camera == camera
    info = json.loads((out / "camera.json").read_text())
    for key in ("focal_mm", "pixel_um", "fg_depth_m", "bg_depth_m", "lens_fnumber", "pinhole_fnumber"):
        assert info[key] == getattr(camera, key)
    assert info["rf_px"] == 3.0 and info["rb_px"] == 2.9
    assert info["scene"] == "noise" and info["seed"] == 9 and info["renderer"] == "filter"


def test_written_pngs_are_16_bit_bgr_on_disk(tmp_path):
    red = np.zeros((6, 7, 3), np.float32)
    red[..., 0] = 1.0
    path = tmp_path / "red.png"
    writer_module._write_png16(path, red)
    raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert raw.dtype == np.uint16 and raw.shape == (6, 7, 3)
    assert raw[0, 0].tolist() == [0, 0, 65535]  # OpenCV order: B, G, R
    np.testing.assert_array_equal(writer_module._read_png16(path), red)
    grey = np.linspace(0, 1, 42, dtype=np.float32).reshape(6, 7)
    writer_module._write_png16(tmp_path / "grey.png", grey)
    assert writer_module._read_png16(tmp_path / "grey.png").shape == (6, 7)


def test_writer_never_leaves_a_half_written_folder(tmp_path, monkeypatch):
    scene = synth.square_scene(10, 12)
    sensors = synth.ideal_sensors(scene, 1.0, 1.0)
    camera = synth.Camera()
    calls = []

    def failing_write(path, array):
        calls.append(path)
        if len(calls) == 3:
            raise OSError("disk full")
        return original(path, array)

    original = writer_module._write_png16
    monkeypatch.setattr(writer_module, "_write_png16", failing_write)
    with pytest.raises(OSError, match="disk full"):
        synth.write_scene(tmp_path / "out", sensors, scene, camera)
    assert os.listdir(tmp_path) == []


def test_writer_replaces_its_own_output_but_not_foreign_folders(tmp_path):
    scene = synth.square_scene(10, 12)
    sensors = synth.ideal_sensors(scene, 1.0, 1.0)
    camera = synth.Camera()
    out = tmp_path / "out"
    synth.write_scene(out, sensors, scene, camera)
    brighter = tuple(np.clip(s + 0.1, 0, 1) for s in sensors)
    with pytest.raises(ValueError, match="--overwrite"):  # a previous output: only when asked
        synth.write_scene(out, brighter, scene, camera)
    synth.write_scene(out, brighter, scene, camera, overwrite=True)
    np.testing.assert_allclose(synth.read_scene(out).sensors[1], brighter[1], atol=1e-4)
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep me")
    for overwrite in (False, True):  # a folder of the user's: never, not even with overwrite
        with pytest.raises(ValueError, match="did not write"):
            synth.write_scene(foreign, sensors, scene, camera, overwrite=overwrite)
    assert os.listdir(foreign) == ["notes.txt"]
    assert sorted(os.listdir(tmp_path)) == ["mine", "out"]
    with pytest.raises(ValueError):
        synth.write_scene(tmp_path / "bad", sensors[:2], scene, camera)


# ---------------------------------------------------------------- clips


def test_render_clip_moves_both_layers():
    clip = synth.render_clip(3, 40, 56, seed=2, foreground="noise", fg_velocity_px=(1.0, 0.0),
                             fg_rotation_deg=0.0, bg_velocity_px=(2.0, 0.0), samples=8, supersample=1)
    assert not isinstance(clip, list)  # lazily rendered
    frames = list(clip)
    assert [frame.index for frame in frames] == [0, 1, 2]
    for frame in frames:
        assert frame.scene.alpha.shape == (40, 56)
        assert all(image.shape == (40, 56, 3) and image.dtype == np.float32 for image in frame.sensors)
    first, second = frames[0].scene, frames[1].scene
    np.testing.assert_allclose(second.background[:, 2:], first.background[:, :-2], atol=1e-6)
    shift = moments(second.alpha)[2] - moments(first.alpha)[2]
    assert shift == pytest.approx(1.0, abs=1e-6)  # measured 0.0
    again = list(synth.render_clip(3, 40, 56, seed=2, foreground="noise", fg_velocity_px=(1.0, 0.0),
                                   fg_rotation_deg=0.0, bg_velocity_px=(2.0, 0.0), samples=8, supersample=1))
    np.testing.assert_array_equal(again[2].sensors[2], frames[2].sensors[2])


def test_render_clip_rotates_hair_and_can_use_the_filter_model():
    camera = synth.Camera()
    frames = list(synth.render_clip(2, 40, 56, camera, seed=1, fg_velocity_px=(0.0, 0.0), fg_rotation_deg=5.0,
                                    bg_velocity_px=(0.0, 0.0), renderer="filter"))
    assert not np.array_equal(frames[0].scene.alpha, frames[1].scene.alpha)
    np.testing.assert_array_equal(frames[0].scene.background, frames[1].scene.background)
    rf, rb = camera.radii()
    for frame in frames:
        for image, want in zip(frame.sensors, synth.ideal_sensors(frame.scene, rf, rb)):
            np.testing.assert_array_equal(image, want)
    with pytest.raises(ValueError):
        synth.render_clip(0, 40, 56)
    with pytest.raises(ValueError):
        synth.render_clip(2, 40, 56, foreground="square")


# ---------------------------------------------------------------- command line


@pytest.mark.parametrize("arguments", [
    ["--scene", "hair", "--size", "abc"],
    ["--scene", "hair", "--size", "0x10"],
    ["--scene", "cube"],
    ["--scene", "hair", "--rf", "-1"],
    ["--scene", "hair", "--rf", "30"],
    ["--scene", "hair", "--rf", "7", "--rb", "3"],
    ["--scene", "hair", "--noise", "lots"],
    ["--scene", "hair", "--seed", "x"],
    ["--scene", "hair", "--renderer", "raytracer"],
])
def test_synth_main_rejects_bad_input_with_one_line(arguments, tmp_path, capsys):
    assert synth.synth_main(arguments + ["--out", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and error.startswith("defocusmatte synth: error:")
    assert "Traceback" not in error
    assert not (tmp_path / "out").exists()


def test_synth_main_needs_out_and_refuses_foreign_folders(tmp_path, capsys):
    assert synth.synth_main(["--scene", "hair"]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    (tmp_path / "notes.txt").write_text("keep me")
    assert synth.synth_main(["--scene", "square", "--size", "16x12", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert os.listdir(tmp_path) == ["notes.txt"]


def test_synth_main_writes_a_scene(tmp_path, capsys):
    out = tmp_path / "square"
    assert synth.synth_main(["--scene", "square", "--size", "40x30", "--renderer", "filter", "--rf", "4",
                             "--rb", "2.5", "--out", str(out)]) == 0
    record = synth.read_scene(out)
    assert record.scene.alpha.shape == (30, 40)
    assert record.metadata["rf_px"] == 4.0 and record.metadata["rb_px"] == 2.5
    expected = synth.ideal_sensors(synth.square_scene(30, 40, seed=0), 4.0, 2.5)
    np.testing.assert_allclose(record.sensors[2], expected[2], atol=1e-4)
    out = tmp_path / "hair"
    assert synth.synth_main(["--scene", "hair", "--size", "48x36", "--samples", "8", "--noise", "0.01",
                             "--misalign", "--seed", "3", "--out", str(out)]) == 0
    record = synth.read_scene(out)
    assert record.metadata["seed"] == 3 and record.metadata["renderer"] == "thinlens"
    assert record.camera.radii()[0] == pytest.approx(6.7)
    assert "wrote" in capsys.readouterr().out


def test_synth_main_help_exits_cleanly(capsys):
    assert synth.synth_main(["--help"]) == 0
    assert "--scene" in capsys.readouterr().out
