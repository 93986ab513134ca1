"""`defocusmatte pull` / `composite` end to end, and every kind of bad input."""
import json
import subprocess
import sys

import cv2
import numpy as np
import pytest

from defocusmatte import io, metrics, synth
from defocusmatte.cli import main

H, W = 96, 128


@pytest.fixture(scope="module")
def scene_dir(tmp_path_factory):
    """A small thin-lens (ray-traced) hair scene with mild noise, as files."""
    root = tmp_path_factory.mktemp("scene")
    scene = synth.hair_scene(H, W, seed=4)
    camera = synth.camera_for_radius(4.0)
    sensors = synth.render_thin_lens(scene, camera, samples=96, seed=1)
    sensors = synth.degrade(sensors, synth.DegradeOptions(read_noise=0.002), seed=2)
    synth.write_scene(root / "s", sensors, scene, camera)
    return root / "s"


def args_for(d, out, *extra):
    return ["pull", "--pinhole", str(d / "pinhole.png"), "--foreground", str(d / "foreground.png"),
            "--background", str(d / "background.png"), "--camera", str(d / "camera.json"),
            "--out", str(out), "--quiet", *extra]


def test_pull_end_to_end_with_automatic_trimap(scene_dir, tmp_path):
    out = tmp_path / "matte"
    assert main(args_for(scene_dir, out)) == 0
    names = {p.name for p in out.iterdir()}
    assert names == {"alpha.png", "foreground.png", "background.png", "trimap.png", "rgba.png",
                     "preview.png", "alpha_sigma.png", "report.json", ".defocusmatte-output"}
    alpha = io.read_grey(out / "alpha.png")
    gt = synth.read_scene(scene_dir).scene.alpha
    # alpha_sigma.png: 16-bit grey, 0 in the known regions, some doubt in the unknown one
    raw_sigma = cv2.imread(str(out / "alpha_sigma.png"), cv2.IMREAD_UNCHANGED)
    assert raw_sigma.dtype == np.uint16 and raw_sigma.ndim == 2 and raw_sigma.shape == gt.shape
    sigma_trimap = cv2.imread(str(out / "trimap.png"), cv2.IMREAD_UNCHANGED)
    assert np.all(raw_sigma[(sigma_trimap == 0) | (sigma_trimap == 255)] == 0)
    assert raw_sigma[sigma_trimap == 128].max() > 0 and raw_sigma.max() <= 65535 // 2 + 1
    report = json.loads((out / "report.json").read_text())
    assert report["trimap"]["source"] == "defocus" and report["iterations"] > 0
    assert set(report["seconds"]) >= {"trimap", "solve", "post", "total"}
    # far better than the trimap alone (unknown = 0.5) and than no matte at all
    trimap = io.read_image(out / "trimap.png", encoding="linear")[..., 0]
    assert set(np.unique(np.rint(trimap * 255)).astype(int)) <= {0, 128, 255}
    naive = np.where(trimap > 0.9, 1.0, np.where(trimap < 0.1, 0.0, 0.5))
    ours, baseline = metrics.sad(alpha, gt), metrics.sad(naive, gt)
    assert ours < 0.5 * baseline, (ours, baseline)
    # composite over a new background
    bg = tmp_path / "bg.png"
    io.write_image(bg, np.full((H, W, 3), 0.2, np.float32))
    assert main(["composite", "--matte", str(out), "--over", str(bg), "--out", str(tmp_path / "c.png"),
                 "--linear", "--quiet"]) == 0
    comp = io.read_image(tmp_path / "c.png")
    fg = io.read_rgb(out / "foreground.png", encoding="linear")
    expected = alpha[..., None] * fg + (1 - alpha[..., None]) * 0.2
    np.testing.assert_allclose(comp, expected, atol=2e-3)


def test_pull_with_user_trimap_and_radii(scene_dir, tmp_path):
    gt = synth.read_scene(scene_dir).scene.alpha
    trimap = np.where(gt > 0.99, 1.0, np.where(gt < 0.01, 0.0, 0.5)).astype(np.float32)
    io.write_image(tmp_path / "t.png", trimap, bits=8, encoding="linear")
    out = tmp_path / "m"
    a = args_for(scene_dir, out, "--trimap", str(tmp_path / "t.png"), "--no-post")
    i = a.index("--camera")
    a[i:i + 2] = ["--rf", "4.0", "--rb", "3.9"]
    assert main(a) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["trimap"]["source"] == "user" and report["rf_px"] == 4.0


def run_bad(args, tmp_path, capsys):
    out = tmp_path / "out"
    code = main([*args, "--out", str(out), "--quiet"] if "--out" not in args else args)
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert not out.exists() and not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]
    return err


def base(d):
    return ["pull", "--pinhole", str(d / "pinhole.png"), "--foreground", str(d / "foreground.png"),
            "--background", str(d / "background.png")]


def test_bad_input_gives_one_line_and_exit_2(scene_dir, tmp_path, capsys):
    d = scene_dir
    cam = json.loads((d / "camera.json").read_text())
    assert "not found" in run_bad([*base(d)[:2], str(tmp_path / "nope.png"), *base(d)[3:], "--rf", "3",
                                   "--rb", "3"], tmp_path, capsys)
    small = tmp_path / "small.png"
    io.write_image(small, np.zeros((H - 2, W, 3), np.float32))
    assert "differ in size" in run_bad([*base(d)[:4], str(small), *base(d)[5:], "--rf", "3", "--rb", "3"],
                                       tmp_path, capsys)
    grey = tmp_path / "grey.png"
    io.write_image(grey, np.zeros((H, W), np.float32))
    assert "RGB" in run_bad([*base(d)[:6], str(grey), "--rf", "3", "--rb", "3"], tmp_path, capsys)
    # a float file with a NaN (our writer refuses NaN, so write a PFM by hand)
    nan = tmp_path / "nan.pfm"
    bad = io.read_image(d / "pinhole.png")
    bad[3, 3, 0] = np.nan
    nan.write_bytes(f"PF\n{W} {H}\n-1.0\n".encode() + bad[::-1].astype("<f4").tobytes())
    assert "non-finite" in run_bad([*base(d)[:2], str(nan), *base(d)[3:], "--rf", "3", "--rb", "3"],
                                   tmp_path, capsys)
    assert "> 0" in run_bad([*base(d), "--rf", "0", "--rb", "3"], tmp_path, capsys)
    assert "quarter" in run_bad([*base(d), "--rf", "40", "--rb", "3"], tmp_path, capsys)
    assert "--rf and --rb together" in run_bad([*base(d), "--rf", "3"], tmp_path, capsys)
    lens_only = {k: v for k, v in cam.items() if k not in ("rf_px", "rb_px")}  # measured radii need no lens keys
    for key in ("focal_mm", "bg_depth_m"):
        broken = dict(lens_only)
        del broken[key]
        (tmp_path / "cam.json").write_text(json.dumps(broken))
        assert key in run_bad([*base(d), "--camera", str(tmp_path / "cam.json")], tmp_path, capsys)
    swapped = dict(cam, bg_depth_m=cam["fg_depth_m"] * 0.5)
    (tmp_path / "cam.json").write_text(json.dumps(swapped))
    assert "behind" in run_bad([*base(d), "--camera", str(tmp_path / "cam.json")], tmp_path, capsys)
    (tmp_path / "cam.json").write_text("{not json")
    assert "JSON" in run_bad([*base(d), "--camera", str(tmp_path / "cam.json")], tmp_path, capsys)
    for value, message in ((0.0, "no unknown"), (1.0, "no unknown"), (0.5, "no known")):
        io.write_image(tmp_path / "t.png", np.full((H, W), value, np.float32), bits=8, encoding="linear")
        assert message in run_bad([*base(d), "--rf", "3", "--rb", "3", "--trimap", str(tmp_path / "t.png")],
                                  tmp_path, capsys)
    io.write_image(tmp_path / "t.png", np.zeros((H, W + 1), np.float32), bits=8, encoding="linear")
    assert "trimap" in run_bad([*base(d), "--rf", "3", "--rb", "3", "--trimap", str(tmp_path / "t.png")],
                               tmp_path, capsys)
    assert run_bad(["pull", "--bogus"], tmp_path, capsys)


def test_existing_output_is_replaced_only_on_success(scene_dir, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    code = main([*base(scene_dir), "--rf", "0", "--rb", "3", "--out", str(out), "--quiet"])
    assert code == 2 and (out / "keep.txt").read_text() == "old"


def test_module_entry_point_exits_2_on_a_missing_argument():
    result = subprocess.run([sys.executable, "-m", "defocusmatte.cli", "pull"], capture_output=True, text=True)
    assert result.returncode == 2 and "required" in result.stderr
