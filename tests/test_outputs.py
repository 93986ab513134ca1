"""Never lose a user's files: every command's --out, through the real entry points.

Each case of the README's "Bad input" section that concerns outputs is here:
a user's folder, the inputs' folder, the working folder and the one above it,
a previous output (replaced only with --overwrite, and never when the user
added a file to it), a bad parent, permissions, and the staging folders that
must never be left behind.
"""
import json
import os
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from defocusmatte import io, outputs, simulate_sensors, synth
from defocusmatte.cli import main

H, W = 40, 56


def cli(*args, cwd=None, timeout=300):
    """`defocusmatte ARGS` through the console entry point (a new process)."""
    return subprocess.run([sys.executable, "-m", "defocusmatte.cli", *map(str, args)], capture_output=True,
                          cwd=cwd, timeout=timeout)


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """A small noise-on-noise scene made by the filter model, as 16-bit files."""
    root = tmp_path_factory.mktemp("inputs")
    s = synth.noise_scene(H, W, seed=5)
    images = simulate_sensors(s.alpha, s.foreground, s.background, 2.0, 2.0)
    for name, image in zip(("pinhole", "foreground", "background"), images):
        io.write_image(root / f"{name}.png", image)
    return root


def pull_args(d, out, *extra):
    return ["pull", "--pinhole", d / "pinhole.png", "--foreground", d / "foreground.png",
            "--background", d / "background.png", "--rf", "2", "--rb", "2", "--quiet", "--out", out, *extra]


def tree(folder):
    """{relative path: bytes} of every file under `folder`."""
    folder = Path(folder)
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def no_staging_left(*folders):
    for f in folders:
        left = [p.name for p in Path(f).iterdir() if ".staging-" in p.name or ".tmp-" in p.name
                or ".old-" in p.name or ".probe-" in p.name]
        assert not left, left


@pytest.fixture
def pull_never_runs(monkeypatch):
    """Makes the solve fail loudly, to show a refusal came before the work."""
    from defocusmatte import pipeline

    def fail(*args, **kwargs):
        raise AssertionError("pull ran although --out was refused")
    monkeypatch.setattr(pipeline, "pull", fail)


def run_refused(args, capsys):
    code = main([str(a) for a in args])
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    return err


def test_a_users_folder_is_never_emptied(scene, tmp_path, capsys, pull_never_runs):
    mine = tmp_path / "mine"
    (mine / "sub").mkdir(parents=True)
    (mine / "notes.txt").write_text("keep")
    (mine / "sub" / "photo.png").write_bytes(b"\x89PNG keep")
    before = tree(mine)
    for extra in ((), ("--overwrite",)):
        err = run_refused(pull_args(scene, mine, *extra), capsys)
        assert "did not write" in err
    assert tree(mine) == before
    no_staging_left(tmp_path)


def test_the_inputs_folder_is_refused(scene, capsys, pull_never_runs):
    before = tree(scene)
    for extra in ((), ("--overwrite",)):
        run_refused(pull_args(scene, scene, *extra), capsys)
    assert tree(scene) == before
    no_staging_left(scene.parent)


def test_the_working_folder_and_the_one_above_are_refused(scene, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    (work / "mine.txt").write_text("keep")
    for out in (".", "..", str(work), str(tmp_path)):
        result = cli(*pull_args(scene, out, "--overwrite"), cwd=work)
        err = result.stderr.decode().strip()
        assert result.returncode == 2 and len(err.splitlines()) == 1, err
        assert "working folder" in err or "did not write" in err, err
    assert (work / "mine.txt").read_text() == "keep"
    no_staging_left(work, tmp_path, tmp_path.parent)


def test_a_previous_matte_is_replaced_only_with_overwrite_and_whole(scene, tmp_path, capsys):
    out = tmp_path / "matte"
    assert main([str(a) for a in pull_args(scene, out)]) == 0
    first = tree(out)
    assert set(first) == set(outputs.MATTE_FILES) | {".defocusmatte-output"}
    err = run_refused(pull_args(scene, out), capsys)
    assert "--overwrite" in err
    assert tree(out) == first
    assert main([str(a) for a in pull_args(scene, out, "--overwrite", "--no-post")]) == 0
    second = tree(out)
    assert set(second) == set(first) and second["alpha.png"] != first["alpha.png"]
    no_staging_left(tmp_path)
    # a file the user put into a previous output makes it the user's folder
    (out / "my_notes.txt").write_text("keep")
    err = run_refused(pull_args(scene, out, "--overwrite"), capsys)
    assert "my_notes.txt" in err and (out / "my_notes.txt").read_text() == "keep"
    assert tree(out)["alpha.png"] == second["alpha.png"]


def test_an_empty_folder_is_taken(scene, tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    assert main([str(a) for a in pull_args(scene, out)]) == 0
    assert (out / "alpha.png").is_file()


def test_a_bad_out_fails_before_the_work(scene, tmp_path, capsys, pull_never_runs):
    (tmp_path / "file").write_text("x")
    cases = {tmp_path / "missing" / "deeper" / "out": "does not exist",
             tmp_path / "file" / "out": "not a folder",
             tmp_path / "file": "not a folder"}
    for out, message in cases.items():
        assert message in run_refused(pull_args(scene, out), capsys)
    assert (tmp_path / "file").read_text() == "x"


def read_only_folder():
    """A folder on a read-only mount of this machine, or None."""
    with open("/proc/mounts") as mounts:
        for line in mounts:
            fields = line.split()
            if len(fields) > 3 and "ro" in fields[3].split(",") and os.path.isdir(fields[1]):
                return fields[1]
    return None


@pytest.mark.skipif(read_only_folder() is None, reason="no read-only mount on this machine")
def test_a_read_only_file_system_fails_before_the_work(scene, capsys, pull_never_runs):
    err = run_refused(pull_args(scene, Path(read_only_folder()) / "out"), capsys)
    assert "cannot write" in err


def test_a_bad_out_is_refused_quickly_through_the_entry_point(scene, tmp_path):
    started = time.perf_counter()
    result = cli(*pull_args(scene, "/nonexistent/dir/out"))
    assert result.returncode == 2 and b"does not exist" in result.stderr
    assert time.perf_counter() - started < 60  # the bar is 5 s; a solve here would take longer


def test_outputs_follow_the_umask(scene, tmp_path):
    out = tmp_path / "matte"
    old = os.umask(0o022)
    try:
        assert main([str(a) for a in pull_args(scene, out)]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o755
    for p in out.iterdir():
        assert stat.S_IMODE(p.stat().st_mode) == 0o644, p.name


def test_report_names_version_options_and_input_hashes(scene, tmp_path):
    import hashlib

    import defocusmatte
    out = tmp_path / "matte"
    assert main([str(a) for a in pull_args(scene, out)]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["version"] == defocusmatte.__version__
    assert report["command"]["post_process"] is True and report["command"]["rf"] == 2.0
    pinhole = report["inputs"]["pinhole"]
    data = (scene / "pinhole.png").read_bytes()
    assert pinhole["bytes"] == len(data) and pinhole["sha256"] == hashlib.sha256(data).hexdigest()


def test_demo_refuses_a_users_folder_and_replaces_its_own_only_with_overwrite(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "keep.txt").write_text("keep")
    small = ("--width", "48", "--height", "40", "--radius", "2", "--quiet")
    result = cli("demo", "--out", mine, *small)
    assert result.returncode == 2 and (mine / "keep.txt").read_text() == "keep"
    out = tmp_path / "demo"
    assert cli("demo", "--out", out, *small).returncode == 0
    assert (out / "matte" / "alpha.png").is_file() and (out / "inputs" / "pinhole.png").is_file()
    again = cli("demo", "--out", out, *small)
    assert again.returncode == 2 and b"--overwrite" in again.stderr
    assert cli("demo", "--out", out, "--overwrite", *small).returncode == 0
    no_staging_left(tmp_path, out)


def test_synth_through_the_entry_point(tmp_path):
    assert cli("synth", "--help").returncode == 0
    out = tmp_path / "scene"
    result = cli("synth", "--scene", "square", "--renderer", "filter", "--size", "24x20", "--out", out)
    assert result.returncode == 0, result.stderr
    assert (out / "pinhole.png").is_file()
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "keep.txt").write_text("keep")
    result = cli("synth", "--scene", "square", "--renderer", "filter", "--size", "24x20", "--overwrite",
                 "--out", mine)
    assert result.returncode == 2 and (mine / "keep.txt").read_text() == "keep"


@pytest.fixture
def matte(scene, tmp_path):
    out = tmp_path / "matte"
    assert main([str(a) for a in pull_args(scene, out)]) == 0
    return out


def test_composite_never_replaces_a_file_unasked_nor_an_input(matte, tmp_path, capsys):
    over = tmp_path / "over.png"
    io.write_image(over, np.full((H, W, 3), 0.25, np.float32))
    target = tmp_path / "mine.png"
    target.write_bytes(b"keep")
    err = run_refused(["composite", "--matte", matte, "--over", over, "--out", target], capsys)
    assert "--overwrite" in err and target.read_bytes() == b"keep"
    before = over.read_bytes()
    run_refused(["composite", "--matte", matte, "--over", over, "--out", over, "--overwrite"], capsys)
    run_refused(["composite", "--matte", matte, "--out", matte / "alpha.png", "--overwrite"], capsys)
    assert over.read_bytes() == before
    assert main(["composite", "--matte", str(matte), "--over", str(over), "--out", str(target),
                 "--overwrite", "--quiet"]) == 0
    assert target.read_bytes() != b"keep"


def test_composite_refuses_a_background_of_another_size(matte, tmp_path, capsys):
    over = tmp_path / "over.png"
    io.write_image(over, np.full((H // 2, W // 2, 3), 0.25, np.float32))
    assert "resize" in run_refused(["composite", "--matte", matte, "--over", over,
                                    "--out", tmp_path / "c.png"], capsys)


def test_composite_writes_srgb_by_default_and_linear_on_request(matte, tmp_path):
    over = tmp_path / "over.png"
    io.write_image(over, np.full((H, W, 3), 0.2, np.float32))
    alpha = io.read_grey(matte / "alpha.png")
    fg = io.read_rgb(matte / "foreground.png", encoding="linear")
    expected = alpha[..., None] * fg + (1 - alpha[..., None]) * 0.2
    for flag, encoding in (("--srgb", "srgb"), ("--linear", "linear"), (None, "srgb")):
        out = tmp_path / f"c_{flag}.png"
        args = ["composite", "--matte", str(matte), "--over", str(over), "--out", str(out), "--quiet"]
        assert main(args + ([flag] if flag else [])) == 0
        stored = io.read_image(out, encoding="linear")  # the values as stored in the file
        want = expected if encoding == "linear" else io.linear_to_srgb(expected)
        np.testing.assert_allclose(stored, want, atol=2e-3)


def test_composite_over_the_pulled_background_by_default(matte, tmp_path):
    out = tmp_path / "c.png"
    assert main(["composite", "--matte", str(matte), "--out", str(out), "--linear", "--quiet"]) == 0
    alpha = io.read_grey(matte / "alpha.png")
    fg = io.read_rgb(matte / "foreground.png", encoding="linear")
    bg = io.read_rgb(matte / "background.png", encoding="linear")
    np.testing.assert_allclose(io.read_image(out), alpha[..., None] * fg + (1 - alpha[..., None]) * bg,
                               atol=2e-3)


def test_video_refuses_a_users_folder_and_a_previous_run_unless_told(scene, tmp_path):
    from defocusmatte import video
    frames = [io.read_image(scene / f"{n}.png") for n in ("pinhole", "foreground", "background")]
    streams = [[f, f] for f in frames]
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "keep.txt").write_text("keep")
    opts = video.VideoOptions(preview="none", quiet=True, overwrite=True)
    with pytest.raises(ValueError, match="did not write"):
        video.pull_video(*streams, mine, rf=2, rb=2, options=opts)
    assert os.listdir(mine) == ["keep.txt"]
    out = tmp_path / "run"
    video.pull_video(*streams, out, rf=2, rb=2, options=video.VideoOptions(preview="none", quiet=True))
    first = tree(out)
    with pytest.raises(ValueError, match="--resume"):
        video.pull_video(*streams, out, rf=2, rb=2, options=video.VideoOptions(preview="none", quiet=True))
    result = video.pull_video(*streams, out, rf=2, rb=2,
                              options=video.VideoOptions(preview="none", quiet=True, resume=True))
    assert result.skipped == [0, 1]
    video.pull_video(*streams, out, rf=2, rb=2, options=opts)
    assert set(tree(out)) == set(first)
    no_staging_left(tmp_path)


def test_rgba_inputs_are_read_as_stored(tmp_path):
    rgba = np.zeros((8, 8, 4), np.float32)
    rgba[..., :3] = 0.6
    rgba[..., 3] = 0.5
    io.write_image(tmp_path / "a.png", rgba, bits=16)
    np.testing.assert_allclose(io.read_rgb(tmp_path / "a.png"), 0.6, atol=1e-4)
    rgba[..., 3] = 0.0
    io.write_image(tmp_path / "b.png", rgba, bits=16)
    np.testing.assert_allclose(io.read_rgb(tmp_path / "b.png"), 0.6, atol=1e-4)


def test_camera_errors_name_the_key(scene, tmp_path, capsys):
    good = synth.camera_for_radius(2.0).to_dict()
    for key, value in (("focal_mm", "x"), ("focal_mm", True), ("pixel_um", None), ("fg_depth_m", -1),
                       ("pinhole_fnumber", "f/12")):
        (tmp_path / "cam.json").write_text(json.dumps({**good, key: value}))
        args = pull_args(scene, tmp_path / "out")
        i = args.index("--rf")
        args[i:i + 4] = ["--camera", tmp_path / "cam.json"]
        err = run_refused(args, capsys)
        assert key in err, err


def test_a_tiny_frame_or_a_textureless_scene_points_to_trimap(tmp_path, capsys):
    flat = np.full((12, 12, 3), 0.3, np.float32)
    for name in ("pinhole", "foreground", "background"):
        io.write_image(tmp_path / f"{name}.png", flat)
    err = run_refused(pull_args(tmp_path, tmp_path / "out")[:-2] + ["--out", tmp_path / "out"], capsys)
    assert "--trimap" in err


def test_a_path_that_is_not_utf8_gives_one_line(tmp_path):
    name = os.fsencode(str(tmp_path)) + b"/caf\xe9.png"
    result = subprocess.run([sys.executable, "-m", "defocusmatte.cli", "pull", b"--pinhole", name,
                             b"--foreground", name, b"--background", name, b"--rf", b"2", b"--rb", b"2",
                             b"--out", os.fsencode(str(tmp_path)) + b"/out\xe9"], capture_output=True)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and b"Traceback" not in result.stderr
    assert b"caf\xe9.png" in result.stderr
    # and one that exists is read and written
    d = tmp_path / os.fsdecode(b"in\xe9")
    d.mkdir()
    for n in ("pinhole", "foreground", "background"):
        io.write_image(d / f"{n}.png", np.full((H, W, 3), 0.5, np.float32))
    io.write_image(d / "t.png", np.pad(np.full((H - 20, W - 20), 0.5), 10), bits=8, encoding="linear")
    out = tmp_path / os.fsdecode(b"out\xe9")
    args = pull_args(d, out, "--trimap", d / "t.png")
    assert main([str(a) for a in args]) == 0
    assert (out / "alpha.png").is_file()


COMMANDS = ("pull", "composite", "refocus", "demo", "video", "synth")


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_answers_help(command):
    result = cli(command, "--help")
    assert result.returncode == 0 and b"--out" in result.stdout


def test_version_and_help_of_the_tool():
    import defocusmatte
    result = cli("--version")
    assert result.returncode == 0 and defocusmatte.__version__.encode() in result.stdout
    result = cli("--help")
    assert result.returncode == 0 and all(c.encode() in result.stdout for c in COMMANDS)


def test_every_option_has_help_text():
    from defocusmatte.cli import _parser
    parser = _parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, command in sub.choices.items():
        for action in command._actions:
            assert action.help, f"{name} {action.option_strings} has no help"


def test_pull_and_video_through_the_entry_point(scene, tmp_path):
    out = tmp_path / "matte"
    result = cli(*pull_args(scene, out))
    assert result.returncode == 0, result.stderr
    assert (out / "alpha.png").is_file()
    result = cli("composite", "--matte", out, "--out", tmp_path / "c.jpg", "--quiet")
    assert result.returncode == 0 and (tmp_path / "c.jpg").stat().st_size > 0, result.stderr
    seq = tmp_path / "seq"
    seq.mkdir()
    for n in ("pinhole", "foreground", "background"):
        for k in range(2):
            (seq / f"{n}_{k:04d}.png").write_bytes((scene / f"{n}.png").read_bytes())
    result = cli("video", "--pinhole", seq / "pinhole_%04d.png", "--foreground", seq / "foreground_%04d.png",
                 "--background", seq / "background_%04d.png", "--rf", "2", "--rb", "2", "--preview", "none",
                 "--quiet", "--out", tmp_path / "video")
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "video" / "alpha" / "alpha_0001.png").is_file()
    result = cli("video", "--pinhole", seq / "pinhole_%04d.png", "--foreground", seq / "foreground_%04d.png",
                 "--background", seq / "background_%04d.png", "--rf", "2", "--rb", "2", "--quiet",
                 "--out", seq)
    assert result.returncode == 2 and len(list(seq.iterdir())) == 6


def test_video_workers_die_with_their_parent(scene, tmp_path):
    psutil = pytest.importorskip("psutil")
    import signal
    seq = tmp_path / "seq"
    seq.mkdir()
    for n in ("pinhole", "foreground", "background"):
        for k in range(40):
            (seq / f"{n}_{k:04d}.png").write_bytes((scene / f"{n}.png").read_bytes())
    process = subprocess.Popen(
        [sys.executable, "-m", "defocusmatte.cli", "video", "--pinhole", seq / "pinhole_%04d.png",
         "--foreground", seq / "foreground_%04d.png", "--background", seq / "background_%04d.png",
         "--rf", "2", "--rb", "2", "--jobs", "2", "--preview", "none", "--quiet", "--out", tmp_path / "v"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    parent = psutil.Process(process.pid)
    deadline = time.monotonic() + 120
    workers = []
    while time.monotonic() < deadline and len(workers) < 2:  # the pool's workers (and the resource tracker)
        workers = [c for c in parent.children(recursive=True) if "spawn_main" in " ".join(c.cmdline())]
        time.sleep(0.2)
    assert len(workers) >= 2, "the video run did not start its workers"
    children = parent.children(recursive=True)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive, [" ".join(p.cmdline()) for p in alive]


def _sigint_default():
    import signal
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # a background shell may start us with SIGINT ignored


def test_ctrl_c_stops_a_pull_and_writes_nothing(tmp_path):
    import signal
    s = synth.noise_scene(240, 320, seed=8)
    images = simulate_sensors(s.alpha, s.foreground, s.background, 6.7, 6.7)
    for name, image in zip(("pinhole", "foreground", "background"), images):
        io.write_image(tmp_path / f"{name}.png", image)
    args = [str(a) for a in pull_args(tmp_path, tmp_path / "out")]
    args[args.index("--rf") + 1] = args[args.index("--rb") + 1] = "6.7"
    process = subprocess.Popen([sys.executable, "-m", "defocusmatte.cli", *args], stderr=subprocess.PIPE,
                               preexec_fn=_sigint_default)
    time.sleep(4.0)  # inside the solve: the whole pull takes well over 10 s here
    assert process.poll() is None, "the pull ended before the signal"
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    err = process.communicate(timeout=60)[1]
    waited = time.perf_counter() - sent
    assert process.returncode == 130, err
    assert err.decode().strip() == "defocusmatte: interrupted"
    assert not (tmp_path / "out").exists()
    no_staging_left(tmp_path)
    assert waited < 20, waited  # the bar is 3 s (benchmarks/adhoc/fail_fast.py); a finished solve takes longer


def test_a_frame_too_large_for_memory_is_refused_before_the_work(scene, tmp_path, capsys, monkeypatch):
    from defocusmatte import trimap

    def fail(*args, **kwargs):
        raise AssertionError("the trimap ran although the frame does not fit")
    monkeypatch.setattr(trimap, "trimap_from_defocus", fail)
    err = run_refused(pull_args(scene, tmp_path / "out", "--max-memory", "0.0001"), capsys)
    assert "GB" in err and "--max-memory" in err
    assert not (tmp_path / "out").exists()


def test_demo_of_an_absurd_size_is_refused_at_once(tmp_path):
    started = time.perf_counter()
    result = cli("demo", "--width", "100000", "--height", "100000", "--out", tmp_path / "d")
    assert result.returncode == 2 and b"GB" in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert time.perf_counter() - started < 60  # the scene alone would need 10^10 pixels
    assert not (tmp_path / "d").exists()


def test_the_one_matte_image_writer_against_numpy(tmp_path):
    # cpp/io/matte_images.h writes the matte folders of pull and defocusmatte-cli solve alike
    from defocusmatte import _core, io
    rng = np.random.default_rng(3)
    h, w = 20, 24
    alpha = rng.random((h, w)).astype(np.float32)
    fg, bg, pinhole = (rng.random((h, w, 3)).astype(np.float32) for _ in range(3))
    sigma = (0.3 * rng.random((h, w))).astype(np.float32)
    trimap = rng.choice(np.array([0, 128, 255], np.uint8), (h, w))
    _core.write_matte_images(str(tmp_path).encode(), alpha, fg, bg, sigma, pinhole, trimap)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(set(outputs.MATTE_FILES) - {"report.json"})
    step = 1 / 65535
    np.testing.assert_allclose(io.read_image(tmp_path / "alpha.png")[..., 0], alpha, atol=step)
    np.testing.assert_allclose(io.read_image(tmp_path / "alpha_sigma.png", encoding="linear")[..., 0], sigma,
                               atol=step)
    np.testing.assert_allclose(io.read_image(tmp_path / "rgba.png"), np.dstack([fg, alpha]), atol=step)
    np.testing.assert_array_equal(np.round(io.read_image(tmp_path / "trimap.png", encoding="linear")[..., 0] * 255),
                                  trimap)
    # the preview: pinhole | trimap | alpha | F over a 16-px checkerboard | F over a new background
    yy, xx = np.mgrid[:h, :w]
    checker = np.repeat((0.25 + 0.5 * ((yy // 16 + xx // 16) % 2))[..., None], 3, axis=2)
    grey = lambda x: np.repeat(np.asarray(x, np.float32)[..., None], 3, axis=2)  # noqa: E731
    panels = [pinhole, io.srgb_to_linear(grey(trimap / 255.0)), io.srgb_to_linear(grey(alpha)),
              outputs.composite_over(alpha, fg, checker), outputs.composite_over(alpha, fg, outputs.new_background(h, w))]
    preview = io.read_image(tmp_path / "preview.png")
    assert preview.shape == (h, 5 * w + 16, 3)
    for k, panel in enumerate(panels):
        got = preview[:, k * (w + 4):k * (w + 4) + w]
        # (8-bit sRGB: at most half a code value in sRGB, which is up to ~2e-3 linear near 1)
        np.testing.assert_allclose(io.linear_to_srgb(got), io.linear_to_srgb(np.clip(panel, 0, 1)), atol=0.6 / 255)
    with pytest.raises(ValueError, match="foreground"):
        _core.write_matte_images(str(tmp_path).encode(), alpha, fg[:, :3], bg, sigma, pinhole, trimap)
    # without a pinhole image (video frames): the same files but the preview
    (tmp_path / "no_pinhole").mkdir()
    _core.write_matte_images(str(tmp_path / "no_pinhole").encode(), alpha, fg, bg, sigma, None, trimap)
    assert sorted(p.name for p in (tmp_path / "no_pinhole").iterdir()) == sorted(
        set(outputs.MATTE_FILES) - {"report.json", "preview.png"})
    for name in ("alpha.png", "rgba.png", "alpha_sigma.png", "trimap.png"):
        assert (tmp_path / "no_pinhole" / name).read_bytes() == (tmp_path / name).read_bytes()


@pytest.mark.parametrize("fmt", ["png", "exr"])
def test_video_frames_are_the_one_matte_image_writers_files(tmp_path, fmt):
    # a video frame's images (PNG, or EXR layers with PNG trimap and alpha_sigma) are
    # cpp/io/matte_images.h's files, byte for byte and pixel for pixel
    import cv2

    from defocusmatte import _core, io, video
    rng = np.random.default_rng(4)
    h, w = 20, 24
    alpha = rng.random((h, w)).astype(np.float32)
    fg, bg = (rng.random((h, w, 3)).astype(np.float32) for _ in range(2))
    sigma = (0.3 * rng.random((h, w))).astype(np.float32)
    trimap = rng.choice(np.array([0, 128, 255], np.uint8), (h, w))
    arrays = {"alpha": alpha, "raw_alpha": alpha, "foreground": fg, "background": bg, "trimap": trimap,
              "alpha_sigma": sigma}
    video._write_frame(tmp_path / "video", 7, fmt, arrays, {"frame": 7})
    (tmp_path / "one").mkdir()
    _core.write_matte_images(str(tmp_path / "one").encode(), alpha, fg, bg, sigma, np.zeros_like(fg), trimap, fmt)
    frame = video.frame_paths(tmp_path / "video", 7, fmt)
    for kind in ("alpha", "foreground", "background", "rgba", "trimap", "alpha_sigma"):
        ext = fmt if kind in ("alpha", "foreground", "background", "rgba") else "png"
        mine, one = frame[kind], tmp_path / "one" / f"{kind}.{ext}"
        assert mine.name == f"{kind}_0007.{ext}"
        if ext == "png":
            stored = [cv2.imread(str(p), cv2.IMREAD_UNCHANGED) for p in (mine, one)]  # the stored codes, undecoded
            assert stored[0].dtype == stored[1].dtype and stored[0].shape == stored[1].shape, kind
            np.testing.assert_array_equal(stored[0], stored[1], err_msg=kind)
        assert mine.read_bytes() == one.read_bytes(), kind
    assert stored[0].dtype == np.uint16  # (alpha_sigma: 16-bit)
    if fmt == "exr":  # 32-bit float layers: the values exactly
        np.testing.assert_array_equal(io.read_image(frame["alpha"])[..., 0], alpha)
        np.testing.assert_array_equal(io.read_image(frame["rgba"]), np.dstack([fg, alpha]))
    assert not list((tmp_path / "video").rglob("preview*"))  # no preview per frame, and the staging folder gone
    assert not [p for p in (tmp_path / "video" / ".staging").iterdir()]
