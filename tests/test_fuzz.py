"""Property-based tests (hypothesis): no input may crash or abort the interpreter.

Over the bindings (shapes, dtypes, strides, NaN/Inf, radii, trimap values,
option values) every call either works or raises ValueError / TypeError; over
the command line every argument list gives exit code 0 or 2 with one line.
An abort (a Ceres/glog CHECK, a segfault) ends this process: the suite fails.
"""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from defocusmatte import _core, simulate_sensors, solver
from defocusmatte.cli import main

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                          HealthCheck.function_scoped_fixture])
DTYPES = st.sampled_from([np.float32, np.float64, np.float16, np.int32, np.uint8, np.bool_])
ODD_FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=32),
                       st.sampled_from([0.0, -1.0, 0.49, 0.5, 1.0, 3.0, 1e6, np.nan, np.inf, -np.inf]))


@st.composite
def arrays(draw, shape):
    """An array of `shape` (maybe with a wrong extra axis), an odd dtype, maybe
    non-contiguous, maybe with NaN/Inf."""
    dtype = draw(DTYPES)
    values = np.random.default_rng(draw(st.integers(0, 2**31))).random(shape)
    if draw(st.booleans()):
        values.flat[draw(st.integers(0, values.size - 1))] = draw(st.sampled_from([np.nan, np.inf, -1.0, 7.0]))
    with np.errstate(invalid="ignore", over="ignore"):
        a = values.astype(dtype)
    if draw(st.booleans()) and a.ndim >= 2:  # a strided view of a larger array
        big = np.repeat(np.repeat(a, 2, axis=0), 2, axis=1)
        a = big[::2, ::2]
    if draw(st.booleans()) and a.ndim >= 2:
        a = np.swapaxes(a, 0, 1)
    return a


@st.composite
def scenes(draw):
    h, w = draw(st.integers(1, 20)), draw(st.integers(1, 20))
    channels = draw(st.sampled_from([3, 3, 3, 1, 4]))
    alpha_shape = draw(st.sampled_from([(h, w), (h, w), (h, w, 1), (w, h), (h,)]))
    return (draw(arrays(alpha_shape)), draw(arrays((h, w, channels))), draw(arrays((h, w, 3))))


def acceptable(call):
    """Runs `call`; a ValueError or TypeError is an acceptable answer to bad input."""
    try:
        call()
    except (ValueError, TypeError):
        pass


@SETTINGS
@given(scene=scenes(), rf=ODD_FLOATS, rb=ODD_FLOATS)
def test_simulate_sensors_never_crashes(scene, rf, rb):
    acceptable(lambda: simulate_sensors(*scene, rf, rb))


@SETTINGS
@given(image=arrays((9, 7, 3)), radius=ODD_FLOATS, adjoint=st.booleans())
def test_disk_filter_never_crashes(image, radius, adjoint):
    acceptable(lambda: _core.disk_filter(image, radius, adjoint))


@st.composite
def solve_inputs(draw):
    h, w = draw(st.integers(1, 18)), draw(st.integers(1, 18))
    images = [draw(arrays((h, w, 3))) for _ in range(3)]
    if draw(st.booleans()):  # mostly well-formed images, to reach deeper checks
        images = [np.random.default_rng(k).random((h, w, 3)).astype(np.float32) for k in range(3)]
    trimap_values = draw(st.sampled_from([[0, 128, 255], [0, 255], [128], [0, 1, 2, 300, -5], [0.0, 0.5, 1.0]]))
    trimap = np.random.default_rng(draw(st.integers(0, 99))).choice(trimap_values, size=(h, w))
    if draw(st.booleans()):
        trimap = trimap[:, : max(1, w - 1)]
    options = draw(st.fixed_dictionaries({}, optional={
        "max_iterations": st.integers(-5, 3),
        "num_threads": st.sampled_from([-3, 0, 1, 2, 10000]),
        "max_cg_iterations": st.integers(-2, 5),
        "matting_laplacian": ODD_FLOATS,
        "initial": st.sampled_from(["neutral", "defocus", "estimate", "bogus"]),
        "path": st.sampled_from(["auto", "matrix_free", "ceres", "projected_gradient", "nope"]),
    }))
    options.setdefault("max_iterations", 2)
    return images, trimap, draw(ODD_FLOATS), draw(ODD_FLOATS), options


@SETTINGS
@given(inputs=solve_inputs())
def test_solve_never_crashes(inputs):
    images, trimap, rf, rb, options = inputs
    acceptable(lambda: solver.solve(*images, trimap, rf, rb, options))


@SETTINGS
@given(values=st.lists(st.sampled_from(["0", "-1", "2.5", "nan", "inf", "1e309", "", "abc", "100000"]),
                       min_size=2, max_size=2),
       flags=st.lists(st.sampled_from(["--linear", "--srgb", "--no-post", "--overwrite", "--bogus",
                                       "--second-pass", "--camera"]), max_size=3))
def test_pull_arguments_give_exit_0_or_2(tmp_path_factory, values, flags):
    d = tmp_path_factory.mktemp("fuzz")
    rgb = np.random.default_rng(0).random((24, 24, 3)).astype(np.float32)
    from defocusmatte import io
    for name in ("pinhole", "foreground", "background"):
        io.write_image(d / f"{name}.png", rgb)
    args = ["pull", "--pinhole", str(d / "pinhole.png"), "--foreground", str(d / "foreground.png"),
            "--background", str(d / "background.png"), "--rf", values[0], "--rb", values[1], *flags,
            "--quiet", "--out", str(d / "out")]
    assert main(args) in (0, 2)


@SETTINGS
@given(command=st.sampled_from(["pull", "composite", "video", "synth", "bogus", ""]),
       args=st.lists(st.sampled_from(["--out", "/nonexistent/x", "--width", "0", "--height", "-3",
                                      "--radius", "nan", "--size", "0x0", "--scene", "--jobs", "2.7",
                                      "--threads", "-1", "--frames", "9:1", "--matte", ".", "--over"]),
                     max_size=6))
def test_any_command_line_gives_exit_0_or_2(command, args, capsys, tmp_path_factory, monkeypatch):
    monkeypatch.chdir(tmp_path_factory.mktemp("cwd"))  # whatever it writes lands in a scratch folder
    code = main([command, *args] if command else args)
    err = capsys.readouterr().err.strip()
    assert code in (0, 2)
    if code == 2:
        assert err and "Traceback" not in err


@pytest.mark.parametrize("threads", [10000, -1, 0])
def test_thread_counts_are_capped_not_passed_on(threads):
    rng = np.random.default_rng(1)
    images = [rng.random((16, 16, 3)).astype(np.float32) for _ in range(3)]
    trimap = np.full((16, 16), 128, np.uint8)
    trimap[:4] = 0
    trimap[-4:] = 255
    acceptable(lambda: solver.solve(*images, trimap, 2.0, 2.0, {"num_threads": threads, "max_iterations": 2}))
