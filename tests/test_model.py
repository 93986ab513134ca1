"""The C++ model against the NumPy reference and against finite differences."""
import numpy as np
import pytest

from conftest import random_scene
from defocusmatte import model, reference

RADII = [0.0, 0.4, 1.0, 3.7, 6.7, 13.0]
SHAPE = (37, 45)  # small and odd, so every border matters at r = 13


def close(actual, expected, rtol=1e-5):
    """rtol against the array's own scale (float32 against float64)."""
    expected = np.asarray(expected, np.float64)
    scale = max(np.abs(expected).max(), 1e-12)
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


# The features of GCC's x86-64-v3 level as /proc/cpuinfo names them (abm: LZCNT).
X86_64_V3 = {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave"}


def _cpu_flags():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return None


def test_hot_loops_run_their_avx2_clone_where_the_cpu_has_it():
    # The hot loops are compiled twice (DM_MULTIVERSION).  A clone targeted at "arch=haswell" is
    # dispatched by CPU model, so AMD processors ran the SSE2 one; the v3 clone takes about 16 % less CPU
    # time for the J^T J product on these machines (docs/tuning_history.md, session 24).
    from defocusmatte import _core

    flags = _cpu_flags()
    if flags is None or not X86_64_V3 <= flags:
        pytest.skip("not an x86-64-v3 CPU (or no /proc/cpuinfo)")
    assert _core.hot_loops_fuse_multiply_add()


@pytest.mark.parametrize("r", RADII)
def test_disk_kernel_matches_reference(r):
    k = model.disk_kernel(r)
    close(k, reference.disk_kernel(r))
    assert abs(float(k.sum()) - 1.0) < 1e-6
    np.testing.assert_allclose(k, k[::-1, ::-1])


def test_disk_kernel_is_continuous_and_sized():
    for r in [0.5, 1.5, 2.5, 6.5]:
        below = reference.disk_kernel(r - 1e-6)
        above = reference.disk_kernel(r + 1e-6)
        pad = (above.shape[0] - below.shape[0]) // 2
        below = np.pad(below, pad)
        assert np.abs(above - below).max() < 1e-4
    # second moment of a disk of radius r is r^2 / 2 per axis
    r = 10.0
    k = reference.disk_kernel(r)
    R = k.shape[0] // 2
    y = np.arange(-R, R + 1)[:, None]
    assert abs(float((k * y * y).sum()) - r * r / 4) < 0.1


def _disk_area_per_pixel(r, samples=32):
    """The disk's area in each pixel of the (2R+1)^2 grid (samples^2 points per pixel), normalised: what
    a ray-traced lens draws on the sensor."""
    R = int(np.ceil(r + 0.5)) - 1
    sub = (np.arange((2 * R + 1) * samples) + 0.5) / samples - R - 0.5
    inside = sub[:, None] ** 2 + sub[None, :] ** 2 <= r * r
    area = inside.reshape(2 * R + 1, samples, 2 * R + 1, samples).mean(axis=(1, 3))
    return area / area.sum()


@pytest.mark.parametrize("r", [0.6, 0.8, 1.0, 1.5, 2.2, 3.0, 4.7, 6.7, 9.3, 13.0])
def test_disk_kernel_is_as_wide_as_the_disk_on_the_pixel_grid(r):
    # Each row is a run with one fractional pixel per end; its half-width gives the run the spread of
    # the disk's area in that row.  (The chord at the strip's inner edge, as before, made the kernel
    # 4-93 % too wide across the rows at these radii: the radius calibrate fitted to ray-traced images
    # came out low.)
    k = np.asarray(model.disk_kernel(r), np.float64)
    exact = _disk_area_per_pixel(r)
    R = k.shape[0] // 2
    x = np.arange(-R, R + 1)[None, :]
    spread = lambda kernel: float((kernel * x * x).sum())  # noqa: E731
    assert abs(spread(k) / spread(exact) - 1.0) < 0.01
    assert abs(spread(k) / spread(k.T) - 1.0) < 0.01  # as wide across the rows as along the columns
    assert np.abs(k - exact).max() < 0.005


@pytest.mark.parametrize("r", RADII)
@pytest.mark.parametrize("channels", [1, 3, 4])
def test_filter_and_adjoint_match_reference(rng, r, channels):
    x = rng.random(SHAPE + (channels,)).astype(np.float32)
    close(model.disk_filter(x, r), reference.convolve(x, r))
    close(model.disk_filter(x, r, adjoint=True), reference.convolve_adjoint(x, r))
    grey = np.ascontiguousarray(x[..., 0])
    close(model.disk_filter(grey, r), reference.convolve(grey, r))


@pytest.mark.parametrize("r", [3.7, 6.7, 13.0])  # (for R = 1 the two coincide)
def test_adjoint_is_the_transpose(rng, r):
    u = rng.random(SHAPE + (3,)).astype(np.float32)
    v = rng.random(SHAPE + (3,)).astype(np.float32)
    lhs = np.vdot(model.disk_filter(u, r).astype(np.float64), v)
    rhs = np.vdot(u.astype(np.float64), model.disk_filter(v, r, adjoint=True))
    assert abs(lhs - rhs) < 1e-5 * abs(lhs)
    # and the adjoint really differs from the filter near the border
    assert np.abs(model.disk_filter(v, r) - model.disk_filter(v, r, adjoint=True)).max() > 1e-3


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_threads_give_the_same_result(rng, threads):
    x = rng.random((61, 50, 3)).astype(np.float32)
    one = model.disk_filter(x, 6.7, num_threads=1)
    np.testing.assert_array_equal(model.disk_filter(x, 6.7, num_threads=threads), one)


def rigs():
    yield reference.three_sensor_rig(3.7, 6.7)
    for r in RADII:
        yield reference.three_sensor_rig(r, r)
    # any number of sensors, both planes blurred
    yield [(2.0, 5.0, 0.5), (0.0, 1.0, 1.0), (13.0, 0.4, 2.0), (3.7, 3.7, 1.0)]


@pytest.mark.parametrize("rig", list(rigs()))
@pytest.mark.parametrize("channels", [3, 1])
def test_model_matches_reference(rng, rig, channels):
    alpha, fg, bg = random_scene(rng, *SHAPE, channels)
    m = model.Model(rig, *SHAPE, channels)
    m.set_scene(alpha, fg, bg)
    for c, cr in zip(m.composites(), reference.composite(alpha, fg, bg, rig)):
        close(c, cr)
    images = [rng.random(SHAPE + (channels,)).astype(np.float32) for _ in rig]
    q, ga, gf, gb = m.gradient(images)
    q_ref = reference.cost(alpha, fg, bg, images, rig)
    assert abs(q - q_ref) < 1e-5 * q_ref
    for g, gr in zip((ga, gf, gb), reference.gradient(alpha, fg, bg, images, rig)):
        close(g, gr)
    d = random_scene(rng, *SHAPE, channels)
    for jv, jvr in zip(m.jacobian_times(*d), reference.jacobian_times(alpha, fg, bg, rig, *d)):
        close(jv, jvr)
    ys = [rng.standard_normal(SHAPE + (channels,)).astype(np.float32) for _ in rig]
    for g, gr in zip(m.jacobian_transpose_times(ys),
                     reference.jacobian_transpose_times(alpha, fg, bg, rig, ys)):
        close(g, gr)
    # J^T J v, fused in the core, against the reference's two products
    jv_ref = reference.jacobian_times(alpha, fg, bg, rig, *d)
    for g, gr in zip(m.normal_times(*d), reference.jacobian_transpose_times(alpha, fg, bg, rig, jv_ref)):
        close(g, gr)


def test_simulate_sensors_is_the_default_rig(rng):
    alpha, fg, bg = random_scene(rng, *SHAPE)
    out = model.simulate_sensors(alpha, fg, bg, 6.7, 3.0)
    assert isinstance(out, tuple) and len(out) == 3
    for c, cr in zip(out, reference.composite(alpha, fg, bg, reference.three_sensor_rig(6.7, 3.0))):
        assert c.dtype == np.float32 and c.shape == SHAPE + (3,)
        close(c, cr)
    # Eq. 1 for the pinhole; the foreground-focused sensor keeps the foreground sharp
    np.testing.assert_allclose(out[0], alpha[..., None] * fg + (1 - alpha[..., None]) * bg, atol=1e-6)
    ones = np.ones(SHAPE, np.float32)
    sharp = model.simulate_sensors(ones, fg, bg, 6.7, 3.0)[1]
    np.testing.assert_allclose(sharp, fg, atol=1e-6)


def central_difference(f, x, v, eps):
    return (f(x + eps * v) - f(x - eps * v)) / (2 * eps)


@pytest.mark.parametrize("r", [0.0, 1.0, 3.7, 6.7, 13.0])
def test_reference_gradient_matches_finite_differences(rng, r):
    rig = reference.three_sensor_rig(r, max(r - 1.0, 0.0))
    alpha, fg, bg = (a.astype(np.float64) for a in random_scene(rng, 21, 23))
    images = [rng.random((21, 23, 3)) for _ in rig]
    ga, gf, gb = reference.gradient(alpha, fg, bg, images, rig)
    for which in range(3):
        v = [np.zeros_like(alpha), np.zeros_like(fg), np.zeros_like(bg)]
        v[which] = rng.standard_normal(v[which].shape)
        def q(t):
            return reference.cost(alpha + t * v[0], fg + t * v[1], bg + t * v[2], images, rig)
        fd = (q(1e-5) - q(-1e-5)) / 2e-5
        analytic = np.vdot(ga, v[0]) + np.vdot(gf, v[1]) + np.vdot(gb, v[2])
        assert abs(fd - analytic) < 1e-6 * max(1.0, abs(analytic))


@pytest.mark.parametrize("r", [0.0, 1.0, 6.7, 13.0])
def test_core_gradient_matches_finite_differences(rng, r):
    """In float32 the difference quotient needs a large step; Q is quartic, so
    the central difference is exact up to the cubic term and rounding."""
    rig = reference.three_sensor_rig(r, r / 2)
    shape = (29, 31)
    alpha, fg, bg = random_scene(rng, *shape)
    images = [rng.random(shape + (3,)).astype(np.float32) for _ in rig]
    m = model.Model(rig, *shape)
    m.set_scene(alpha, fg, bg)
    _, ga, gf, gb = m.gradient(images)
    for which in range(3):
        v = [np.zeros_like(alpha), np.zeros_like(fg), np.zeros_like(bg)]
        v[which] = rng.standard_normal(v[which].shape).astype(np.float32)
        def q(t):
            m.set_scene(alpha + np.float32(t) * v[0], fg + np.float32(t) * v[1], bg + np.float32(t) * v[2])
            return m.residuals(images)[0]
        eps = 1e-2
        fd = (q(eps) - q(-eps)) / (2 * eps)
        analytic = float(np.vdot(ga, v[0]) + np.vdot(gf, v[1]) + np.vdot(gb, v[2]))
        assert abs(fd - analytic) < 2e-3 * abs(analytic)


def test_jacobian_products_are_transposes(rng):
    rig = reference.three_sensor_rig(6.7, 3.7)
    alpha, fg, bg = random_scene(rng, *SHAPE)
    m = model.Model(rig, *SHAPE)
    m.set_scene(alpha, fg, bg)
    v = random_scene(rng, *SHAPE)
    ys = [rng.standard_normal(SHAPE + (3,)).astype(np.float32) for _ in rig]
    lhs = sum(np.vdot(a.astype(np.float64), b) for a, b in zip(m.jacobian_times(*v), ys))
    rhs = sum(np.vdot(a.astype(np.float64), b) for a, b in zip(m.jacobian_transpose_times(ys), v))
    assert abs(lhs - rhs) < 1e-5 * abs(lhs)


@pytest.mark.parametrize("bad, message", [
    (lambda a, f, b: (a.astype(np.float64), f, b), "float32"),
    (lambda a, f, b: (a[:-1], f, b), "shape"),
    (lambda a, f, b: (a, f[..., :2], b), "shape"),
    (lambda a, f, b: (a[..., None], f, b), "dimensions"),
    (lambda a, f, b: (np.where(a > 0.5, np.nan, a).astype(np.float32), f, b), "non-finite"),
    (lambda a, f, b: (a, np.full_like(f, np.inf), b), "non-finite"),
    (lambda a, f, b: (a.tolist(), f, b), "numpy array"),
])
def test_bad_arrays_raise_value_error(rng, bad, message):
    alpha, fg, bg = random_scene(rng, 8, 9)
    with pytest.raises(ValueError, match=message):
        model.simulate_sensors(*bad(alpha, fg, bg), 1.0, 1.0)


@pytest.mark.parametrize("r", [-1.0, float("nan"), float("inf"), 5000.0])
def test_bad_radii_raise_value_error(rng, r):
    alpha, fg, bg = random_scene(rng, 8, 9)
    with pytest.raises(ValueError, match="radi"):
        model.simulate_sensors(alpha, fg, bg, r, 1.0)
    with pytest.raises(ValueError, match="radius"):
        model.disk_filter(fg, r)


def test_model_misuse_raises_value_error(rng):
    with pytest.raises(ValueError):
        model.Model([], 8, 9)
    with pytest.raises(ValueError):
        model.Model([(1.0, 1.0, 1.0)], 0, 9)
    m = model.Model([(1.0, 1.0, 1.0)], 8, 9)
    with pytest.raises(ValueError, match="set_scene"):
        m.composites()
    alpha, fg, bg = random_scene(rng, 8, 9)
    m.set_scene(alpha, fg, bg)
    with pytest.raises(ValueError, match="one image per sensor"):
        m.residuals([fg, fg])


def test_non_contiguous_input_is_accepted(rng):
    alpha, fg, bg = random_scene(rng, 16, 18)
    strided = np.asfortranarray(fg)
    np.testing.assert_array_equal(model.simulate_sensors(alpha, strided, bg, 2.0, 3.0)[2],
                                  model.simulate_sensors(alpha, fg, bg, 2.0, 3.0)[2])


def test_psf_radius_matches_paper_example():
    # NOTES §1: f = 50 mm, f/1.6, 19.8 um pixels, foreground 2 m, background 3 m -> ~6.7 px
    rb = model.psf_radius(50.0, 1.6, 19.8, 2.0, 3.0)
    assert abs(rb - 6.7) < 0.05
    assert abs(model.psf_radius(50.0, 1.6, 19.8, 2.0, 6.0) - 13.26) < 0.01  # NOTES rounds to 13.4
    assert abs(rb - reference.psf_radius(50.0, 1.6, 19.8, 2.0, 3.0)) < 1e-9
    rf, rb2 = model.camera_radii(dict(focal_mm=50, pixel_um=19.8, fg_depth_m=2, bg_depth_m=3,
                                      lens_fnumber=1.6))
    assert abs(rb2 - rb) < 1e-12 and abs(rf - 6.74) < 0.05
    with pytest.raises(ValueError, match="behind"):
        model.camera_radii(dict(focal_mm=50, pixel_um=19.8, fg_depth_m=3, bg_depth_m=2,
                                lens_fnumber=1.6))


def test_extension_and_cv2_in_one_process(rng):
    import cv2

    from defocusmatte import _core
    x = rng.random((20, 24, 3)).astype(np.float32)
    k = _core.disk_kernel(3.0).astype(np.float32)
    ours = _core.disk_filter(x, 3.0, False, 0)
    theirs = cv2.filter2D(x, -1, k, borderType=cv2.BORDER_REPLICATE)
    np.testing.assert_allclose(ours, theirs, atol=1e-5)


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), True, "3"])
def test_every_radius_taker_applies_the_one_radius_rule(bad):
    # model.check_radius is the rule: a finite real number of pixels, >= 0 where
    # a sharp plane is allowed (trimap, filter-model sensors), > 0 where blur
    # is needed (pull, a thin-lens camera for a radius)
    from defocusmatte import pipeline, synth, trimap
    scene = synth.make_scene("square", 24, 32, seed=0)
    image = np.zeros((24, 32, 3), np.float32)
    takers = [lambda r: trimap.trimap_from_defocus(image, image, image, r, 2.0),
              lambda r: synth.ideal_sensors(scene, 2.0, r),
              lambda r: pipeline.check_radii(r, 2.0, (24, 32)),
              lambda r: synth.camera_for_radius(r)]
    for take in takers:
        with pytest.raises(ValueError, match=r"r[fb] must be a finite number of pixels (>=|>) 0, got"):
            take(bad)
    assert model.check_radius("r", 0) == 0.0 and model.check_radius("r", np.float32(2.5)) == 2.5
    with pytest.raises(ValueError, match="rf must be a finite number of pixels > 0, got 0"):
        pipeline.check_radii(0.0, 2.0, (24, 32))
    with pytest.raises(ValueError, match="rf must be a finite number of pixels > 0, got 0"):
        synth.camera_for_radius(0.0)


def test_the_three_sensor_rig_is_the_core_s_and_the_reference_s():
    # one rig in the product (the core's Rig::ThreeSensor, model.Rig wraps it) against the oracle's own
    for rf, rb, weight in ((3.0, 5.0, 0.25), (0.0, 12.5, 1.0)):
        rig = model.Rig.three_sensor(rf, rb, weight).sensors
        assert rig == [tuple(map(float, s)) for s in reference.three_sensor_rig(rf, rb, weight)]
        assert rig[0] == (0.0, 0.0, weight) and rig[1] == (0.0, rb, 1.0) and rig[2] == (rf, 0.0, 1.0)
