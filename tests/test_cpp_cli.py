"""defocusmatte-cli (the C++ tool): solve gives what the Python API gives; bad input exits 2.

DEFOCUSMATTE_CLI=PATH runs these tests against another build of the tool (an
older commit's, to see which tests it fails).
"""
import glob
import importlib.metadata
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from defocusmatte import io, simulate_sensors, solver, synth


def find_cli():
    if os.environ.get("DEFOCUSMATTE_CLI"):
        return os.environ["DEFOCUSMATTE_CLI"]
    candidates = [Path(sys.executable).parent / "defocusmatte-cli", shutil.which("defocusmatte-cli")]
    root = Path(__file__).resolve().parents[1]
    candidates += sorted(glob.glob(str(root / "build" / "*" / "defocusmatte-cli")))
    found = [Path(c) for c in candidates if c and Path(c).is_file() and os.access(c, os.X_OK)]
    if found:  # the newest build: an installed copy and several build folders may coexist
        return str(max(found, key=lambda c: c.stat().st_mtime))
    if os.environ.get("CI"):
        pytest.fail("defocusmatte-cli is not installed")
    pytest.skip("defocusmatte-cli not built")


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli")
    scene = synth.noise_scene(48, 64, seed=3)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 2.0, 2.0)
    mixed = (scene.alpha > 0.004) & (scene.alpha < 0.996)
    band = cv2.dilate(mixed.astype(np.uint8), np.ones((9, 9), np.uint8)) > 0
    trimap = np.where(band, 128, np.where(scene.alpha > 0.5, 255, 0)).astype(np.uint8)
    for name, image in zip(("pinhole", "foreground", "background"), images):
        io.write_image(d / f"{name}.exr", image, bits=32)
    io.write_image(d / "trimap.png", trimap / 255.0, bits=8, encoding="linear")
    return d, [io.read_image(d / f"{n}.exr") for n in ("pinhole", "foreground", "background")], trimap


def cli_args(d, out, *extra):
    return ["solve", "--pinhole", str(d / "pinhole.exr"), "--foreground", str(d / "foreground.exr"),
            "--background", str(d / "background.exr"), "--trimap", str(d / "trimap.png"), "--rf", "2",
            "--rb", "2", "--out", str(out), "--quiet", *extra]


def test_cli_solve_with_the_model_preset_matches_the_solver_defaults(inputs, tmp_path):
    cli = find_cli()
    d, images, trimap = inputs
    out = tmp_path / "m"
    run = subprocess.run([cli, *cli_args(d, out, "--preset", "model")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert {p.name for p in out.iterdir()} == {"alpha.png", "foreground.png", "background.png", "trimap.png",
                                               "rgba.png", "preview.png", "alpha_sigma.png", "report.json",
                                               ".defocusmatte-output"}
    ours = solver.solve(*images, trimap, 2.0, 2.0)
    sigma = io.read_grey(out / "alpha_sigma.png", encoding="linear")
    np.testing.assert_allclose(sigma, ours.alpha_sigma, atol=2e-3)  # 16-bit, linear, 65535 = 1.0
    assert np.all(sigma[trimap != 128] == 0) and sigma[trimap == 128].max() > 0
    alpha = io.read_grey(out / "alpha.png")
    np.testing.assert_allclose(alpha, ours.alpha, atol=2e-3)  # 16-bit quantisation, thread order
    report = json.loads((out / "report.json").read_text())
    assert report["iterations"] == ours.iterations and report["rf_px"] == 2.0
    assert report["command"]["preset"] == "model"
    assert "step" not in run.stderr
    # --verbose: the solver's log lines, through the tool's own prefix
    loud = subprocess.run([cli, *cli_args(d, tmp_path / "v", "--preset", "model", "--verbose")], capture_output=True,
                          text=True)
    steps = [line for line in loud.stderr.splitlines() if " step " in line]
    assert loud.returncode == 0 and len(steps) >= report["iterations"] > 0
    assert all(line.startswith("defocusmatte-cli solve: [") for line in steps)
    assert np.array_equal(np.rint(io.read_grey(out / "trimap.png") * 255).astype(np.uint8), trimap)


def test_cli_solve_is_pull_given_the_same_trimap_without_post_processing(tmp_path):
    # issue 17: both front ends select the core's camera preset, and the CLI takes the pinhole's
    # background blur that pull derives from CAMERA.json (before: the CLI solved with the model
    # defaults, alpha up to 0.95 away from pull's)
    from defocusmatte import pipeline
    from defocusmatte.cli import main
    cli = find_cli()
    scene = synth.hair_scene(72, 96, seed=5)
    camera = synth.camera_for_radius(4.0, pinhole_fnumber=6.0)  # the pinhole blurs the background by ~1 px
    sensors = synth.render_thin_lens(scene, camera, samples=48, seed=1)
    sensors = synth.degrade(sensors, synth.DegradeOptions(read_noise=0.002), seed=2)
    d = tmp_path / "s"
    synth.write_scene(d, sensors, scene, camera)
    mixed = (scene.alpha > 0.004) & (scene.alpha < 0.996)
    band = cv2.dilate(mixed.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0
    trimap = np.where(band, 128, np.where(scene.alpha > 0.5, 255, 0)).astype(np.uint8)
    cv2.imwrite(str(tmp_path / "trimap.png"), trimap)
    images = ["--pinhole", str(d / "pinhole.png"), "--foreground", str(d / "foreground.png"),
              "--background", str(d / "background.png"), "--trimap", str(tmp_path / "trimap.png")]
    assert main(["pull", *images, "--camera", str(d / "camera.json"), "--no-post", "--out",
                 str(tmp_path / "py"), "--quiet"]) == 0
    cam = json.loads((d / "camera.json").read_text())
    rf, rb = pipeline.radii_from_camera(cam)
    blur = pipeline.pinhole_background_radius(cam)
    assert blur > 0.5
    run = subprocess.run([cli, "solve", *images, "--rf", repr(rf), "--rb", repr(rb), "--pinhole-bg-radius",
                          repr(blur), "--out", str(tmp_path / "cpp"), "--quiet"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    py_alpha, cpp_alpha = (io.read_grey(tmp_path / name / "alpha.png") for name in ("py", "cpp"))
    assert np.abs(py_alpha - 0.5)[trimap == 128].mean() > 0.1  # a matte, not the start
    np.testing.assert_allclose(cpp_alpha, py_alpha, atol=1e-3)
    for name in ("foreground.png", "background.png"):
        np.testing.assert_allclose(io.read_image(tmp_path / "cpp" / name), io.read_image(tmp_path / "py" / name),
                                   atol=2e-3)
    report = json.loads((tmp_path / "cpp" / "report.json").read_text())
    assert report["command"]["preset"] == "camera" and report["command"]["pinhole_bg_radius"] == blur


@pytest.mark.parametrize("name, values, codes", [
    ("t8.png", np.array([0, 1, 128, 254, 255], np.uint8), [0, 128, 128, 128, 255]),
    ("t16.png", np.array([0, 200, 32896, 65534, 65535], np.uint16), [0, 128, 128, 255, 255]),
    ("tf.exr", np.array([0.0, 0.001, 0.5, 0.99, 1.0], np.float32), [0, 0, 128, 128, 255]),
    ("t255.exr", np.array([0.0, 1.0, 128.0, 254.0, 255.0], np.float32), [0, 128, 128, 128, 255]),
])
def test_every_trimap_reader_applies_one_rule(inputs, tmp_path, name, values, codes):
    # issue 17: a share of full scale rounded to 8 bits, 0 background, 255 foreground, else unknown,
    # in the array reader of the Python API, pull's file reader and the C++ file reader alike
    # (before: uint16 65535 was foreground in one and unknown in another)
    from defocusmatte import trimap as trimap_module
    from defocusmatte.cli import _read_trimap
    d, _, band = inputs
    raw = np.resize(values, band.shape)
    expected = np.resize(np.array(codes, np.uint8), band.shape)
    path = tmp_path / name
    if name.endswith(".png"):
        cv2.imwrite(str(path), raw)
    else:
        io.write_image(path, np.repeat(raw[..., None], 3, axis=2), bits=32)
    np.testing.assert_array_equal(trimap_module.read_trimap(raw), expected)
    np.testing.assert_array_equal(_read_trimap(path), expected)
    args = with_option(cli_args(d, tmp_path / "m"), "--trimap", str(path))
    run = subprocess.run([find_cli(), *args, "--max-iterations", "1"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    np.testing.assert_array_equal(cv2.imread(str(tmp_path / "m" / "trimap.png"), cv2.IMREAD_UNCHANGED), expected)


@pytest.mark.parametrize("change, message", [
    (lambda a: a[:a.index("--trimap")] + a[a.index("--trimap") + 2:], "--trimap is required"),
    (lambda a: [x.replace("pinhole.exr", "missing.exr") for x in a], "not found"),
    (lambda a: [("0" if x == "2" else x) for x in a], "positive"),
    (lambda a: [("30" if x == "2" else x) for x in a], "quarter"),
    (lambda a: a + ["--bogus"], "unknown option"),
    (lambda a: a + ["--preset", "fast"], "--preset"),
    (lambda a: a + ["--pinhole-bg-radius", "-1"], "--pinhole-bg-radius"),
])
def test_cli_bad_input_exits_2(inputs, tmp_path, change, message):
    cli = find_cli()
    d, _, _ = inputs
    out = tmp_path / "m"
    run = subprocess.run([cli, *change(cli_args(d, out))], capture_output=True, text=True)
    assert run.returncode == 2 and message in run.stderr and len(run.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_rejects_a_trimap_without_unknown_pixels(inputs, tmp_path):
    cli = find_cli()
    d, _, trimap = inputs
    io.write_image(tmp_path / "t.png", np.zeros(trimap.shape, np.float32), bits=8, encoding="linear")
    args = cli_args(d, tmp_path / "m")
    args[args.index("--trimap") + 1] = str(tmp_path / "t.png")
    run = subprocess.run([cli, *args], capture_output=True, text=True)
    assert run.returncode == 2 and "no unknown" in run.stderr


# --- a well-made command-line tool -------------------------------------------------------------------
# Each test below fails on the tool of commit 6a989c5 (checked by running them with DEFOCUSMATTE_CLI
# set to its build), for the reason in its comment; rows marked "refused too" are guards of what the
# hand-written parser already got right.

SOLVE_OPTIONS = ["--pinhole", "--foreground", "--background", "--trimap", "--rf", "--rb", "--out", "--overwrite",
                 "--linear", "--srgb", "--threads", "--max-iterations", "--quiet", "--verbose", "--help", "--preset",
                 "--pinhole-bg-radius"]
BENCH_OPTIONS = ["--width", "--height", "--radius", "--threads", "--repeats", "--help"]
NOISE = ("Traceback", "terminate called", "what()", "Run with", "Abort")


def run_cli(*args, cwd=None, timeout=300):
    return subprocess.run([find_cli(), *args], capture_output=True, cwd=cwd, timeout=timeout)


def usage_error(run):
    """The one-line reason of a run that must exit with code 2."""
    err = run.stderr.decode(errors="replace").strip()
    assert run.returncode == 2, (run.returncode, err)
    assert len(err.splitlines()) == 1 and not any(word in err for word in NOISE), err
    return err


def option_lines(help_text):
    """{option: its help line(s)} of a CLI11 help page."""
    lines = help_text.splitlines()
    found = {}
    for i, line in enumerate(lines):
        for name in re.findall(r"(?:^\s+|,)(--[\w-]+)", line):
            rest = line + (" " + lines[i + 1] if i + 1 < len(lines) else "")
            found[name] = rest
    return found


def test_the_tool_answers_help_and_lists_its_commands():
    # old: `--help` printed a usage but not `--version`; `-h` for a command was an unknown option
    for flag in ("--help", "-h"):
        run = run_cli(flag)
        text = run.stdout.decode()
        assert run.returncode == 0 and not run.stderr, run.stderr
        assert "solve" in text and "bench-model" in text and "--version" in text


@pytest.mark.parametrize("command, options", [("solve", SOLVE_OPTIONS), ("bench-model", BENCH_OPTIONS)])
def test_every_command_answers_help_with_its_options_and_defaults(command, options):
    # old: `solve --help` was "unknown option --help", exit code 2
    run = run_cli(command, "--help")
    assert run.returncode == 0 and not run.stderr, run.stderr
    found = option_lines(run.stdout.decode())
    assert set(options) <= set(found), set(options) - set(found)
    for name, line in found.items():  # help text after the option's name and type
        assert len(re.split(r"\s{2,}", line.strip())) >= 2, line
    defaults = {"solve": ["--threads INT=0", "--max-iterations INT=60", "--preset TEXT:{camera,model}=camera"],
                "bench-model": ["--width INT=320", "--radius PX=6.7", "--repeats INT=21"]}[command]
    for default in defaults:
        assert default in run.stdout.decode()


def test_version_is_the_packages():
    # old: "unknown command '--version'", exit code 2
    import defocusmatte
    version = importlib.metadata.version("defocusmatte")
    assert defocusmatte.__version__ == version
    run = run_cli("--version")
    assert run.returncode == 0 and run.stdout.decode().strip() == f"defocusmatte-cli {version}", run


def with_option(args, key, *values):
    """`args` with option `key` set to `values` (replaced where present, else added)."""
    if key in args:
        i = args.index(key)
        return args[:i] + [key, *values] + args[i + 2:]
    return args + [key, *values]


@pytest.mark.parametrize("change, message", [
    (lambda a: with_option(a, "--threads", "-1"), "--threads"),            # old: accepted (all cores)
    (lambda a: with_option(a, "--threads", "2.7"), "--threads"),           # old: truncated to 2
    (lambda a: with_option(a, "--max-iterations", "0"), "--max-iterations"),  # old: accepted
    (lambda a: with_option(a, "--max-iterations", "2.5"), "--max-iterations"),  # old: truncated
    (lambda a: with_option(a, "--rf", "nan"), "--rf"),    # old: refused too (kept as a guard)
    (lambda a: with_option(a, "--rb", "inf"), "--rb"),    # old: refused too
    (lambda a: with_option(a, "--rb", "-2"), "--rb"),     # old: refused too
    (lambda a: a + ["--linear", "--srgb"], "--srgb"),     # old: refused too
    (lambda a: a + ["--bogus", "1"], "--bogus"),          # old: refused too
    (lambda a: a[:a.index("--out")] + a[a.index("--out") + 2:], "--out"),  # old: refused too
    (lambda a: a + ["--rf", "3"], "--rf"),                # old: the last one won
])
def test_bad_values_are_one_line_usage_errors(inputs, tmp_path, change, message):
    d, _, _ = inputs
    out = tmp_path / "m"
    err = usage_error(run_cli(*change(cli_args(d, out))))
    assert message in err and err.startswith("defocusmatte-cli solve: ")
    assert not out.exists()


@pytest.mark.parametrize("args", [[], ["bogus"], ["--bogus"], ["bench-model", "--width", "0"],
                                  ["bench-model", "--radius", "nan"], ["bench-model", "--threads", "-1"],
                                  ["bench-model", "--repeats", "1.5"]])
def test_usage_errors_of_the_tool_and_bench_model(args):
    # old: no command printed the usage (several lines); the bench-model values were cast to int
    err = usage_error(run_cli(*args))
    assert err.startswith("defocusmatte-cli")


# --- solve --out never loses a user's files (io/output_folder.h) ---------------------------------------

def tree(folder):
    folder = Path(folder)
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def no_staging_left(*folders):
    for f in folders:
        left = [p.name for p in Path(f).iterdir() if re.search(r"\.(staging|tmp|old|probe)-", p.name)]
        assert not left, left


def copy_inputs(d, to):
    to.mkdir(parents=True)
    for name in ("pinhole.exr", "foreground.exr", "background.exr", "trimap.png"):
        shutil.copy(d / name, to / name)
    return to


def test_a_users_folder_is_refused_even_with_overwrite(inputs, tmp_path):
    # old: the whole folder was deleted and replaced
    d, _, _ = inputs
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "holiday.jpg").write_bytes(b"mine")
    for extra in ([], ["--overwrite"]):
        err = usage_error(run_cli(*cli_args(d, mine, *extra)))
        assert "did not write" in err
    assert tree(mine) == {"holiday.jpg": b"mine"}
    no_staging_left(tmp_path)


def test_the_inputs_folder_is_refused(inputs, tmp_path):
    # old: the inputs were deleted (the matte replaced the folder)
    d = copy_inputs(inputs[0], tmp_path / "in")
    before = tree(d)
    err = usage_error(run_cli(*cli_args(d, d, "--overwrite")))
    assert "holds the input" in err or "did not write" in err
    assert tree(d) == before
    no_staging_left(tmp_path)


def test_the_working_folder_and_the_one_above_are_refused(inputs, tmp_path):
    # old: `--out .` deleted what the working folder held
    d, _, _ = inputs
    work = tmp_path / "work"
    work.mkdir()
    (work / "mine.txt").write_text("keep")
    for out in (".", "..", str(work)):
        err = usage_error(run_cli(*cli_args(d, out, "--overwrite"), cwd=work))
        assert "working folder" in err, err
    assert tree(work) == {"mine.txt": b"keep"}
    no_staging_left(work, tmp_path, tmp_path.parent)


def test_a_previous_matte_is_replaced_only_with_overwrite(inputs, tmp_path):
    # old: replaced without being asked
    d, _, _ = inputs
    out = tmp_path / "matte"
    out.mkdir()  # an empty folder is taken
    assert run_cli(*cli_args(d, out)).returncode == 0
    first = tree(out)
    assert ".defocusmatte-output" in first
    assert "--overwrite" in usage_error(run_cli(*cli_args(d, out)))
    assert tree(out) == first
    assert run_cli(*cli_args(d, out, "--overwrite", "--max-iterations", "1")).returncode == 0
    second = tree(out)
    assert set(second) == set(first) and second["alpha.png"] != first["alpha.png"]
    no_staging_left(tmp_path)
    (out / "my_notes.txt").write_text("keep")  # now the user's folder
    assert "my_notes.txt" in usage_error(run_cli(*cli_args(d, out, "--overwrite")))
    assert (out / "my_notes.txt").read_text() == "keep" and tree(out)["alpha.png"] == second["alpha.png"]


@pytest.mark.parametrize("bad", ["missing/m", "a_file/m", "a_file"])
def test_a_bad_out_is_refused_before_the_inputs_are_read(inputs, tmp_path, bad):
    # The trimap has no unknown pixels and the pinhole is missing: both would fail later (reading,
    # solving), so the --out message shows the folder was checked first.  old: "not found" won.
    d = copy_inputs(inputs[0], tmp_path / "in")
    (d / "pinhole.exr").unlink()
    (tmp_path / "a_file").write_text("keep")
    start = time.monotonic()
    err = usage_error(run_cli(*cli_args(d, tmp_path / bad)))
    assert time.monotonic() - start < 5
    assert "not found" not in err and ("does not exist" in err or "not a folder" in err), err
    assert (tmp_path / "a_file").read_text() == "keep"
    no_staging_left(tmp_path)


def test_a_trimap_without_unknown_pixels_loses_to_a_bad_out(inputs, tmp_path):
    # old: the solve ran and "no unknown pixels" won over the missing parent
    d, _, trimap = inputs
    io.write_image(tmp_path / "t.png", np.zeros(trimap.shape, np.float32), bits=8, encoding="linear")
    args = with_option(cli_args(d, tmp_path / "missing" / "m"), "--trimap", str(tmp_path / "t.png"))
    assert "does not exist" in usage_error(run_cli(*args))


def test_report_holds_the_version_and_the_inputs_with_any_name(inputs, tmp_path):
    # old: neither "version" nor "inputs" in report.json (and no JSON escaping)
    name = os.fsencode('in "quoted" \\ back\tslash é ') + b"\xff"  # not UTF-8 either
    d = copy_inputs(inputs[0], Path(os.fsdecode(os.fsencode(tmp_path) + b"/" + name)))
    out = tmp_path / "m"
    assert run_cli(*cli_args(d, out, "--threads", "1")).returncode == 0
    report = json.loads((out / "report.json").read_bytes())
    assert report["version"] == importlib.metadata.version("defocusmatte")
    for key in ("pinhole", "foreground", "background"):
        record = report["inputs"][key]
        assert os.fsencode(record["path"]) == os.fsencode(d / f"{key}.exr")
        assert record["bytes"] == (d / f"{key}.exr").stat().st_size
    assert report["command"]["threads"] == 1 and report["command"]["encoding"] == "auto"
    assert report["rf_px"] == 2.0 and report["width"] == 64


def sigint_caught(pid):
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    mask = int(re.search(r"^SigCgt:\s*([0-9a-f]+)", status, re.M).group(1), 16)
    return bool(mask & (1 << (signal.SIGINT - 1)))


def test_ctrl_c_exits_130_and_writes_nothing(inputs, tmp_path):
    # old: no SIGINT handler (the process died of the signal, leaving its ".tmp-" folder when writing)
    d, _, _ = inputs
    out = tmp_path / "m"
    proc = subprocess.Popen([find_cli(), *cli_args(d, out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while proc.poll() is None and not sigint_caught(proc.pid) and time.monotonic() < deadline:
        time.sleep(0.001)
    assert proc.poll() is None, "it ended without handling SIGINT"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 130 and err.decode().strip() == "defocusmatte-cli solve: interrupted", err
    assert not out.exists()
    no_staging_left(tmp_path)
