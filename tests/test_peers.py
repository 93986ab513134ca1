"""Tests of the benchmark helpers benchmarks/peers.py and benchmarks/alphamatting.py."""
from __future__ import annotations


import numpy as np
import pytest

from benchmark_modules import benchmark_module as _benchmark_module


peers = _benchmark_module("peers")
alphamatting = _benchmark_module("alphamatting")


def _ramp_scene(height=48, width=64):
    """A red foreground over a blue background with a linear alpha ramp, in linear RGB."""
    columns = np.arange(width) / (width - 1.0)
    alpha = np.tile(np.clip((columns - 0.3) / 0.4, 0.0, 1.0), (height, 1))
    foreground, background = np.array([0.8, 0.15, 0.1]), np.array([0.05, 0.25, 0.7])
    image = alpha[:, :, None] * foreground + (1.0 - alpha[:, :, None]) * background
    trimap = np.full((height, width), 128, dtype=np.uint8)
    trimap[alpha == 0.0] = 0
    trimap[alpha == 1.0] = 255
    return image.astype(np.float32), trimap, alpha


def test_srgb_transfer_functions():
    np.testing.assert_allclose(peers.linear_to_srgb([0.0, 0.0031308, 0.18, 1.0]),
                               [0.0, 0.04045, 0.46135612, 1.0], atol=1e-6)
    # values outside [0, 1] are clipped
    np.testing.assert_allclose(peers.linear_to_srgb([-0.5, 2.0]), [0.0, 1.0], atol=1e-12)
    values = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose(alphamatting.srgb_to_linear(peers.linear_to_srgb(values)),
                               values, atol=1e-12)


def test_closed_form_recovers_a_ramp():
    pytest.importorskip("pymatting")
    image, trimap, alpha_true = _ramp_scene()
    alpha, seconds = peers.closed_form(image, trimap)
    assert alpha.shape == alpha_true.shape and alpha.dtype == np.float32
    assert seconds >= 0.0
    unknown = trimap == 128
    assert np.mean(np.abs(alpha - alpha_true)[unknown]) < 0.05
    # known pixels keep their trimap values
    np.testing.assert_allclose(alpha[trimap == 255], 1.0)
    np.testing.assert_allclose(alpha[trimap == 0], 0.0)


def test_peers_reject_bad_inputs():
    image, trimap, _ = _ramp_scene()
    with pytest.raises(ValueError, match="shape"):
        peers.closed_form(image, trimap[:, :-1])
    with pytest.raises(ValueError, match="unknown"):
        peers.closed_form(image, np.where(trimap == 128, 255, trimap).astype(np.uint8))
    with pytest.raises(ValueError, match="41"):
        peers.large_kernel(image[:20, :20], trimap[:20, :20])


def test_info_flow_returns_none_when_it_cannot_be_built(tmp_path, monkeypatch, capsys):
    empty_source = tmp_path / "no-sources"
    empty_source.mkdir()
    (empty_source / "CMakeLists.txt").write_text("message(FATAL_ERROR \"deliberately broken\")\n")
    (empty_source / "infoflow.cc").write_text("")
    monkeypatch.setattr(peers, "INFOFLOW_SOURCE_DIR", empty_source)
    image, trimap, _ = _ramp_scene()
    assert peers.info_flow(image, trimap, build_dir=tmp_path / "build") is None
    assert "info_flow unavailable" in capsys.readouterr().err


def test_loader_raises_data_unavailable_without_data(tmp_path, monkeypatch):
    missing = tmp_path / "missing"
    monkeypatch.setattr(alphamatting, "DATA_DIR", missing)
    assert alphamatting.available() is False
    with pytest.raises(alphamatting.DataUnavailable, match="missing"):
        alphamatting.load_scene("GT01")
    with pytest.raises(alphamatting.DataUnavailable):
        alphamatting.load_scenes()
    with pytest.raises(ValueError, match="unknown scene"):
        alphamatting.load_scene("GT99")


def test_loader_on_real_data_when_present():
    if not alphamatting.available():
        pytest.skip("alpha matting benchmark data not present")
    pytest.importorskip("pymatting")
    scene = alphamatting.load_scene("GT01", (160, 120))
    assert scene.alpha_gt.shape == scene.trimap.shape == (120, 160)
    assert scene.photo.shape == scene.foreground.shape == (120, 160, 3)
    assert scene.photo.dtype == scene.foreground.dtype == scene.alpha_gt.dtype == np.float32
    assert set(np.unique(scene.trimap)) <= {0, 128, 255}
    # the resampled trimap never contradicts the resampled ground truth
    assert np.all(scene.alpha_gt[scene.trimap == 255] > 0.999)
    assert np.all(scene.alpha_gt[scene.trimap == 0] < 0.001)
