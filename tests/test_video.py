"""defocusmatte.video (its Dask cluster executor included): streams in, matte sequences out.

All on one tiny synthetic clip (6 frames, 64 x 48, the filter renderer, a
hair foreground moving 3 px per frame over a static textured background),
written as 16-bit PNG sequences and as a lossless 8-bit video (FFV1 .avi),
with few solver iterations.
"""
from __future__ import annotations

import json
import os
import signal

import cv2
import numpy as np
import pytest

from defocusmatte import calibrate, io, metrics, pipeline, solver, synth, video
from defocusmatte import trimap as trimap_module
from defocusmatte.cli import main

N_FRAMES = 6
HEIGHT, WIDTH = 48, 64
RADIUS = 4.0
SOLVE = {"max_iterations": 5}
NAMES = ("pinhole", "foreground", "background")


# ----------------------------------------------------------------------------
# fixtures


@pytest.fixture(scope="module")
def camera():
    return synth.camera_for_radius(RADIUS)


@pytest.fixture(scope="module")
def radii(camera):
    return camera.radii()


@pytest.fixture(scope="module")
def clip(camera):
    return list(synth.render_clip(N_FRAMES, HEIGHT, WIDTH, camera, seed=3, renderer="filter",
                                  fg_velocity_px=(3.0, 0.0), fg_rotation_deg=0.5, bg_velocity_px=(0.0, 0.0)))


def write_sequences(folder, clip, *, sizes=None, lengths=None):
    """16-bit PNG sequences NAME_%04d.png; sizes/lengths override per stream."""
    folder.mkdir(parents=True, exist_ok=True)
    for k, name in enumerate(NAMES):
        n = (lengths or {}).get(name, len(clip))
        for frame in clip[:n]:
            image = frame.sensors[k]
            if sizes and name in sizes:
                image = cv2.resize(image, sizes[name], interpolation=cv2.INTER_AREA)
            io.write_image(folder / f"{name}_{frame.index:04d}.png", image, bits=16)
    return [str(folder / f"{name}_%04d.png") for name in NAMES]


@pytest.fixture(scope="module")
def sequences(tmp_path_factory, clip):
    return write_sequences(tmp_path_factory.mktemp("seq"), clip)


def srgb8(linear):
    return io.linear_to_srgb8(linear)


@pytest.fixture(scope="module")
def videos(tmp_path_factory, clip):
    folder = tmp_path_factory.mktemp("avi")
    paths = []
    for k, name in enumerate(NAMES):
        path = folder / f"{name}.avi"
        writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 12.0, (WIDTH, HEIGHT))
        assert writer.isOpened()
        for frame in clip:
            writer.write(np.ascontiguousarray(srgb8(frame.sensors[k])[..., ::-1]))
        writer.release()
        paths.append(str(path))
    return paths


def options(**kw):
    temporal = kw.pop("temporal", None) or video.TemporalOptions()
    return video.VideoOptions(pull=pipeline.PullOptions(solve=dict(SOLVE)), temporal=temporal, quiet=True,
                              **kw)


def mean_sad(result, clip):
    return float(np.mean([metrics.sad(result.read_alpha(n), clip[n].scene.alpha) for n in result.numbers]))


@pytest.fixture(scope="module")
def baseline(tmp_path_factory, sequences, radii):
    """The default run (frames independent, one process, one solver thread)."""
    return video.pull_video(*sequences, tmp_path_factory.mktemp("base") / "out", rf=radii[0], rb=radii[1],
                            options=options(threads=1))


# ----------------------------------------------------------------------------
# streams


def test_image_sequences_read_back(sequences, clip):
    c = video.open_streams(*sequences)
    try:
        assert c.numbers == list(range(N_FRAMES))
        assert c.size == (WIDTH, HEIGHT)
        for position in (0, 3):
            for k in range(3):
                assert np.allclose(c.read(position)[k], clip[position].sensors[k], atol=2e-5)
        assert c.refs(2)[0].endswith("pinhole_0002.png")
    finally:
        c.close()


def test_video_files_read_back_as_linear_rgb(videos, clip):
    lut = io.srgb8_to_linear(np.arange(256))
    c = video.open_streams(*videos)
    try:
        assert c.numbers == list(range(N_FRAMES)) and c.size == (WIDTH, HEIGHT)
        assert c.fps == pytest.approx(12.0)
        for position in (4, 1, 5):  # backwards too: the file is reopened
            for k in range(3):
                expected = lut[srgb8(clip[position].sensors[k])]  # RGB order, sRGB-decoded
                assert np.allclose(c.read(position)[k], expected, atol=1e-6)
        assert c.refs(0)[0] is not None and not isinstance(c.refs(0)[0], str)  # frames of a video are arrays
    finally:
        c.close()


def test_linear_encoding_of_video_frames(videos, clip):
    stream = video.open_stream(videos[0], encoding="linear")
    try:
        assert np.allclose(stream.read(0), srgb8(clip[0].sensors[0]) / 255.0, atol=1e-6)
    finally:
        stream.close()


@pytest.mark.parametrize("text, expected", [("2:4", (2, 4)), ("3:", (3, None)), (":2", (None, 2)),
                                            ("5", (5, 6)), (":", (None, None)), (None, (None, None))])
def test_parse_frame_range(text, expected):
    assert video.parse_frame_range(text) == expected


@pytest.mark.parametrize("text", ["a:b", "4:2", "3:3", "1:2:3", "", "-1:3"])
def test_parse_frame_range_rejects(text):
    with pytest.raises(ValueError):
        video.parse_frame_range(text)


def test_frame_range_selects_frames(sequences, videos):
    for streams in (sequences, videos):
        for text, numbers in (("2:4", [2, 3]), ("4:", [4, 5]), (":1", [0]), ("0:100", list(range(6)))):
            c = video.open_streams(*streams, frames=text)
            assert c.numbers == numbers
            c.close()
        with pytest.raises(ValueError, match="selects no frame"):
            video.open_streams(*streams, frames="10:12")


def test_streams_that_differ_in_size_are_refused(tmp_path, clip):
    paths = write_sequences(tmp_path, clip, sizes={"foreground": (32, 24)})
    with pytest.raises(ValueError) as e:
        video.open_streams(*paths)
    message = str(e.value)
    assert "foreground" in message and "32x24" in message and "64x48" in message


def test_streams_that_differ_in_length_are_refused(tmp_path, clip, videos):
    paths = write_sequences(tmp_path, clip, lengths={"background": 5})
    with pytest.raises(ValueError) as e:
        video.open_streams(*paths)
    message = str(e.value)
    assert "background" in message and "5 frames" in message and "6" in message
    # a video against a shorter sequence
    with pytest.raises(ValueError, match="background stream has 5 frames"):
        video.open_streams(videos[0], videos[1], paths[2])


def test_missing_streams_and_bad_patterns(tmp_path, sequences):
    with pytest.raises(ValueError, match="foreground stream not found"):
        video.open_streams(sequences[0], str(tmp_path / "nope.mp4"), sequences[2])
    with pytest.raises(ValueError, match="no file matches"):
        video.open_streams(str(tmp_path / "x_%04d.png"), *sequences[1:])
    with pytest.raises(ValueError, match="exactly one"):
        video.open_stream(str(tmp_path / "x_%04d_%d.png"))


# ----------------------------------------------------------------------------
# a run end to end


def test_run_writes_every_frame_report_and_preview(baseline, clip):
    out = baseline.out
    assert baseline.status == "complete" and baseline.computed == list(range(N_FRAMES))
    for n in range(N_FRAMES):
        assert video.frame_done(out, n)
        paths = video.frame_paths(out, n)
        assert io.read_image(paths["rgba"]).shape == (HEIGHT, WIDTH, 4)
        trimap = cv2.imread(str(paths["trimap"]), cv2.IMREAD_UNCHANGED)
        assert set(np.unique(trimap)) <= {0, 128, 255}
        sigma = cv2.imread(str(paths["alpha_sigma"]), cv2.IMREAD_UNCHANGED)
        assert sigma.dtype == np.uint16 and sigma.shape == (HEIGHT, WIDTH)
        assert np.all(sigma[trimap != 128] == 0)
    assert not (out / video.STAGING).exists()
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "complete" and report["frames"]["computed"] == N_FRAMES
    assert report["frames_per_minute"] > 0 and report["seconds_per_frame"] > 0
    assert len(report["per_frame"]) == N_FRAMES
    assert all(p["iterations"] <= SOLVE["max_iterations"] for p in report["per_frame"])
    assert set(report["termination"]) == {str(n) for n in range(N_FRAMES)}
    assert report["options"]["pull"]["solve"]["max_iterations"] == 5
    cap = cv2.VideoCapture(str(baseline.preview))
    assert baseline.preview.name == "preview.mp4" and cap.isOpened()
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == N_FRAMES
    assert int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)) == 2 * WIDTH  # pinhole | matte
    cap.release()
    # the matte is close to the truth: well under a quarter of the error of an empty matte
    empty = float(np.mean([metrics.sad(np.zeros((HEIGHT, WIDTH)), f.scene.alpha) for f in clip]))
    assert mean_sad(baseline, clip) < 0.25 * empty  # measured 0.21 against 1.10 (0.19)


def test_a_frame_is_exactly_a_single_pull(baseline, sequences, radii):
    images = [io.read_rgb(pattern % 2) for pattern in sequences]
    one = pipeline.pull(*images, rf=radii[0], rb=radii[1],
                        options=pipeline.PullOptions(solve={**video.VIDEO_SOLVE, **SOLVE, "num_threads": 1}))
    assert np.allclose(baseline.read_alpha(2), one.alpha, atol=1.0 / 65535)
    # the video preset is applied (the solve stops on looser tolerances than a pull's)
    plain = pipeline.pull(*images, rf=radii[0], rb=radii[1],
                          options=pipeline.PullOptions(solve={**SOLVE, "num_threads": 1}))
    assert not np.array_equal(plain.raw_alpha, one.raw_alpha)


def test_the_pinhole_blur_is_measured_once_per_clip_and_every_frame_takes_it(sequences, tmp_path, radii,
                                                                             monkeypatch):
    # (pipeline.measured_pinhole_blur on the clip's first frame, as the paper calibrates once per rig set-up;
    # here stubbed to a blur the frames would not find themselves, to see where it goes)
    calls = []

    def measured(images, rb, given, registration=None):
        calls.append(given)
        return 0.8, {"given_px": given, "measured_px": 0.8, "gain": 9.0, "taken": "measured"}

    monkeypatch.setattr(pipeline, "measured_pinhole_blur", measured)
    result = video.pull_video(*sequences, tmp_path / "out", rf=radii[0], rb=radii[1], frames="0:3",
                              options=options(threads=1))
    assert calls == [0.0] and result.report["pinhole_blur"]["taken"] == "measured"
    assert result.report["camera"]["pinhole_bg_radius_px"] == 0.8
    assert all(frame["pinhole_blur"] is None for frame in result.frames)  # the clip's camera gives it
    images = [io.read_rgb(pattern % 1) for pattern in sequences]
    one = pipeline.pull(*images, camera={"rf_px": radii[0], "rb_px": radii[1], "pinhole_bg_radius_px": 0.8},
                        options=pipeline.PullOptions(solve={**video.VIDEO_SOLVE, **SOLVE, "num_threads": 1}))
    assert np.allclose(result.read_alpha(1), one.alpha, atol=1.0 / 65535)
    monkeypatch.undo()
    alone = pipeline.pull(*images, rf=radii[0], rb=radii[1],
                          options=pipeline.PullOptions(solve={**video.VIDEO_SOLVE, **SOLVE, "num_threads": 1}))
    assert not np.array_equal(alone.raw_alpha, one.raw_alpha)  # (0.8 px is not what the frame's own pull takes)


def test_video_input_range_and_exr(videos, tmp_path, radii):
    result = video.pull_video(*videos, tmp_path / "out", rf=radii[0], rb=radii[1], frames="1:3",
                              options=options(format="exr", preview="composite"))
    assert result.numbers == [1, 2] and result.status == "complete"
    paths = result.paths(1)
    assert paths["alpha"].name == "alpha_0001.exr" and paths["alpha"].is_file()
    assert io.read_image(paths["alpha"]).dtype == np.float32
    assert not video.frame_done(tmp_path / "out", 0, "exr") and not video.frame_done(tmp_path / "out", 3, "exr")
    cap = cv2.VideoCapture(str(result.preview))
    assert cap.get(cv2.CAP_PROP_FPS) == pytest.approx(12.0)  # the input video's rate
    assert int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)) == WIDTH  # a composite, not a side-by-side
    cap.release()


def test_layer_filters_write_the_filtered_composite_of_every_frame(sequences, tmp_path, radii):
    """OUT/filtered/ holds each frame's layers through the filters, composited: checked against a NumPy
    computation on the frame's own written layers (desaturated background, foreground gain 0.5)."""
    out = tmp_path / "out"
    result = video.pull_video(*sequences, out, rf=radii[0], rb=radii[1], frames="1:3",
                              options=options(fg_filters=("gain:0.5",), bg_filters=("desaturate",),
                                              preview="composite"))
    assert result.report["options"]["filters"] == {"foreground": ["gain:0.5"], "background": ["desaturate"]}
    luma = np.array([0.2126, 0.7152, 0.0722], np.float32)
    for n in (1, 2):
        paths = video.frame_paths(out, n)
        alpha = io.read_grey(paths["alpha"], encoding="linear")[..., None]
        fg = io.read_rgb(paths["foreground"], encoding="linear")
        grey = np.repeat((io.read_rgb(paths["background"], encoding="linear") @ luma)[..., None], 3, axis=2)
        expected = alpha * (0.5 * fg) + (1 - alpha) * grey
        filtered = io.read_rgb(out / "filtered" / f"filtered_{n:04d}.png", encoding="linear")
        assert np.abs(filtered - expected).max() < 2e-4  # 16-bit quantisation
        background = alpha[..., 0] == 0
        assert background.any() and np.ptp(filtered[background], axis=1).max() < 2e-4  # grey there
    assert sorted(p.name for p in (out / "filtered").iterdir()) == ["filtered_0001.png", "filtered_0002.png"]
    plain = video.pull_video(*sequences, tmp_path / "plain", rf=radii[0], rb=radii[1], frames="1:2",
                             options=options())
    assert not (plain.out / "filtered").exists()
    with pytest.raises(ValueError, match="unknown filter"):
        video.pull_video(*sequences, tmp_path / "bad", rf=radii[0], rb=radii[1], options=options(
            bg_filters=("sepia",)))


def test_a_clip_without_lens_information_is_calibrated_on_its_first_frame(sequences, tmp_path, clip):
    from defocusmatte import calibrate
    result = video.pull_video(*sequences, tmp_path / "out", frames="2:4", options=options())
    measured = calibrate.calibrate(*clip[2].sensors, align=False)  # (video measures the radii, registers nothing)
    # (the clip's files are 16-bit: the same estimate to rounding)
    assert result.report["camera"]["rf_px"] == pytest.approx(measured["rf_px"], rel=1e-3)
    assert "fit" in result.report["camera"] and result.report["rf_px"] == result.report["camera"]["rf_px"]
    assert result.report["rb_px"] == pytest.approx(measured["rb_px"], rel=1e-3)
    assert measured["rf_px"] == pytest.approx(RADIUS, rel=0.05)  # measured 1.7 %


def misaligned_sequences(folder, mirrored=False):
    """(the camera, 16-bit PNG sequences of `misaligned_frames`)."""
    camera, frames = misaligned_frames(mirrored)
    return camera, write_sequences(folder, frames)


def misaligned_frames(mirrored=False):
    """(the camera, a 2-frame filter-model clip at r = 4) whose focused sensors are shifted, rotated and
    scaled as issue 15's faults are (the registration must undo several px); with `mirrored`, instead only
    the background-focused sensor's images mirrored left-right."""
    camera = synth.camera_for_radius(4.0)
    frames = list(synth.render_clip(2, 120, 160, camera, seed=4, renderer="filter"))
    matrices = [cv2.getRotationMatrix2D((79.5, 59.5), degrees, scale) for degrees, scale in ((2.0, 1.015),
                                                                                           (-3.0, 0.985))]
    for matrix, shift in zip(matrices, ((5.0, -3.0), (-7.5, 4.0))):
        matrix[:, 2] += shift
    for frame in frames:
        if mirrored:
            frame.sensors = (*frame.sensors[:2], np.ascontiguousarray(frame.sensors[2][:, ::-1]))
            continue
        frame.sensors = (frame.sensors[0],) + tuple(
            cv2.warpAffine(image, matrix, (160, 120), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
            for image, matrix in zip(frame.sensors[1:], matrices))
    return camera, frames


def test_a_misaligned_clip_without_lens_information_is_calibrated_as_registered(tmp_path):
    # With PullOptions.align the clip is registered once, on the frame its radii are measured on (as `pull`
    # measures them, after its registration), and every frame applies that registration: on the misaligned
    # sensors themselves the filter model's relations do not hold (measured here, r_F / r_B: 17.1 / 16.8 px
    # on the misaligned frame against 4.00 / 3.98; registered 4.02 / 3.86).
    import dataclasses

    camera, streams = misaligned_sequences(tmp_path / "seq")
    aligned = options()
    aligned.pull = dataclasses.replace(aligned.pull, align=True)
    result = video.pull_video(*streams, tmp_path / "out", options=aligned)
    rf, rb = camera.radii()
    assert result.report["rf_px"] == pytest.approx(rf, rel=0.05) and result.report["rb_px"] == pytest.approx(rb, rel=0.05)
    registration = {k: result.report["camera"][k] for k in ("align", "colour")}
    assert [frame["registration"] for frame in result.frames] == [registration, registration]
    # the radii given: the clip's first frame registers it all the same
    given = video.pull_video(*streams, tmp_path / "given", rf=rf, rb=rb, options=aligned)
    once = {k: given.report["camera"][k] for k in ("align", "colour")}
    assert [frame["registration"] for frame in given.frames] == [once, once]
    for name in ("foreground", "background"):  # (registered with the given radii' blur: the same to 1e-3)
        assert np.allclose(once["align"][name], registration["align"][name], atol=1e-3)
    # a mirror alone (no registration): the radii are measured on the flipped sensor, as pull measures them
    # (measured: r_F 18.2 px on the sensor as recorded)
    camera, streams = misaligned_sequences(tmp_path / "mirrored", mirrored=True)
    flipped = options()
    flipped.pull = dataclasses.replace(flipped.pull, mirror={"background": "h"})
    result = video.pull_video(*streams, tmp_path / "out-mirrored", frames="0:1", options=flipped)
    assert result.report["rf_px"] == pytest.approx(rf, rel=0.05) and result.report["rb_px"] == pytest.approx(rb, rel=0.05)


def test_a_registered_clips_neighbour_sees_the_background_its_own_pull_would_label():
    # The temporal background fill reads a neighbour frame's definite background from its automatic trimap
    # (when it has no solved matte yet); in a registered clip that trimap must be the one `pull` makes of the
    # frame, on the sensors through the clip's registration.  On the sensors as recorded the cues compare
    # misaligned images (measured: 37 % of the frame called background, 4,304 of those pixels foreground;
    # registered: 15 %, 1 such pixel).
    camera, frames = misaligned_frames()
    rf, rb = camera.radii()
    sensors, truth = frames[1].sensors, frames[1].scene.alpha
    registration = calibrate.register(*sensors, radius=max(rf, rb))
    registered_camera = {**camera.to_dict(), **registration}
    trimap_options = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, registered_camera))
    seen = video.background_seen(sensors, rf, rb, trimap_options, camera=registered_camera)
    pulled = pipeline.pull(*sensors, camera=registered_camera)
    assert np.array_equal(seen, pulled.trimap == trimap_module.BACKGROUND)
    assert seen.sum() > 0.1 * seen.size and np.sum(seen & (truth > 0.5)) <= 0.001 * seen.sum()
    as_recorded = video.background_seen(sensors, rf, rb, trimap_options)
    assert np.sum(as_recorded & (truth > 0.5)) > 1000
    # a mirrored sensor (PullOptions.mirror, no registration): flipped as pull flips it (measured: 24 % of the
    # frame seen as background, none of it foreground; unflipped, none at all)
    camera, frames = misaligned_frames(mirrored=True)
    sensors = frames[1].sensors
    mirror = {"background": "h"}
    seen = video.background_seen(sensors, rf, rb, trimap_options, camera=camera.to_dict(), mirror=mirror)
    pulled = pipeline.pull(*sensors, camera=camera.to_dict(), options=pipeline.PullOptions(mirror=mirror))
    assert np.array_equal(seen, pulled.trimap == trimap_module.BACKGROUND) and seen.sum() > 0.1 * seen.size


def test_cli_video_align_registers_a_misaligned_clip(tmp_path, capsys):
    camera, streams = misaligned_sequences(tmp_path / "seq")
    out = tmp_path / "out"
    code = main(["video", *streams_args(streams), "--align", "--out", str(out), "--frames", "0:1", "--quiet",
                 "--preview", "none"])
    assert code == 0 and capsys.readouterr().err == ""
    report = json.loads((out / "report.json").read_text())
    assert report["rf_px"] == pytest.approx(camera.radii()[0], rel=0.05)  # 17.1 px without --align


def test_recalibrate_every_n_frames_follows_a_change_of_focus(tmp_path):
    # frames 0-3 at one depth of background, 4-5 at another (a refocus mid-clip): re-checked every 2 frames,
    # the radii change from frame 4 on, and the checks at frame 2 keep the first calibration
    import dataclasses
    # (96 x 128: the estimates scatter by about 3 % from frame to frame at r = 3, measured)
    near, far = synth.camera_for_radius(3.0), synth.camera_for_radius(6.0)
    frames = list(synth.render_clip(4, 96, 128, near, seed=4, renderer="filter"))
    frames += [dataclasses.replace(f, index=f.index + 4) for f in
               synth.render_clip(2, 96, 128, far, seed=5, renderer="filter")]
    streams = write_sequences(tmp_path / "seq", frames)
    result = video.pull_video(*streams, tmp_path / "out", options=options(recalibrate_every=2))
    calibrations = result.report["calibrations"]
    assert [c["frame"] for c in calibrations] == [0, 4] and calibrations[0]["checked"] == [2]
    assert calibrations[0]["rb_px"] == pytest.approx(near.radii()[1], rel=0.05)
    assert calibrations[1]["rb_px"] == pytest.approx(far.radii()[1], rel=0.15)  # measured 8 % (a small frame)
    assert result.report["rb_px"] == calibrations[0]["rb_px"]  # the clip's first calibration, as before
    once = video.pull_video(*streams, tmp_path / "once", options=options())
    assert "calibrations" not in once.report
    # each frame is pulled with its stretch's radii (its own report says which)
    for report in result.frames:
        used = calibrations[1] if report["frame"] >= 4 else calibrations[0]
        assert report["rb_px"] == pytest.approx(used["rb_px"], abs=1e-4), report["frame"]
    assert all(r["rb_px"] == pytest.approx(calibrations[0]["rb_px"], abs=1e-4) for r in once.frames)
    with pytest.raises(ValueError, match="recalibrate_every"):
        video.pull_video(*streams, tmp_path / "x", rf=3, rb=3, options=options(recalibrate_every=2))
    with pytest.raises(ValueError, match="recalibrate_every"):
        options(recalibrate_every=0).check()


def test_raw_bayer_sequences_are_demosaiced_in_the_main_process_and_in_workers(clip, tmp_path, radii):
    # single-channel mosaic sequences: each frame is exactly a pull of the demosaiced files, whether the
    # main process reads them (one job) or the workers do (two jobs, paths shipped)
    from defocusmatte import bayer
    folder = tmp_path / "raw"
    folder.mkdir()
    for k, name in enumerate(NAMES):
        for frame in clip[:3]:
            io.write_image(folder / f"{name}_{frame.index:04d}.png", bayer.mosaic(frame.sensors[k], "GBRG"), bits=16)
    streams = [str(folder / f"{name}_%04d.png") for name in NAMES]
    raw = {name: "GBRG" for name in NAMES}
    one = video.pull_video(*streams, tmp_path / "one", rf=radii[0], rb=radii[1],
                           options=options(threads=1, bayer=raw))
    two = video.pull_video(*streams, tmp_path / "two", rf=radii[0], rb=radii[1],
                           options=options(threads=1, jobs=2, bayer=raw))
    images = [bayer.read_mosaic(pattern % 1, "GBRG") for pattern in streams]
    # (the trimap told the sensors were demosaiced, as video --bayer tells it)
    told = pipeline.trimap_module.TrimapOptions(demosaiced=True)
    single = pipeline.pull(*images, rf=radii[0], rb=radii[1],
                           options=pipeline.PullOptions(solve={**video.VIDEO_SOLVE, **SOLVE, "num_threads": 1},
                                                        trimap=told))
    for result in (one, two):
        assert np.allclose(result.read_alpha(1), single.alpha, atol=1.0 / 65535)
    # the camera file's bayer key does the same; grey files without it are grey; bad input is refused
    camera = {"rf_px": radii[0], "rb_px": radii[1], "bayer": raw}
    again = video.pull_video(*streams, tmp_path / "cam", camera=camera, frames="1:2", options=options(threads=1))
    assert np.allclose(again.read_alpha(1), single.alpha, atol=1.0 / 65535)
    with pytest.raises(ValueError, match="image sequence"):
        video.open_stream([clip[0].sensors[0]], bayer="GBRG")
    with pytest.raises(ValueError, match="single-channel"):
        video.pull_video(*write_sequences(tmp_path / "rgb", clip[:2]), tmp_path / "x", rf=radii[0], rb=radii[1],
                         options=options(bayer={"pinhole": "RGGB"}))
    with pytest.raises(ValueError, match="pattern"):
        options(bayer={"pinhole": "RGBG"}).check()


def test_resume_skips_frames_that_are_done(sequences, tmp_path, radii):
    out = tmp_path / "out"
    first = video.pull_video(*sequences, out, rf=radii[0], rb=radii[1], frames="0:3", options=options())
    assert first.computed == [0, 1, 2]
    stamps = {n: video.frame_paths(out, n)["alpha"].stat().st_mtime_ns for n in range(3)}
    pulled = []
    second = video.pull_video(*sequences, out, rf=radii[0], rb=radii[1], options=options(resume=True),
                              on_frame=lambda report: pulled.append(report["frame"]))
    assert second.skipped == [0, 1, 2] and second.computed == [3, 4, 5] and sorted(pulled) == [3, 4, 5]
    assert {n: video.frame_paths(out, n)["alpha"].stat().st_mtime_ns for n in range(3)} == stamps
    assert second.report["frames"] == {"first": 0, "last": 5, "count": 6, "done": 6, "computed": 3, "skipped": 3}
    assert [p["resumed"] for p in second.report["per_frame"]] == [True] * 3 + [False] * 3
    # a frame with a file missing is pulled again
    video.frame_paths(out, 4)["rgba"].unlink()
    third = video.pull_video(*sequences, out, rf=radii[0], rb=radii[1], options=options(resume=True))
    assert third.computed == [4] and video.frame_done(out, 4)


def test_ctrl_c_stops_between_frames(sequences, tmp_path, radii):
    out = tmp_path / "out"

    def interrupt(report):
        if report["frame"] == 1:
            os.kill(os.getpid(), signal.SIGINT)

    before = signal.getsignal(signal.SIGINT)  # (SIG_IGN where the test runner was started in the background)
    with pytest.raises(KeyboardInterrupt):
        video.pull_video(*sequences, out, rf=radii[0], rb=radii[1], options=options(), on_frame=interrupt)
    assert [n for n in range(N_FRAMES) if video.frame_done(out, n)] == [0, 1]
    leftovers = [p for p in out.rglob("*") if p.is_file() and ("_0002" in p.name or "_0003" in p.name)]
    assert leftovers == [] and not (out / video.STAGING).exists()
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "interrupted" and report["frames"]["done"] == 2
    assert not (out / "preview.mp4").exists()
    assert signal.getsignal(signal.SIGINT) is before  # handler restored
    rest = video.pull_video(*sequences, out, rf=radii[0], rb=radii[1], options=options(resume=True))
    assert rest.skipped == [0, 1] and rest.status == "complete"


def test_a_failed_write_leaves_no_partial_frame(tmp_path, monkeypatch):
    arrays = {"alpha": np.zeros((8, 8), np.float32), "foreground": np.zeros((8, 8, 3), np.float32),
              "background": np.zeros((8, 8, 3), np.float32), "trimap": np.zeros((8, 8), np.uint8),
              "alpha_sigma": np.zeros((8, 8), np.float32)}
    calls = []
    real = os.replace

    def failing_replace(src, dst):
        calls.append(dst)
        if len(calls) == 3:
            raise OSError("disk full")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OSError):
        video._write_frame(tmp_path, 7, "png", arrays, {"frame": 7})
    monkeypatch.undo()
    assert [p for p in tmp_path.rglob("*") if p.is_file()] == []


def test_two_local_jobs_match_one(sequences, baseline, tmp_path, radii):
    result = video.pull_video(*sequences, tmp_path / "out", rf=radii[0], rb=radii[1], frames="0:4",
                              options=options(jobs=2))
    assert result.report["options"]["execution"]["mode"] == "processes"
    assert result.report["options"]["execution"]["threads_per_frame"] * 2 <= max(2, video.available_cores())
    for n in range(4):
        assert np.allclose(result.read_alpha(n), baseline.read_alpha(n), atol=1e-4)


def test_dask_cluster_matches_the_local_run(sequences, videos, baseline, tmp_path, radii):
    from dask.distributed import LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        shared = video.pull_video(*sequences, tmp_path / "shared", rf=radii[0], rb=radii[1],
                                  options=options(scheduler=cluster.scheduler_address, threads=1))
        shipped = video.pull_video(*sequences, tmp_path / "shipped", rf=radii[0], rb=radii[1], frames="0:3",
                                   options=options(scheduler=cluster.scheduler_address, threads=1,
                                                   shared=False))
        from_video = video.pull_video(*videos, tmp_path / "vid", rf=radii[0], rb=radii[1], frames="0:2",
                                      options=options(scheduler=cluster.scheduler_address, threads=1))
    local_video = video.pull_video(*videos, tmp_path / "vid_local", rf=radii[0], rb=radii[1], frames="0:2",
                                   options=options(threads=1))
    assert shared.report["options"]["execution"]["mode"] == "dask"
    assert shared.report["options"]["execution"]["shared"] is True
    assert shipped.report["options"]["execution"]["shared"] is False
    for n in range(N_FRAMES):
        assert np.array_equal(shared.read_alpha(n), baseline.read_alpha(n))
    for n in range(3):
        assert np.array_equal(shipped.read_alpha(n), baseline.read_alpha(n))
    for n in range(2):
        assert np.array_equal(from_video.read_alpha(n), local_video.read_alpha(n))


def test_unreachable_scheduler_is_a_value_error(sequences, tmp_path, radii):
    with pytest.raises(ValueError, match="cannot reach"):
        video.pull_video(*sequences, tmp_path / "out", rf=radii[0], rb=radii[1],
                         options=options(scheduler="tcp://127.0.0.1:1", connect_timeout=2.0))


# ----------------------------------------------------------------------------
# temporal help, each compared with the baseline


def test_background_from_adjacent_frames_improves_b0(clip, radii):
    rf, rb = radii
    temporal = video.TemporalOptions(background_frames=2)
    tris = [trimap_module.trimap_from_defocus(*f.sensors, rf, rb) for f in clip]
    before, after, filled_before, filled_after = [], [], [], []
    for t, frame in enumerate(clip):
        neighbours = [(clip[s].sensors[0], video.background_seen(clip[s].sensors, rf, rb, temporal=temporal))
                      for s in range(max(0, t - 2), min(N_FRAMES, t + 3)) if s != t]
        alpha0, f0, b0, filled = video.initial_background(frame.sensors, tris[t], rf, rb, neighbours,
                                                          solve_options=SOLVE)
        _, _, plain, none = video.initial_background(frame.sensors, tris[t], rf, rb, [], solve_options=SOLVE)
        assert not none.any()
        unknown = tris[t] == 128
        truth = frame.scene.background
        before.append(float(np.abs(plain - truth)[unknown].mean()))
        after.append(float(np.abs(b0 - truth)[unknown].mean()))
        used = filled & unknown
        if used.any():
            filled_before.append(float(np.abs(plain - truth)[used].mean()))
            filled_after.append(float(np.abs(b0 - truth)[used].mean()))
        assert not filled[tris[t] == 0].any()  # only where this frame's background is hidden
    assert filled_before
    assert all(a <= b + 1e-6 for a, b in zip(after, before))
    # Where the neighbours saw the background, it is much closer to the truth
    # (over the whole unknown region the gain depends on how much of it they see).
    assert np.mean(filled_after) < 0.5 * np.mean(filled_before)  # measured 0.0037 against 0.023 (0.16)
    assert np.mean(after) < np.mean(before)  # measured 0.156 against 0.158


def test_background_from_adjacent_frames_fills_every_frame_and_keeps_the_clip_sad(sequences, baseline, clip, tmp_path, radii):
    result = video.pull_video(*sequences, tmp_path / "out", rf=radii[0], rb=radii[1],
                              options=options(threads=1, temporal=video.TemporalOptions(background_frames=2)))
    info = [f["temporal"] for f in result.frames]
    assert all(i["start"] == "default+background from neighbours" for i in info)
    assert any(i["background_filled_share"] > 0 for i in info)
    assert mean_sad(result, clip) < 1.5 * mean_sad(baseline, clip) + 0.02  # measured 0.197 against 0.210


def test_start_from_previous_runs_in_frame_order_and_keeps_the_clip_sad(sequences, baseline, clip, tmp_path, radii):
    result = video.pull_video(*sequences, tmp_path / "out", rf=radii[0], rb=radii[1],
                              options=options(jobs=2, temporal=video.TemporalOptions(start_from_previous=True)))
    starts = [f["temporal"]["start"] for f in result.frames]
    assert starts == ["default"] + ["previous"] * (N_FRAMES - 1)
    assert result.report["options"]["execution"]["sequential"] is True
    assert result.report["options"]["execution"]["mode"] == "inline"  # one frame at a time
    assert mean_sad(result, clip) < 1.5 * mean_sad(baseline, clip) + 0.02  # measured 0.162 against 0.210


@pytest.mark.parametrize("merge", ["both", "paper"])
def test_trimap_propagation_keeps_only_agreeing_known_pixels_and_the_clip_sad(sequences, baseline, clip, tmp_path, radii, merge):
    temporal = video.TemporalOptions(propagate_trimap=True, propagate_merge=merge)
    result = video.pull_video(*sequences, tmp_path / "out", rf=radii[0], rb=radii[1],
                              options=options(temporal=temporal))
    sources = [f["trimap"]["source"] for f in result.frames]
    assert sources[0] == "defocus" and all(s.startswith("propagated") or s == "defocus" for s in sources[1:])
    if merge == "both":  # known pixels only where the automatic trimap agrees
        for n in range(1, N_FRAMES):
            own = cv2.imread(str(video.frame_paths(baseline.out, n)["trimap"]), cv2.IMREAD_UNCHANGED)
            mine = cv2.imread(str(video.frame_paths(result.out, n)["trimap"]), cv2.IMREAD_UNCHANGED)
            known = mine != 128
            assert np.array_equal(mine[known], own[known])
    # measured at most 0.214 against 0.210 (1.02)
    assert mean_sad(result, clip) < 1.5 * mean_sad(baseline, clip) + 0.02


class _Stop(Exception):
    pass


def _solver_call(monkeypatch, run):
    """What `run` hands the solver and the registration: the first
    `solver.solve` call's untextured start, and the mirror it registers with."""
    from defocusmatte import solver
    seen = {}
    register = pipeline.registered_images

    def registered(*args, **kwargs):
        seen["mirror"] = args[5] if len(args) > 5 else kwargs.get("mirror")
        return register(*args, **kwargs)

    def solve(*args, untextured_alpha=None, **kwargs):
        seen["untextured_alpha"] = untextured_alpha
        raise _Stop

    monkeypatch.setattr(pipeline, "registered_images", registered)
    monkeypatch.setattr(solver, "solve", solve)
    with pytest.raises(_Stop):
        run()
    monkeypatch.undo()
    return seen


def test_a_frame_with_temporal_help_runs_pull_s_stages_up_to_its_solve(monkeypatch, clip, camera, radii):
    # pull_frame repeats pull's stages before the solve when it has temporal
    # help: the same mirror, and the same untextured start for the solver's
    # own estimate (here with a background fill from a neighbour that saw nothing)
    rf, rb = radii
    frame = clip[0]
    opts = pipeline.PullOptions(mirror={"background": "h"})
    mirrored = list(frame.sensors)
    mirrored[2] = np.ascontiguousarray(mirrored[2][:, ::-1])
    pulled = _solver_call(monkeypatch, lambda: pipeline.pull(*mirrored, camera=camera.to_dict(), options=opts))
    nothing_seen = [(frame.sensors[0], np.zeros(frame.sensors[0].shape[:2], bool))]
    framed = _solver_call(monkeypatch, lambda: video.pull_frame(
        *mirrored, rf=rf, rb=rb, camera=camera.to_dict(), options=opts,
        temporal=video.TemporalOptions(background_frames=2), neighbours=nothing_seen))
    assert framed["mirror"] == pulled["mirror"] == {"background": "h"}
    assert pulled["untextured_alpha"] is not None
    np.testing.assert_array_equal(framed["untextured_alpha"], pulled["untextured_alpha"])


def test_propagated_trimap_keeps_pixels_well_inside(radii):
    alpha = np.zeros((96, 128), np.float32)
    alpha[30:70, 40:90] = 1.0
    own = np.full(alpha.shape, 128, np.uint8)
    own[:, :20] = 0
    own[40:60, 55:75] = 255
    tri = video.propagated_trimap(alpha, own, *radii)
    assert (tri[5:-5, 5:20] == 0).all() and (tri[45:55, 60:70] == 255).all()  # (a border strip of r stays unknown)
    assert (tri[:, 20:] != 0).all() and (tri[tri == 255] == own[tri == 255]).all()  # only where both agree
    paper = video.propagated_trimap(alpha, own, *radii, video.TemporalOptions(propagate_merge="paper"))
    assert paper[50, 25] == 0 and paper[50, 62] == 255 and paper[50, 32] == 128 and paper[33, 62] == 128


def test_solve_from_seeds_every_level_of_the_core_pyramid(camera, radii):
    frame = next(iter(synth.render_clip(1, 96, 128, camera, seed=5, renderer="filter")))
    rf, rb = radii
    # (a trimap from the cues alone: on this small clip the segmentation stage
    # calls a quarter of its known pixels wrongly, and this test is of the pyramid)
    tri = trimap_module.trimap_from_defocus(*frame.sensors, rf, rb,
                                                  trimap_module.TrimapOptions(segment=False))
    # no start and no fill: the core's own solve
    core = solver.solve(*frame.sensors, tri, rf, rb, {"max_iterations": 2})
    same = video.solve_from(frame.sensors, tri, rf, rb, {"max_iterations": 2})
    np.testing.assert_array_equal(core.alpha, same.alpha)
    # with a start and no iterations, every level is the start averaged down,
    # so the prolonged corrections vanish and the start comes back (away from
    # known pixels, whose fixed values the coarse levels average differently)
    start = tuple(np.clip(a + 0.1 * np.sin(np.arange(a.size).reshape(a.shape)), 0, 1).astype(np.float32)
                  for a in (frame.scene.alpha, frame.scene.foreground, frame.scene.background))
    kept = video.solve_from(frame.sensors, tri, rf, rb, {"max_iterations": 0}, start)
    free = tri == 128
    deep = cv2.erode(free.astype(np.uint8), np.ones((7, 7), np.uint8)).astype(bool)
    assert deep.sum() > 500
    np.testing.assert_allclose(kept.alpha[deep], start[0][deep], atol=1e-6)
    np.testing.assert_allclose(kept.foreground[deep], start[1][deep], atol=1e-6)
    opts = {"max_iterations": 4, "alpha_tolerance": 0.0, "function_tolerance": 0.0}
    pyramid = video.solve_from(frame.sensors, tri, rf, rb, opts, start)
    flat = video.solve_from(frame.sensors, tri, rf, rb, opts, start, coarse_to_fine=False)
    assert pyramid.iterations == 8 and flat.iterations == 4  # the coarse level (48 x 64) ran too
    # measured 0.012 against 0.45 (0.026)
    assert metrics.sad(pyramid.alpha, frame.scene.alpha) < 0.08 * metrics.sad(start[0], frame.scene.alpha)
    # the caller's options are not changed
    given = solver.make_options(opts)
    video.solve_from(frame.sensors, tri, rf, rb, given, start)
    assert given.start_at_every_level is False
    # a fill reaches every level
    fill = (np.zeros(tri.shape, bool), np.full(frame.sensors[0].shape, 0.5, np.float32))
    fill[0][40:60, 40:80] = True
    filled = video.solve_from(frame.sensors, tri, rf, rb, {"max_iterations": 0}, fill=fill)
    inside = fill[0] & deep
    assert inside.sum() > 50 and np.allclose(filled.background[inside], 0.5, atol=1e-5)


def test_bad_temporal_and_video_options_raise_value_error():
    with pytest.raises(ValueError, match="background_frames"):
        video.TemporalOptions(background_frames=-1).check()
    with pytest.raises(ValueError, match="propagate_merge"):
        video.TemporalOptions(propagate_merge="either").check()
    with pytest.raises(ValueError, match="format"):
        video.VideoOptions(format="tiff").check()
    with pytest.raises(ValueError, match="not both"):
        video.VideoOptions(jobs=2, scheduler="tcp://127.0.0.1:8786").check()
    with pytest.raises(ValueError, match="dict"):
        video.VideoOptions(pull=pipeline.PullOptions(solve=solver.SolveOptions())).check()


# ----------------------------------------------------------------------------
# the command line


def streams_args(paths):
    return ["--pinhole", paths[0], "--foreground", paths[1], "--background", paths[2]]


def test_cli_video_writes_the_frame_range_and_resume_skips_it(sequences, tmp_path, radii, capsys):
    out = tmp_path / "out"
    code = main(["video", *streams_args(sequences), "--rf", str(radii[0]), "--rb", str(radii[1]), "--out", str(out),
                 "--frames", "2:4", "--quiet", "--temporal-background", "1", "--preview", "none"])
    assert code == 0 and capsys.readouterr().err == ""
    assert video.frame_done(out, 2) and video.frame_done(out, 3) and not video.frame_done(out, 1)
    report = json.loads((out / "report.json").read_text())
    assert report["options"]["temporal"]["background_frames"] == 1 and report["preview"] is None
    assert not (out / "filtered").exists()
    code = main(["video", *streams_args(sequences), "--rf", str(radii[0]), "--rb", str(radii[1]), "--out", str(out),
                 "--frames", "2:4", "--resume"])
    captured = capsys.readouterr()
    assert code == 0 and "2 skipped" in captured.out


def test_cli_camera_file(sequences, tmp_path, camera):
    path = tmp_path / "camera.json"
    path.write_text(json.dumps(camera.to_dict()))
    out = tmp_path / "out"
    assert main(["video", *streams_args(sequences), "--camera", str(path), "--out", str(out), "--frames", "5",
                 "--quiet", "--fg-filter", "blur:2", "--bg-filter", "hue:30"]) == 0
    assert video.frame_done(out, 5) and (out / "filtered" / "filtered_0005.png").is_file()
    assert json.loads((out / "report.json").read_text())["rf_px"] == pytest.approx(camera.radii()[0])


def test_cli_bad_input_is_one_line_and_exit_2(sequences, tmp_path, clip, capsys):
    other = write_sequences(tmp_path / "small", clip, sizes={"background": (32, 24)})
    base = ["video", "--out", str(tmp_path / "o")]
    cases = [
        ([*streams_args(sequences), "--rf", "4"], "--rf and --rb"),
        ([*streams_args(sequences), "--rf", "4", "--rb", "4", "--camera", "c.json"], "not both"),
        ([*streams_args(sequences), "--rf", "4", "--rb", "4", "--frames", "x:y"], "A:B"),
        ([*streams_args(sequences), "--rf", "4", "--rb", "4", "--frames", "50:60"], "selects no frame"),
        ([*streams_args(sequences), "--rf", "4", "--rb", "4", "--jobs", "0"], ">= 1"),
        ([*streams_args(sequences), "--rf", "4", "--rb", "4", "--jobs", "2", "--scheduler", "tcp://x:1"],
         "not both"),
        ([*streams_args(sequences), "--rf", "40", "--rb", "4"], "quarter"),
        ([*streams_args([sequences[0], str(tmp_path / "none.mp4"), sequences[2]]), "--rf", "4", "--rb", "4"],
         "foreground stream not found"),
        ([*streams_args(other), "--rf", "4", "--rb", "4"], "background stream is 32x24"),
        ([*streams_args(sequences), "--rf", "4", "--rb", "4", "--format", "tiff"], "format"),
        ([*streams_args(sequences), "--rf", "4", "--rb", "4", "--bg-filter", "sepia"], "unknown filter"),
    ]
    for args, expected in cases:
        code = main([*base, *args, "--quiet"])
        err = capsys.readouterr().err.strip()
        assert code == 2, args
        assert len(err.splitlines()) == 1 and expected in err, (args, err)
    assert not (tmp_path / "o" / "report.json").exists()
