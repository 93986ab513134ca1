"""defocusmatte-cli (the C++ tool): solve gives what the Python API gives; bad input exits 2."""
import glob
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from defocusmatte import io, simulate_sensors, solver, synth


def find_cli():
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


def test_cli_solve_matches_python(inputs, tmp_path):
    cli = find_cli()
    d, images, trimap = inputs
    out = tmp_path / "m"
    run = subprocess.run([cli, *cli_args(d, out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert {p.name for p in out.iterdir()} == {"alpha.png", "foreground.png", "background.png", "trimap.png",
                                               "rgba.png", "preview.png", "report.json"}
    ours = solver.solve(*images, trimap, 2.0, 2.0)
    alpha = io.read_grey(out / "alpha.png")
    np.testing.assert_allclose(alpha, ours.alpha, atol=2e-3)  # 16-bit quantisation, thread order
    report = json.loads((out / "report.json").read_text())
    assert report["iterations"] == ours.iterations and report["rf_px"] == 2.0
    assert np.array_equal(np.rint(io.read_grey(out / "trimap.png") * 255).astype(np.uint8), trimap)


@pytest.mark.parametrize("change, message", [
    (lambda a: a[:a.index("--trimap")] + a[a.index("--trimap") + 2:], "--trimap is required"),
    (lambda a: [x.replace("pinhole.exr", "missing.exr") for x in a], "not found"),
    (lambda a: [("0" if x == "2" else x) for x in a], "positive"),
    (lambda a: [("30" if x == "2" else x) for x in a], "quarter"),
    (lambda a: a + ["--bogus"], "unknown option"),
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
