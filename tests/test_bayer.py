"""Raw Bayer input (issue 15): the mosaic, the demosaic, the paper's checkerboard artefact, the CLI."""
import json

import numpy as np
import pytest

from defocusmatte import bayer, metrics, pipeline, synth
from defocusmatte.cli import main

pytest.importorskip("colour_demosaicing")


def test_mosaic_keeps_each_sites_own_channel():
    rng = np.random.default_rng(0)
    image = rng.random((6, 8, 3))
    cell = {"R": 0, "G": 1, "B": 2}
    for pattern in bayer.PATTERNS:
        m = bayer.mosaic(image, pattern)
        for y in range(6):
            for x in range(8):
                assert m[y, x] == image[y, x, cell[pattern[2 * (y % 2) + x % 2]]], (pattern, y, x)


@pytest.mark.parametrize("pattern", bayer.PATTERNS)
def test_demosaic_keeps_the_recorded_values_and_recovers_a_smooth_image(pattern):
    ys, xs = np.mgrid[0:40, 0:48] / 48.0
    image = np.stack([0.2 + 0.5 * xs, 0.6 - 0.3 * ys, 0.3 + 0.2 * np.sin(3 * xs + 2 * ys)], axis=-1)
    m = bayer.mosaic(image, pattern).astype(np.float32)
    rgb = bayer.demosaic(m, pattern)
    assert rgb.shape == (40, 48, 3) and rgb.dtype == np.float32
    np.testing.assert_allclose(bayer.mosaic(rgb, pattern), m, atol=1e-6)  # recorded samples untouched
    inner = (slice(3, -3), slice(3, -3))
    assert np.abs(rgb[inner] - image[inner]).max() < 2e-3  # the 5x5 filters are exact on smooth ramps
    # and at the frame's edge (odd sizes too) err only as at a kink of the ramp, about two pixels' rise:
    # each edge site keeps its own colour (a mirror about the edge's outer side errs by up to 0.4 here)
    odd = image[:39, :47]
    for im in (image, odd):
        assert np.abs(bayer.demosaic(bayer.mosaic(im, pattern).astype(np.float32), pattern) - im).max() < 0.025


def test_demosaic_refuses_bad_input():
    with pytest.raises(ValueError, match="RGGB"):
        bayer.demosaic(np.zeros((8, 8), np.float32), "RGBG")
    with pytest.raises(ValueError, match="single-channel"):
        bayer.demosaic(np.zeros((8, 8, 3), np.float32), "RGGB")
    with pytest.raises(ValueError, match="finite"):
        bayer.demosaic(np.full((8, 8), np.nan, np.float32), "RGGB")
    with pytest.raises(ValueError, match="mosaic"):
        synth.DegradeOptions(mosaic=("RGGB", "", "XYZW"))


def _superpixel_demosaic(mosaic, pattern):
    """A fast demosaic that shifts red and blue by half a pixel: each 2x2 cell's own R, mean G and B
    fill the whole cell (the paper's first, faulty interpolation)."""
    h, w = mosaic.shape
    out = np.zeros((h, w, 3), np.float32)
    for channel, colour in enumerate("RGB"):
        mask = np.zeros((h, w), bool)
        for k, c in enumerate(pattern):
            if c == colour:
                mask[k // 2::2, k % 2::2] = True
        cells = (np.where(mask, mosaic, 0).reshape(h // 2, 2, w // 2, 2).sum(axis=(1, 3))
                 / mask.reshape(h // 2, 2, w // 2, 2).sum(axis=(1, 3)))
        out[..., channel] = np.repeat(np.repeat(cells, 2, 0), 2, 1)
    return out


def _checkerboard(alpha):
    """Mean |alpha (x) [[1, -1], [-1, 1]]|: the energy of a pixel-scale checkerboard."""
    return np.abs(alpha[:-1, :-1] - alpha[1:, :-1] - alpha[:-1, 1:] + alpha[1:, 1:]).mean()


def test_the_papers_checkerboard_artefact_comes_from_a_half_pixel_demosaic_and_malvar_avoids_it():
    # Paper §8.3: a demosaic that shifts red and blue by half a pixel, with the beam splitter mirroring
    # one sensor, shifts them oppositely in the two images and gives a checkerboard alpha.  Here the
    # background-focused sensor is mirrored left-right; each sensor records an RGGB mosaic in its own
    # grid; the images are demosaiced there and un-mirrored.  The pinhole's blur as the lens gives it: `pull`
    # measuring it from the images reads the superpixel rig's misfit as 2.1 px of blur, which hides most of
    # the checkerboard (SAD 2.53 -> 1.05, energy 0.118 -> 0.066; RGB 0.59 -> 0.40, Malvar 0.58 -> 0.53).
    # Measured (frame SAD /1000, raw checkerboard energy): RGB 0.59 / 0.067, Malvar 0.58 / 0.057,
    # superpixel 2.53 / 0.118 (truth 0.070).
    scene = synth.make_scene("hair", 72, 96, seed=1, background="texture")
    camera = synth.camera_for_radius(4.0)
    lens = {**camera.to_dict(), "pinhole_bg_radius_px": camera.pinhole_background_radius()}
    sensors = synth.render_thin_lens(scene, camera, seed=1)

    def raw_rig(demosaic):
        out = []
        for index, image in enumerate(sensors):
            flip = index == 2
            recorded = bayer.mosaic(np.ascontiguousarray(image[:, ::-1] if flip else image), "RGGB")
            rgb = demosaic(recorded.astype(np.float32), "RGGB")
            out.append(np.ascontiguousarray(rgb[:, ::-1] if flip else rgb))
        return out

    def solved(images):
        return pipeline.pull(*images, camera=lens, options=pipeline.PullOptions(post_process=False)).alpha

    rgb, malvar, shifted = (solved(images) for images in
                            (sensors, raw_rig(bayer.demosaic), raw_rig(_superpixel_demosaic)))
    sad = {name: metrics.sad(a, scene.alpha) for name, a in (("rgb", rgb), ("malvar", malvar),
                                                             ("shifted", shifted))}
    assert sad["shifted"] > 2.5 * sad["malvar"], sad
    assert sad["malvar"] < 1.3 * sad["rgb"], sad
    assert _checkerboard(shifted) > 1.4 * _checkerboard(malvar)
    assert _checkerboard(malvar) < 1.2 * _checkerboard(scene.alpha)


def _scene_args(folder):
    return ["--pinhole", str(folder / "pinhole.png"), "--foreground", str(folder / "foreground.png"),
            "--background", str(folder / "background.png")]


def test_cli_raw_mirrored_rig_synth_calibrate_pull(tmp_path):
    # synth writes single-channel mosaics of a rig whose background sensor is mirrored, camera.json
    # holding the pattern and the flip; pull --camera demosaics each sensor in its own grid before the
    # flip (the same matte as pulling the demosaiced images in Python, told they were); calibrate --bayer
    # records the pattern and finds the flip and the radii.
    from defocusmatte import calibrate, io
    assert main(["synth", "--scene", "hair", "--size", "96x72", "--rf", "4", "--mirror", "background:h",
                 "--bayer", "GRBG", "--quiet", "--out", str(tmp_path / "raw")]) == 0
    truth = json.loads((tmp_path / "raw" / "camera.json").read_text())
    assert truth["bayer"] == {"pinhole": "GRBG", "foreground": "GRBG", "background": "GRBG"}
    mosaics = [io.read_image(tmp_path / "raw" / f"{n}.png") for n in ("pinhole", "foreground", "background")]
    assert all(m.shape == (72, 96, 1) for m in mosaics)
    np.testing.assert_allclose(truth["align"]["background"], calibrate.mirror_matrix("h", 96, 72))

    assert main(["pull", *_scene_args(tmp_path / "raw"), "--camera", str(tmp_path / "raw" / "camera.json"),
                 "--out", str(tmp_path / "m"), "--quiet"]) == 0
    # (and the trimap allows for the demosaic's aliasing)
    told = pipeline.PullOptions(trimap=pipeline.trimap_module.TrimapOptions(demosaiced=True))
    expected = pipeline.pull(*(bayer.demosaic(m, "GRBG") for m in mosaics), camera=truth, options=told).alpha
    np.testing.assert_allclose(io.read_image(tmp_path / "m" / "alpha.png")[..., 0], expected, atol=2e-5)
    assert json.loads((tmp_path / "m" / "report.json").read_text())["command"]["bayer"]["pinhole"] == "GRBG"

    camera = tmp_path / "CAMERA.json"
    assert main(["calibrate", *_scene_args(tmp_path / "raw"), "--bayer", "GRBG", "--mirror", "background:h",
                 "--out", str(camera), "--quiet"]) == 0
    found = json.loads(camera.read_text())
    assert found["bayer"] == truth["bayer"]
    assert abs(found["rf_px"] / truth["rf_px"] - 1) < 0.06 and abs(found["rb_px"] / truth["rb_px"] - 1) < 0.06
    ys, xs = np.mgrid[0:72:4, 0:96:4]
    points = np.stack([xs.ravel(), ys.ravel(), np.ones(xs.size)])
    a, b = (np.array(m) @ points for m in (truth["align"]["background"], found["align"]["background"]))
    assert np.sqrt(((a[:2] / a[2] - b[:2] / b[2]) ** 2).sum(axis=0).mean()) < 0.2


def test_cli_bayer_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["synth", "--scene", "noise", "--size", "32x24", "--rf", "2", "--quiet",
                 "--bayer", "RGGB", "--out", str(tmp_path / "raw")]) == 0
    assert main(["synth", "--scene", "noise", "--size", "32x24", "--rf", "2", "--quiet",
                 "--out", str(tmp_path / "rgb")]) == 0
    capsys.readouterr()
    cases = [
        (["pull", *_scene_args(tmp_path / "raw"), "--rf", "2", "--rb", "2"], "--bayer PATTERN"),
        (["pull", *_scene_args(tmp_path / "rgb"), "--rf", "2", "--rb", "2", "--bayer", "RGGB"], "single-channel"),
        (["pull", *_scene_args(tmp_path / "raw"), "--rf", "2", "--rb", "2", "--bayer", "RGBG"], "Bayer pattern"),
        (["pull", *_scene_args(tmp_path / "raw"), "--rf", "2", "--rb", "2", "--bayer", "sky:RGGB"],
         "Bayer pattern"),
        (["synth", "--scene", "noise", "--bayer", "pinhole:RGGB", "--out", str(tmp_path / "x")], "bare pattern"),
    ]
    for argv, words in cases:
        assert main([*argv, "--out", str(tmp_path / "out")] if argv[0] == "pull" else argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert words in err and "\n" not in err, (argv, err)
        assert not (tmp_path / "out").exists()
    bad_camera = tmp_path / "bad.json"
    bad_camera.write_text(json.dumps({"rf_px": 2, "rb_px": 2, "bayer": {"pinhole": "XYZW"}}))
    assert main(["pull", *_scene_args(tmp_path / "raw"), "--camera", str(bad_camera), "--out",
                 str(tmp_path / "out")]) == 2
    assert "bayer" in capsys.readouterr().err


def test_cli_video_reads_raw_sequences_with_bayer(tmp_path, capsys):
    from defocusmatte import io
    clip = list(synth.render_clip(2, 48, 64, synth.camera_for_radius(3.0), seed=2, renderer="filter"))
    for k, name in enumerate(("pinhole", "foreground", "background")):
        for frame in clip:
            io.write_image(tmp_path / f"{name}_{frame.index:04d}.png", bayer.mosaic(frame.sensors[k], "BGGR"))
    streams = [a for name in ("pinhole", "foreground", "background")
               for a in (f"--{name}", str(tmp_path / f"{name}_%04d.png"))]
    common = ["video", *streams, "--rf", "3", "--rb", "3", "--preview", "none", "--quiet"]
    assert main([*common, "--bayer", "BGGR", "--out", str(tmp_path / "v")]) == 0
    report = json.loads((tmp_path / "v" / "report.json").read_text())
    assert report["frames"]["done"] == 2
    assert report["options"]["pull"]["trimap"]["demosaiced"] is True  # the trimap allows for aliasing
    capsys.readouterr()
    # an unknown pattern is refused in one line, before any work
    assert main([*common, "--bayer", "pinhole:RGGB", "--bayer", "XYZW", "--out", str(tmp_path / "w")]) == 2
    assert "Bayer pattern" in capsys.readouterr().err


def _weave(height, width, period, angle=0.3):
    """A two-tone weave (as the validation split's ``fine`` background) near the sampling limit."""
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    u, v = np.cos(angle) * xx + np.sin(angle) * yy, -np.sin(angle) * xx + np.cos(angle) * yy
    t = (0.5 + 0.5 * np.sin(2 * np.pi * u / period) * np.sin(2 * np.pi * v / period))[..., None]
    return (np.array([0.1, 0.2, 0.15]) * (1 - t) + np.array([0.6, 0.5, 0.7]) * t).astype(np.float32)


def test_the_trimap_allows_for_the_aliasing_a_demosaic_leaves_over_a_fine_weave():
    # A textured disc over a weave of period 3.2 px, a pinhole at f/8 (its background blur 1.2 px), each
    # sensor recorded as an RGGB mosaic and demosaiced.  The weave aliases in the background-focused
    # image, and I_B (x) p no longer predicts I_P over the background: every background pixel looks like
    # foreground structure and the trimap labels none of it background.  Told the sensors were
    # demosaiced, the cues allow for that error (estimated by re-demosaicing I_B at the other phases)
    # and most of the background is labelled again, none of it wrongly (measured: RGB 74 % of the true
    # background labelled, demosaiced 0 %, told 87 %).
    from defocusmatte.trimap import TrimapOptions, robust, trimap_from_defocus
    from defocusmatte.trimap.helpers import _blur, _disk, _sq

    scene = synth.make_scene("noise", 96, 128, seed=1, background="texture")
    scene.background = _weave(96, 128, 3.2)
    camera = synth.camera_for_radius(6.0, pinhole_fnumber=8.0)
    rng = np.random.default_rng(1)
    sensors = [np.clip(s + rng.normal(0.0, 0.003, s.shape), 0, 1).astype(np.float32)
               for s in synth.render_thin_lens(scene, camera, seed=1)]
    demosaiced = [bayer.demosaic(bayer.mosaic(s, "RGGB"), "RGGB") for s in sensors]
    rf, rb = pipeline.radii_from_camera(camera.to_dict())
    p = camera.pinhole_background_radius()
    background = scene.alpha < 0.001

    # the estimate against the true error a demosaic left in I_B (x) p
    truth = _blur(_sq(_disk(demosaiced[2].astype(np.float64) - sensors[2], p)), 2.0)
    estimate, _ = robust._aliasing_energy(demosaiced[2].astype(np.float64), p, 2.0, 2.0)
    assert 0.5 < estimate[background].mean() / truth[background].mean() < 1.5
    assert robust._aliasing_energy(sensors[2] * 0 + 0.3, p, 2.0, 2.0)[0].max() < 1e-10  # flat: no aliasing

    def labelled(images, demosaiced_flag):
        tri = trimap_from_defocus(*images, rf, rb, TrimapOptions(pinhole_bg_radius=p, demosaiced=demosaiced_flag))
        wrong = np.mean((tri == 0) & (scene.alpha > 0.001)) + np.mean((tri == 255) & (scene.alpha < 0.999))
        return float(np.mean(tri[background] == 0)), float(wrong)

    plain, told = labelled(demosaiced, False), labelled(demosaiced, True)
    assert plain[0] < 0.1, plain
    assert told[0] > 0.6 and told[1] < 0.005, told
