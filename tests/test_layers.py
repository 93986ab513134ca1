"""refocus and layer filters (paper §9) against the filter model and NumPy."""
import subprocess
import sys

import numpy as np
import pytest

from defocusmatte import io, layers, reference, simulate_sensors, synth
from defocusmatte.cli import main

H, W = 36, 44


@pytest.fixture(scope="module")
def truth():
    s = synth.noise_scene(H, W, seed=11)
    return s.alpha.astype(np.float32), s.foreground.astype(np.float32), s.background.astype(np.float32)


def test_refocus_with_the_captured_radii_gives_the_captured_images(truth):
    pinhole, fg_focused, bg_focused = simulate_sensors(*truth, 3.0, 2.5)
    np.testing.assert_allclose(layers.refocus(truth, 0, 0), pinhole, atol=1e-4)
    np.testing.assert_allclose(layers.refocus(truth, 0, 2.5), fg_focused, atol=1e-4)
    np.testing.assert_allclose(layers.refocus(truth, 3.0, 0), bg_focused, atol=1e-4)


def test_refocus_matches_the_numpy_reference_for_any_blurs(truth):
    for rf, rb in ((1.5, 4.0), (5.0, 0.7)):
        want = reference.composite(*truth, [(rf, rb, 1.0)])[0]
        np.testing.assert_allclose(layers.refocus(truth, rf, rb), want, atol=2e-4)


def test_refocus_shift_moves_the_foreground_over_the_recovered_background(truth):
    alpha, fg, bg = truth
    moved = layers.refocus(truth, 0, 0, shift=(3, -2))
    a = np.zeros_like(alpha)
    f = np.zeros_like(fg)
    a[:-2, 3:] = alpha[2:, :-3]
    f[:-2, 3:] = fg[2:, :-3]
    want = a[..., None] * f + (1 - a[..., None]) * bg
    np.testing.assert_allclose(moved[4:-4, 6:-6], want[4:-4, 6:-6], atol=1e-4)
    twice = layers.refocus(truth, 0, 0, zoom=2.0)
    assert not np.allclose(twice, layers.refocus(truth, 0, 0))


def test_refocus_refuses_bad_radii(truth):
    for rf in (-1, float("nan"), 1e6):
        with pytest.raises(ValueError):
            layers.refocus(truth, rf, 0)


def test_desaturate_background_greys_it_and_leaves_opaque_foreground(truth):
    alpha, fg, bg = truth
    out = layers.filtered_composite(alpha, fg, bg, bg_filters=["desaturate"])
    luma = bg @ np.array([0.2126, 0.7152, 0.0722], np.float32)
    clear, opaque = alpha == 0, alpha == 1
    assert clear.any() and opaque.any()
    np.testing.assert_allclose(out[clear], np.repeat(luma[clear][:, None], 3, axis=1), atol=1e-5)
    np.testing.assert_allclose(out[opaque], fg[opaque], atol=1e-6)


def test_hue_gain_and_blur_filters_against_numpy(truth):
    red = np.zeros((4, 4, 3), np.float32)
    red[..., 0] = 1.0
    _, green = layers.apply_filters(None, red, ["hue:120"])
    np.testing.assert_allclose(green, np.broadcast_to([0, 1, 0], green.shape), atol=1e-6)
    _, same = layers.apply_filters(None, red, ["hue:360"])
    np.testing.assert_allclose(same, red, atol=1e-6)
    alpha, fg, bg = truth
    _, doubled = layers.apply_filters(alpha, fg, ["gain:2"])
    np.testing.assert_allclose(doubled, 2 * fg, atol=1e-6)
    _, blurred = layers.apply_filters(None, bg, ["blur:3"])
    np.testing.assert_allclose(blurred, reference.convolve(bg, 3.0), atol=1e-5)
    # the foreground blurs as a premultiplied layer: no dark halo where alpha falls to 0
    a2, f2 = layers.apply_filters(alpha, fg, ["blur:2"])
    np.testing.assert_allclose(a2, reference.convolve(alpha[..., None], 2.0)[..., 0], atol=1e-5)
    premultiplied = reference.convolve(alpha[..., None] * fg, 2.0)
    inside = a2 > 1e-3
    np.testing.assert_allclose((a2[..., None] * f2)[inside], premultiplied[inside], atol=1e-5)


@pytest.mark.parametrize("text", ["blur", "hue:x", "gain:-1", "sharpen", "desaturate:3", "blur:1e9"])
def test_bad_filters_are_refused(text):
    with pytest.raises(ValueError):
        layers.parse_filter(text)


def write_matte(folder, alpha, fg, bg):
    folder.mkdir()
    io.write_image(folder / "alpha.png", alpha)
    io.write_image(folder / "foreground.png", fg)
    io.write_image(folder / "background.png", bg)


def test_refocus_and_filtered_composite_through_the_cli(truth, tmp_path, capsys):
    matte = tmp_path / "matte"
    write_matte(matte, *truth)
    layers_read = (io.read_grey(matte / "alpha.png"), io.read_rgb(matte / "foreground.png", encoding="linear"),
                   io.read_rgb(matte / "background.png", encoding="linear"))
    out = tmp_path / "r.png"
    assert main(["refocus", "--matte", str(matte), "--rf", "2", "--rb", "5", "--linear", "--quiet",
                 "--out", str(out)]) == 0
    np.testing.assert_allclose(io.read_image(out), layers.refocus(layers_read, 2, 5), atol=2e-4)
    assert main(["refocus", "--matte", str(matte), "--rf", "2", "--rb", "5", "--out", str(out)]) == 2
    assert "--overwrite" in capsys.readouterr().err
    comp = tmp_path / "c.png"
    assert main(["composite", "--matte", str(matte), "--bg-filter", "desaturate", "--fg-filter", "gain:0.5",
                 "--linear", "--quiet", "--out", str(comp)]) == 0
    want = layers.filtered_composite(*layers_read, ["gain:0.5"], ["desaturate"])
    np.testing.assert_allclose(io.read_image(comp), want, atol=2e-4)
    assert main(["composite", "--matte", str(matte), "--bg-filter", "sharpen", "--out", str(comp)]) == 2
    assert "unknown filter" in capsys.readouterr().err


def test_refocus_answers_help_through_the_entry_point():
    result = subprocess.run([sys.executable, "-m", "defocusmatte.cli", "refocus", "--help"], capture_output=True)
    assert result.returncode == 0 and b"--shift" in result.stdout


def test_keyframes_interpolate_and_hold():
    k = layers.parse_keyframes("0:2,30:12")
    assert (k(-5), k(0), k(15), k(30), k(99)) == (2.0, 2.0, 7.0, 12.0, 12.0)
    assert layers.parse_keyframes("6.5") == 6.5
    for bad in ("30:1,0:2", "0:x", "-1", "0:-2", "a"):
        with pytest.raises(ValueError):
            layers.parse_keyframes(bad)


def test_refocus_a_video_folder_with_a_focus_pull(truth, tmp_path):
    alpha, fg, bg = truth
    video_out = tmp_path / "video"
    for kind, data in (("alpha", alpha), ("foreground", fg), ("background", bg)):
        (video_out / kind).mkdir(parents=True)
        for n in (0, 1, 2):
            io.write_image(video_out / kind / f"{kind}_{n:04d}.png", data)
    out = tmp_path / "focus_pull"
    assert main(["refocus", "--matte", str(video_out), "--rf", "0", "--rb", "0:0,2:4", "--linear", "--quiet",
                 "--out", str(out)]) == 0
    read = (io.read_grey(video_out / "alpha" / "alpha_0000.png"),
            io.read_rgb(video_out / "foreground" / "foreground_0000.png", encoding="linear"),
            io.read_rgb(video_out / "background" / "background_0000.png", encoding="linear"))
    for n, rb in ((0, 0.0), (1, 2.0), (2, 4.0)):
        np.testing.assert_allclose(io.read_image(out / f"refocus_{n:04d}.png"), layers.refocus(read, 0, rb),
                                   atol=2e-4)
    single = tmp_path / "single"
    write_matte(single, *truth)
    assert main(["refocus", "--matte", str(single), "--rf", "0", "--rb", "0:0,2:4", "--out",
                 str(tmp_path / "x.png")]) == 2
