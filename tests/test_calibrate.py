"""defocusmatte.calibrate: the rig's blur radii from its three images (issue 15), against the truth of the
filter model and of the thin-lens ray tracer."""
from __future__ import annotations

import json

import numpy as np
import pytest

from defocusmatte import calibrate, pipeline, synth
from defocusmatte.cli import main
from defocusmatte.model import Model, Rig

H, W = 120, 160


def filter_model_images(scene, rf, rb, p):
    """The three images of the filter model with a pinhole that blurs the background by p."""
    model = Model(Rig([(0.0, p, 1.0), (0.0, rb, 1.0), (rf, 0.0, 1.0)]), *scene.alpha.shape, 3, 0)
    model.set_scene(*(np.asarray(x, np.float32) for x in (scene.alpha, scene.foreground, scene.background)))
    return [np.asarray(x) for x in model.composites()]


# (r_F and r_B of one lens focused at two distant planes agree within a few per cent; calibrate.RADII_AGREE)
@pytest.mark.parametrize("rf, rb, p", [(3.0, 3.2, 0.6), (6.7, 6.6, 0.9), (6.7, 6.6, 0.0), (11.0, 11.8, 1.5)])
def test_radii_of_the_filter_model(rf, rb, p):
    # measured error on these scenes: at most 0.33 % for r_F, 0.98 % for r_B, 0.024 px for p and an
    # uncertainty of r_B of 0.28 % of it
    scene = synth.noise_scene(H, W, seed=5)
    c = calibrate.estimate_radii(*filter_model_images(scene, rf, rb, p))
    assert c.rf.value == pytest.approx(rf, rel=0.01) and c.rb.value == pytest.approx(rb, rel=0.03)
    assert c.pinhole_bg.value == pytest.approx(p, abs=0.07)
    assert c.rf.source == c.rb.source == c.pinhole_bg.source == "fit"
    assert 0 < c.rb.support <= 1 and np.isfinite(c.rb.uncertainty) and c.rb.uncertainty < 0.01 * rb


def test_the_pinhole_blur_pull_takes_is_the_one_the_images_show_where_they_reject_eq2(monkeypatch):
    # A ray tracer's scene of uniform pixel squares seen by area-integrating pixels blurs by one pixel box
    # more than the model's kernel holds (variance 1/12 per axis, r^2 / 4 + 1/12 -> + 1/6): at the f/14
    # pinhole's 0.455 px (which pull took as none, being below half a pixel) the model's pinhole image
    # missed the renderer's by far more than the noise.  Measured: 0.699 against sqrt(p^2 + 1/3) = 0.735,
    # gain 29 noise variances; pull's frame SAD 0.727 -> 0.417 (raw 1.14 -> 0.63).
    import math

    from defocusmatte import metrics

    scene = synth.noise_scene(H, W, seed=3)
    camera = synth.camera_for_radius(4.0, pinhole_fnumber=14.0)
    sensors = synth.render_thin_lens(scene, camera, seed=1)
    p = camera.pinhole_background_radius()
    _, rb = camera.radii()
    found = calibrate.pinhole_blur(*sensors, rb, 0.0)
    assert found.decisive
    assert found.fit.value == pytest.approx(math.sqrt(p * p + 1.0 / 3.0), abs=0.07)
    measured = pipeline.pull(*sensors, camera=camera.to_dict())
    assert measured.report()["pinhole_blur"]["taken"] == "measured"
    monkeypatch.setattr(pipeline, "measured_pinhole_blur", lambda images, rb, given, registration=None: (given, None))
    as_eq2 = pipeline.pull(*sensors, camera=camera.to_dict())
    assert metrics.sad(measured.alpha, scene.alpha) < 0.75 * metrics.sad(as_eq2.alpha, scene.alpha)


@pytest.mark.parametrize("p", [0.0, 0.9])
def test_a_pinhole_blur_the_images_agree_with_is_kept(p):
    # the filter model's own images: the fit finds the blur they were made with and gains nothing on it
    scene = synth.noise_scene(H, W, seed=5)
    ideal = filter_model_images(scene, 4.0, 4.0, p)
    found = calibrate.pinhole_blur(*ideal, 4.0, p)
    assert found.fit.value == pytest.approx(p, abs=0.06)
    assert not found.decisive and found.gain < 0.05
    # and rejects a value far from it
    assert calibrate.pinhole_blur(*ideal, 4.0, p + 0.6).decisive
    # a background with no texture shows no blur: nothing is measured
    flat = [np.full_like(image, 0.4) for image in ideal]
    assert calibrate.pinhole_blur(*flat, 4.0, p).fit is None


@pytest.mark.parametrize("p", [0.0, 0.8, 1.5])
def test_the_pinhole_blur_over_a_weakly_textured_noisy_background_is_not_biased_by_the_noise(p, monkeypatch):
    # The scan of p compares I_P with I_B (x) disk(p): a wider disk averages more of I_B's noise away, which
    # over a weak texture reads as a better fit.  With the share of I_B's noise that disk(p) keeps taken off
    # (calibrate.NOISE_CORRECTED_PINHOLE), measured: 0.00 / 0.81 / 1.49 for p 0 / 0.8 / 1.5; without it
    # 0.59 / 0.86 / 1.54.
    scene = synth.noise_scene(H, W, seed=5)
    mean = scene.background.mean()
    scene.background[:] = mean + 0.2 * (scene.background - mean)
    rng = np.random.default_rng(0)
    noisy = [np.clip(im + rng.normal(0.0, 0.01, im.shape), 0, 1).astype(np.float32)
             for im in filter_model_images(scene, 6.0, 6.0, p)]
    c = calibrate.estimate_radii(*noisy)
    assert c.pinhole_bg.source == "fit" and c.pinhole_bg.value == pytest.approx(p, abs=0.05)
    assert c.pinhole_bg.residual >= 0
    monkeypatch.setattr(calibrate, "NOISE_CORRECTED_PINHOLE", False)
    if p == 0.0:
        assert calibrate.estimate_radii(*noisy).pinhole_bg.value > 0.4


@pytest.mark.parametrize("radius", [3.0, 7.0, 13.0])
def test_radii_of_ray_traced_scenes_within_3_percent(radius):
    # issue 15's bar: radii within 3 %, the pinhole's blur within 0.3 px, r from 3 to 13 px
    camera = synth.camera_for_radius(radius)
    scene = synth.noise_scene(2 * H, 2 * W, seed=3)
    sensors = synth.render_thin_lens(scene, camera, seed=1)
    c = calibrate.estimate_radii(*sensors)
    rf, rb = camera.radii()
    assert c.rf.value == pytest.approx(rf, rel=0.03) and c.rb.value == pytest.approx(rb, rel=0.03)
    assert c.pinhole_bg.value == pytest.approx(camera.pinhole_background_radius(), abs=0.3)


def test_a_textureless_background_takes_the_foreground_radius():
    # over a flat background no window shows r_B: it is taken from r_F, and the fit says so
    scene = synth.noise_scene(H, W, seed=5)
    scene.background[:] = 0.4
    c = calibrate.estimate_radii(*filter_model_images(scene, 5.0, 5.0, 0.0))
    assert c.rf.source == "fit" and c.rf.value == pytest.approx(5.0, rel=0.006)  # measured 0.2 %
    assert c.rb.source.startswith("rf_px") and c.rb.value == c.rf.value and c.rb.support == 0
    assert c.pinhole_bg.source.startswith("rb_px x")
    keys = c.camera_keys()
    json.dumps(keys, allow_nan=False)  # plain JSON: no NaN in the fit
    assert keys["fit"]["rb_px"]["source"] == c.rb.source


def test_images_without_texture_are_refused():
    flat = np.full((H, W, 3), 0.5, np.float32)
    with pytest.raises(ValueError, match="no part of the frame"):
        calibrate.estimate_radii(flat, flat, flat)
    with pytest.raises(ValueError, match="too small"):
        calibrate.estimate_radii(flat[:40], flat[:40], flat[:40], max_radius=20.0)
    with pytest.raises(ValueError, match="differ in size"):
        calibrate.estimate_radii(flat, flat, flat[:, :-1])


def test_measured_radii_in_a_camera_override_the_lens_keys():
    lens = synth.camera_for_radius(6.7).to_dict()
    lens = {k: lens[k] for k in pipeline.CAMERA_KEYS + ("pinhole_fnumber",)}
    assert pipeline.radii_from_camera(lens) == pytest.approx(synth.camera_for_radius(6.7).radii())
    measured = {**lens, "rf_px": 5.0, "rb_px": 4.0, "pinhole_bg_radius_px": 0.7}
    assert pipeline.radii_from_camera(measured) == (5.0, 4.0)
    assert pipeline.pinhole_background_radius(measured) == 0.7
    only_radii = {"rf_px": 5.0, "rb_px": 4.0}  # no lens keys needed
    assert pipeline.radii_from_camera(only_radii) == (5.0, 4.0)
    assert pipeline.pinhole_background_radius(only_radii) == 0.0
    with pytest.raises(ValueError, match="rf_px must be a positive number"):
        pipeline.radii_from_camera({"rf_px": 0, "rb_px": 4.0})
    with pytest.raises(ValueError, match="missing"):
        pipeline.radii_from_camera({"rf_px": 5.0})


def moved(image, dx, dy, degrees, scale, gain):
    """`image` moved as a misaligned sensor would see it, and the 2x3 matrix that moved it (warpAffine's)."""
    import cv2
    h, w = image.shape[:2]
    matrix = cv2.getRotationMatrix2D(((w - 1) / 2, (h - 1) / 2), degrees, scale)
    matrix[:, 2] += (dx, dy)
    out = cv2.warpAffine(image, matrix, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    return (out * np.float32(gain)).astype(np.float32), matrix


@pytest.fixture(scope="module")
def ideal_rig():
    """(camera, scene, the three ray-traced images) of a small noise scene at r = 4."""
    camera = synth.camera_for_radius(4.0)
    scene = synth.noise_scene(H, W, seed=2)
    return camera, scene, synth.render_thin_lens(scene, camera, seed=1)


FOREGROUND_FAULT = (5.0, -3.0, 2.0, 1.015, (1.04, 0.98, 1.01))  # shift x, y (px), degrees, scale, gains
BACKGROUND_FAULT = (-7.5, 4.0, -3.0, 0.985, (0.96, 1.02, 0.99))


def _registration_rms(reg, *matrices):
    """Per sensor (foreground, background), the RMS px over a 4-px grid of the frame between each pixel and
    its image through `moved`'s matrix and back through the registration's ``align``."""
    ys, xs = np.mgrid[0:H:4, 0:W:4]
    points = np.stack([xs.ravel(), ys.ravel(), np.ones(xs.size)])
    rms = []
    for name, matrix in zip(("foreground", "background"), matrices):
        back = np.array(reg["align"][name]) @ (np.vstack([matrix, [0, 0, 1]]) @ points)
        rms.append(float(np.sqrt(((back[:2] / back[2] - points[:2]) ** 2).sum(axis=0).mean())))
    return rms


def test_registration_of_shifted_rotated_scaled_sensors_within_0_2_px_and_colour_within_2_percent(ideal_rig):
    # issue 15's bar: alignment within 0.2 px RMS over the frame for shifts <= 8 px, rotations <= 3 deg,
    # scale <= 2 %; colour maps within 2 %.  Measured here: 0.014 / 0.004 px; with ECC's own Gaussian
    # pre-filter in the full-size refinement (gaussFiltSize 5, calibrate.ECC_REFINE_FILTER) 0.046 / 0.022:
    # it blurs away the noise texture's finest detail, which pins the last hundredths of a pixel.
    _, _, ideal = ideal_rig
    f, mf = moved(ideal[1], *FOREGROUND_FAULT)
    b, mb = moved(ideal[2], *BACKGROUND_FAULT)
    reg = calibrate.register(ideal[0], f, b, radius=4.0)
    rms = _registration_rms(reg, mf, mb)  # pinhole -> sensor -> back
    assert max(rms) < 0.03, rms
    rng = np.random.default_rng(0)
    colours = rng.uniform(0.2, 0.9, (500, 3))
    for name, gain in (("foreground", FOREGROUND_FAULT[4]), ("background", BACKGROUND_FAULT[4])):
        colour = np.array(reg["colour"][name])
        mapped = (colours * gain) @ colour[:, :3].T + colour[:, 3]
        assert np.abs(mapped / colours - 1).mean() < 0.02, name
    # apply_camera puts the sensors back on the pinhole's pixels; the border the warp moved in is not valid
    p, f2, b2, valid = calibrate.apply_camera(ideal[0], f, b, reg)
    assert 0.8 < valid.mean() < 1.0
    # (what remains is mostly the bilinear resampling that made the misaligned images: measured 0.012 and
    # 0.037 mean |difference| against 0.097 and 0.156 before)
    for before, after, truth in ((f, f2, ideal[1]), (b, b2, ideal[2])):
        assert np.abs(after - truth)[valid].mean() < 0.4 * np.abs(before - truth)[valid].mean()


@pytest.mark.parametrize("seed, radius, given", [(2, 4.0, False), (1, 8.0, True)])
def test_registration_over_a_smooth_background_within_0_2_px(seed, radius, given):
    # Behind the background-focused sensor's blurred foreground a smooth background gives ECC little
    # texture.  A full homography bends its perspective terms to the blur and tilts the warp over the frame
    # (measured: background sensor 0.235 / 1.016 px); an affine map against the pinhole itself bends less
    # (0.152 / 0.908); refined against the pinhole made comparable (blurred where the sensor is), it holds
    # (0.089 with the radius estimated / 0.125 given; 0.065 / 0.080 with ECC's pre-filter off and the sensor
    # colour-corrected).  Foreground sensor 0.015-0.05 px throughout.
    camera = synth.camera_for_radius(radius)
    scene = synth.noise_scene(H, W, seed=seed, background="smooth")
    ideal = synth.render_thin_lens(scene, camera, seed=1)
    f, mf = moved(ideal[1], *FOREGROUND_FAULT)
    b, mb = moved(ideal[2], *BACKGROUND_FAULT)
    reg = calibrate.register(ideal[0], f, b, radius=radius if given else None)
    rms = _registration_rms(reg, mf, mb)
    assert max(rms) < 0.2, rms
    assert all(np.allclose(np.array(m)[2], [0.0, 0.0, 1.0]) for m in reg["align"].values())  # affine maps


def test_registration_compares_the_sensor_colour_corrected(monkeypatch):
    # ECC compares grey images.  A rig whose channels leak into each other (3-7 % cross-talk, besides the
    # gains) makes the sensor's grey differ from the pinhole's with the local colour, and over a smooth
    # background the warp bends to that; the full-size registration compares the sensor through the first
    # registration's colour map.  Measured here, background sensor: 0.071 px; compared as recorded 0.169.
    camera = synth.camera_for_radius(8.0)
    scene = synth.noise_scene(H, W, seed=1, background="smooth")
    ideal = synth.render_thin_lens(scene, camera, seed=1)
    talk = np.array([[0.94, 0.04, 0.02], [0.03, 0.95, 0.02], [0.02, 0.05, 0.93]], np.float32)
    f, mf = moved(ideal[1], *FOREGROUND_FAULT)
    b, mb = moved(ideal[2], *BACKGROUND_FAULT)
    f, b = (np.ascontiguousarray(image @ talk.T, np.float32) for image in (f, b))
    corrected = _registration_rms(calibrate.register(ideal[0], f, b, radius=8.0), mf, mb)
    monkeypatch.setattr(calibrate, "REFINE_COLOUR_CORRECTED", False)
    as_recorded = _registration_rms(calibrate.register(ideal[0], f, b, radius=8.0), mf, mb)
    assert corrected[1] < 0.1 < as_recorded[1], (corrected, as_recorded)
    assert corrected[0] < 0.06, corrected  # (0.037 either way: the foreground sensor sees sharp texture)


def test_pull_align_recovers_a_misaligned_rig(ideal_rig):
    # frame SAD /1000 measured (benchmarks/adhoc/align_interpolation.py, its background shifted 7 px, not
    # 7.5): ideal rig 0.60, misaligned 9.0, misaligned with align 1.16
    camera, scene, ideal = ideal_rig
    f, _ = moved(ideal[1], *FOREGROUND_FAULT)
    b, _ = moved(ideal[2], *BACKGROUND_FAULT)
    from defocusmatte import metrics
    plain = pipeline.pull(ideal[0], f, b, camera=camera.to_dict())
    aligned = pipeline.pull(ideal[0], f, b, camera=camera.to_dict(), options=pipeline.PullOptions(align=True))
    reference = pipeline.pull(*ideal, camera=camera.to_dict())
    # (measured here: aligned 1.13, ideal rig 0.60, misaligned 9.6)
    assert metrics.sad(aligned.alpha, scene.alpha) < 3.0 * metrics.sad(reference.alpha, scene.alpha)
    assert metrics.sad(aligned.alpha, scene.alpha) < 0.25 * metrics.sad(plain.alpha, scene.alpha)
    assert aligned.registration is not None and plain.registration is None
    assert np.all(aligned.trimap[:2] == 128)  # the border the registration moved in stays unknown


def _true_registration(*matrices):
    """CAMERA.json's ``align`` undoing `moved`'s 2x3 matrices (foreground, background)."""
    inverse = [np.linalg.inv(np.vstack([m, [0.0, 0.0, 1.0]])).tolist() for m in matrices]
    return {"align": dict(zip(("foreground", "background"), inverse))}


def test_the_pinhole_as_a_registered_sensor_sees_it_shares_that_sensors_resampling(ideal_rig):
    # Over opaque foreground I_F is I_P on an ideal rig.  A sensor off the pinhole's grid records each edge
    # spread over two pixels, and registering it back cannot undo that; the pinhole sent through the same
    # round trip shares the spread (measured: mean |difference| 0.046 against 0.0105).
    import cv2

    _, scene, ideal = ideal_rig
    f, mf = moved(ideal[1], *FOREGROUND_FAULT)
    b, mb = moved(ideal[2], *BACKGROUND_FAULT)
    registration = _true_registration(mf, mb)
    _, registered, _, valid = calibrate.apply_camera(ideal[0], f, b, registration)
    opaque = cv2.erode((scene.alpha >= 0.999).astype(np.uint8), np.ones((9, 9), np.uint8)) > 0
    inside = opaque & valid
    as_seen = calibrate.pinhole_as_registered(ideal[0], registration["align"]["foreground"])
    plain = np.abs(registered - ideal[0])[inside].mean()
    assert np.abs(registered - as_seen)[inside].mean() < 0.35 * plain
    # a mirror's flip, a quarter turn or a whole-pixel shift resamples nothing
    assert not calibrate.moves_off_the_grid(calibrate.mirror_matrix("h", W, H))
    assert not calibrate.moves_off_the_grid([[0.0, -1.0, H - 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert not calibrate.moves_off_the_grid([[1.0, 0.0, 3.0], [0.0, 1.0, -2.0], [0.0, 0.0, 1.0]])
    assert calibrate.moves_off_the_grid(registration["align"]["foreground"])
    assert calibrate.moves_off_the_grid([[1.0, 0.0, 0.5], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("rf, rb, p", [(4.0, 4.0, 0.7), (6.7, 6.6, 0.9)])
def test_the_pinhole_blur_of_a_registered_rig_is_measured_as_the_background_sensor_sees_the_pinhole(rf, rb, p):
    # The registration's resampling spreads the background sensor's edges, which the pinhole's blur fit read
    # as less blur of the pinhole's own; measured against the pinhole sent through the same round trip
    # (calibrate.pinholes_as_registered) it is what the ideal rig gives.  Measured, p 0.7 / 0.9: ideal rig
    # 0.700 / 0.897, calibrate on the misaligned rig 0.701 / 0.908, against the pinhole itself 0.000 / 0.742.
    # (Tuning split, `pull --align` with no lens information over the ideal rig's `pull --camera`: geometric
    # mean 1.589 -> 1.449, docs/tuning_history.md session 29.)
    scene = synth.noise_scene(H, W, seed=5)
    ideal = filter_model_images(scene, rf, rb, p)
    f, mf = moved(ideal[1], *FOREGROUND_FAULT)
    b, mb = moved(ideal[2], *BACKGROUND_FAULT)
    assert calibrate.calibrate(ideal[0], f, b)["pinhole_bg_radius_px"] == pytest.approx(p, abs=0.07)
    # pull's own path: the sensors registered first, then measured told the registration they went through
    registration = _true_registration(mf, mb)
    *registered, _ = calibrate.apply_camera(ideal[0], f, b, registration)
    _, _, found = pipeline.resolve_radii(None, None, None, images=registered, registration=registration)
    assert found["pinhole_bg_radius_px"] == pytest.approx(p, abs=0.07)
    as_it_was = calibrate.estimate_radii(*registered).pinhole_bg.value
    assert as_it_was < p - 0.12


def test_the_trimap_of_a_registered_rig_allows_for_what_the_registration_leaves(ideal_rig, monkeypatch):
    # The same misaligned rig, given its TRUE registration: the trimap compares each registered sensor with
    # the pinhole as it sees it and allows TrimapOptions.registration_px (0.2) of misalignment at edges.
    # Measured, frame SAD /1000: ideal rig 0.58; registered rig 0.91 (0.75 at 0.3 px, 1.01 at 0.1); with the
    # trimap as it was (the pinhole itself, no allowance) 1.21.
    import dataclasses

    from defocusmatte import metrics

    camera, scene, ideal = ideal_rig
    f, mf = moved(ideal[1], *FOREGROUND_FAULT)
    b, mb = moved(ideal[2], *BACKGROUND_FAULT)
    # the pinhole's blur as the lens gives it, on both rigs: `pull` would measure it on the ideal rig (SAD
    # 0.58 -> 0.26) but not on the registered one, whose resampling residual reads as noise (gain 0.59)
    lens = {**camera.to_dict(), "pinhole_bg_radius_px": camera.pinhole_background_radius()}
    given = {**lens, **_true_registration(mf, mb)}
    reference = metrics.sad(pipeline.pull(*ideal, camera=lens).alpha, scene.alpha)
    registered = metrics.sad(pipeline.pull(ideal[0], f, b, camera=given).alpha, scene.alpha)
    assert registered < 1.8 * reference
    no_allowance = pipeline.PullOptions()
    no_allowance.trimap = dataclasses.replace(no_allowance.trimap, registration_px=0.0)
    original = pipeline.trimap_module.trimap_from_defocus
    monkeypatch.setattr(pipeline.trimap_module, "trimap_from_defocus",
                        lambda *a, pinholes=None, **kw: original(*a, **kw))
    as_it_was = metrics.sad(pipeline.pull(ideal[0], f, b, camera=given, options=no_allowance).alpha, scene.alpha)
    assert registered < 0.85 * as_it_was


def test_pull_align_drops_the_focused_sensors_rows_in_the_border_they_did_not_see(ideal_rig, monkeypatch):
    # the border the registration warp moves in holds no measurement of the focused sensors (the warp
    # replicates their edge): `pull` gives the solver pixel weights 0 there (pipeline.sensor_pixel_weights),
    # so only the pinhole and the priors speak.  Measured here, SAD /1000 over that border (17 % of the
    # frame): raw 0.12 with the weights, 1.06 without (ideal rig 0.11).  (The shipped frame: 0.78 against
    # 0.76, ideal rig 0.54; it was 0.70 against 0.84 before the registration lost ECC's pre-filter and
    # compared the sensor colour-corrected: a better alignment here, 0.014 / 0.004 px against 0.046 / 0.022,
    # and a worse trimap.)
    camera, scene, ideal = ideal_rig
    f, _ = moved(ideal[1], *FOREGROUND_FAULT)
    b, _ = moved(ideal[2], *BACKGROUND_FAULT)
    options = pipeline.PullOptions(align=True)
    weighted = pipeline.pull(ideal[0], f, b, camera=camera.to_dict(), options=options)
    *_, valid = calibrate.apply_camera(ideal[0], f, b, weighted.registration)
    weights = pipeline.sensor_pixel_weights(valid)
    assert weights[0] is None and np.array_equal(weights[1], valid.astype(np.float32))
    assert pipeline.sensor_pixel_weights(np.ones_like(valid)) is None
    monkeypatch.setattr(pipeline, "sensor_pixel_weights", lambda valid: None)
    blind = pipeline.pull(ideal[0], f, b, camera=camera.to_dict(), options=options)
    border = ~valid
    raw = [np.abs(r.raw_alpha - scene.alpha)[border].sum() for r in (weighted, blind)]
    assert raw[0] < 0.4 * raw[1], raw


def test_apply_camera_checks_its_matrices():
    flat = np.zeros((H, W, 3), np.float32)
    with pytest.raises(ValueError, match="3x3"):
        calibrate.apply_camera(flat, flat, flat, {"align": {"foreground": [[1, 0], [0, 1]]}})
    with pytest.raises(ValueError, match="singular"):
        calibrate.apply_camera(flat, flat, flat, {"align": {"background": np.zeros((3, 3)).tolist()}})
    with pytest.raises(ValueError, match="foreground / background"):
        calibrate.apply_camera(flat, flat, flat, {"colour": {"pinhole": np.eye(3, 4).tolist()}})
    same = calibrate.apply_camera(flat + 0.5, flat + 0.25, flat + 0.75, {})
    assert same[3].all() and np.all(same[1] == 0.25)


@pytest.fixture(scope="module")
def scene_folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("cal")
    camera = synth.camera_for_radius(4.0)
    scene = synth.noise_scene(H, W, seed=2)
    sensors = synth.render_thin_lens(scene, camera, seed=1)
    synth.write_scene(root / "s", sensors, scene, camera)
    return root / "s", camera


def images_args(folder):
    return ["--pinhole", str(folder / "pinhole.png"), "--foreground", str(folder / "foreground.png"),
            "--background", str(folder / "background.png")]


def test_cli_calibrate_then_pull_with_its_camera_is_pull_align_with_no_lens_information(scene_folder, tmp_path):
    folder, camera = scene_folder
    out = tmp_path / "CAMERA.json"
    partial = tmp_path / "partial.json"
    partial.write_text(json.dumps({"focal_mm": 50.0, "note": "kept"}))
    assert main(["calibrate", *images_args(folder), "--camera", str(partial), "--out", str(out), "--quiet"]) == 0
    measured = json.loads(out.read_text())
    assert measured["note"] == "kept" and measured["focal_mm"] == 50.0
    assert measured["rf_px"] == pytest.approx(camera.radii()[0], rel=0.03)  # measured 0.9 %
    assert set(measured["fit"]) == {"rf_px", "rb_px", "pinhole_bg_radius_px"}
    for name in ("foreground", "background"):  # the scene's sensors are aligned: near-identity maps
        matrix = np.array(measured["align"][name])
        # measured at most 0.0007, 0.056 px and 0.011
        assert np.abs(matrix[:, :2] - np.eye(3)[:, :2]).max() < 0.002 and np.abs(matrix[:2, 2]).max() < 0.1
        assert np.abs(np.array(measured["colour"][name]) - np.eye(3, 4)).max() < 0.03
    solve = ["--no-post", "--quiet"]
    assert main(["pull", *images_args(folder), "--camera", str(out), "--out", str(tmp_path / "a"), *solve]) == 0
    assert main(["pull", *images_args(folder), "--align", "--out", str(tmp_path / "b"), *solve]) == 0
    report = json.loads((tmp_path / "b" / "report.json").read_text())
    assert report["rf_px"] == pytest.approx(measured["rf_px"], abs=1e-4)
    assert report["calibration"]["pinhole_bg_radius_px"] == measured["pinhole_bg_radius_px"]
    assert report["registration"]["align"] == measured["align"]
    given = json.loads((tmp_path / "a" / "report.json").read_text())
    assert given["calibration"] is None and given["registration"]["colour"] == measured["colour"]
    from defocusmatte import io
    a = io.read_grey(tmp_path / "a" / "alpha.png", encoding="linear")
    b = io.read_grey(tmp_path / "b" / "alpha.png", encoding="linear")
    np.testing.assert_array_equal(a, b)


def test_cli_calibrate_bad_input_is_one_line_and_exit_2(scene_folder, tmp_path, capsys):
    folder, _ = scene_folder
    taken = tmp_path / "taken.json"
    taken.write_text("{}")
    cases = [
        (["calibrate", "--pinhole", str(tmp_path / "none.png"), "--foreground", "f", "--background", "b", "--out",
          str(tmp_path / "c.json")], "not found"),
        (["calibrate", *images_args(folder), "--out", str(taken)], "exists"),
        (["calibrate", *images_args(folder), "--max-radius", "100", "--out", str(tmp_path / "c.json")], "max_radius"),
        (["pull", *images_args(folder), "--rf", "3", "--out", str(tmp_path / "m")], "--rf and --rb together"),
    ]
    for args, expected in cases:
        code = main([*args, "--quiet"])
        err = capsys.readouterr().err.strip()
        assert code == 2, args
        assert len(err.splitlines()) == 1 and expected in err, (args, err)
    assert taken.read_text() == "{}"
    assert not (tmp_path / "c.json").exists() and not (tmp_path / "m").exists()


@pytest.mark.parametrize("mirror", ["", "h"])
def test_synth_faults_write_the_registration_that_register_finds(ideal_rig, mirror):
    # synth's misregistered rig (shift, rotation, scale, gain, cross-talk, a mirrored sensor) and its truth
    # (synth.sensor_registration, the CAMERA.json keys): register finds it within issue 15's bars
    _, _, ideal = ideal_rig
    options = synth.DegradeOptions(random_shift_px=6.0, random_rotation_deg=2.5, random_scale=0.015,
                                   random_gain=0.05, random_colour=0.03, mirror=("", "", mirror))
    sensors = synth.degrade(ideal, options, seed=4)
    truth = synth.sensor_registration(options, (H, W), seed=4)
    found = calibrate.register(*sensors, radius=4.0, mirror={"background": mirror} if mirror else None)
    ys, xs = np.mgrid[0:H:4, 0:W:4]
    points = np.stack([xs.ravel(), ys.ravel(), np.ones(xs.size)])
    colours = np.random.default_rng(1).uniform(0.2, 0.9, (500, 3))
    for name in calibrate.SENSORS:
        a, b = np.array(truth["align"][name]) @ points, np.array(found["align"][name]) @ points
        assert np.sqrt(((a[:2] / a[2] - b[:2] / b[2]) ** 2).sum(axis=0).mean()) < 0.2, name
        ct, cf = np.array(truth["colour"][name]), np.array(found["colour"][name])
        want, got = colours @ ct[:, :3].T + ct[:, 3], colours @ cf[:, :3].T + cf[:, 3]
        assert np.abs(got / want - 1).mean() < 0.02, name
    # the truth, applied, puts the sensors back where the ideal rig had them (conventions agree)
    _, f, b, valid = calibrate.apply_camera(*sensors, truth)
    for before, after, want in ((sensors[1], f, ideal[1]), (sensors[2], b, ideal[2])):
        assert np.abs(after - want)[valid].mean() < 0.3 * np.abs(before - want)[valid].mean()  # measured at most 0.24


def test_cli_synth_faults_then_calibrate_with_a_mirrored_sensor(tmp_path):
    # (the synth CLI mirrors nothing; the mirror comes from flipping its background image here)
    from defocusmatte import io
    assert main(["synth", "--scene", "noise", "--size", "160x120", "--rf", "4", "--faults", "--out",
                 str(tmp_path / "s"), "--quiet"]) == 0
    truth = json.loads((tmp_path / "s" / "camera.json").read_text())
    assert truth["faults"] and set(truth["align"]) == set(truth["colour"]) == {"foreground", "background"}
    flipped = io.read_image(tmp_path / "s" / "background.png")[:, ::-1]
    io.write_image(tmp_path / "s" / "background.png", np.ascontiguousarray(flipped), bits=16)
    out = tmp_path / "CAMERA.json"
    assert main(["calibrate", *images_args(tmp_path / "s"), "--mirror", "background:h", "--out", str(out),
                 "--quiet"]) == 0
    found = json.loads(out.read_text())
    flip = calibrate.mirror_matrix("h", 160, 120)
    ys, xs = np.mgrid[0:120:4, 0:160:4]
    points = np.stack([xs.ravel(), ys.ravel(), np.ones(xs.size)])
    a = np.array(truth["align"]["background"]) @ (flip @ points)  # raw (flipped) pixels -> pinhole
    b = np.array(found["align"]["background"]) @ points
    assert np.sqrt(((a[:2] / a[2] - b[:2] / b[2]) ** 2).sum(axis=0).mean()) < 0.2
    assert main(["pull", *images_args(tmp_path / "s"), "--mirror", "background:x", "--out", str(tmp_path / "m"),
                 "--quiet"]) == 2
