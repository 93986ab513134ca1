"""The tuning / validation split of issue 19 (benchmarks/validation_split.py): fixed,
disjoint, complete; and benchmarks/bench_validation.py imports without ../shared."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from benchmark_modules import BENCHMARKS_DIR, benchmark_module as _benchmark_module


split = _benchmark_module("validation_split")
alphamatting = _benchmark_module("alphamatting")

#: The split as fixed on 2026-12-15 (issue 19); changing it invalidates every
#: validation figure recorded since, so this test pins it.
PINNED = {
    "tuning": [("GT14", "coffee"), ("GT01", "sky"), ("GT03", "hubble_deep_field"),
               ("GT10", "immunohistochemistry"), ("GT16", "fine"), ("GT05", "wall"), ("GT14", "chelsea"),
               ("GT01", "rocket"), ("GT03", "night"), ("GT10", "gradient")],
    "validation": [("GT23", "grass"), ("GT12", "night"), ("GT15", "stereo_motorcycle"), ("GT22", "wall"),
                   ("GT07", "retina"), ("GT09", "brick"), ("GT06", "sky"), ("GT20", "astronaut"),
                   ("GT17", "gravel"), ("GT19", "gradient"), ("GT18", "fine")],
}


def test_mattes_are_disjoint_and_cover_all_seventeen():
    tuning, validation = set(split.mattes("tuning")), set(split.mattes("validation"))
    assert len(tuning) == 6 and len(validation) == 11
    assert not tuning & validation
    assert tuning | validation == set(alphamatting.ALL_SCENES)
    assert len(alphamatting.ALL_SCENES) == 17
    # by provenance: the six tuned on since the start are the tuning split
    assert tuning == set(alphamatting.SCENES)


def test_backgrounds_do_not_overlap_between_splits():
    tuning = split.backgrounds("tuning")
    validation = split.backgrounds("validation")
    assert not {b.key for b in tuning} & {b.key for b in validation}
    assert not set(split.TUNING_PHOTOS) & set(split.VALIDATION_PHOTOS)
    # the photographs earlier tuning saw are all on the tuning side
    assert set(alphamatting.BACKGROUNDS) <= set(split.TUNING_PHOTOS)
    for backgrounds in (tuning, validation):
        assert {b.kind for b in backgrounds if b.kind != "photo"} == set(split.PROCEDURAL_KINDS)


def test_scenes_are_pinned_and_use_every_matte_and_background():
    for name in split.SPLITS:
        specs = split.scene_specs(name)
        assert [(s.matte, s.background.name) for s in specs] == PINNED[name]
        assert {s.matte for s in specs} == set(split.mattes(name))
        assert {s.background.key for s in specs} == {b.key for b in split.backgrounds(name)}
        assert len({s.seed for s in specs}) == len(specs)
    seeds = [{s.seed for s in split.scene_specs(n)} | {split.noise_scene_spec(n).seed} for n in split.SPLITS]
    assert not seeds[0] & seeds[1]


def test_capture_conditions_cover_the_ranges_by_the_rule():
    for name in split.SPLITS:
        specs = split.scene_specs(name)
        n = len(specs)
        for values, (low, high) in (([s.rb_px for s in specs], split.RB_RANGE),
                                    ([s.noise for s in specs], split.NOISE_RANGE),
                                    ([s.pinhole_fnumber for s in specs], split.PINHOLE_FNUMBER_RANGE)):
            strata = sorted(int((v - low) / (high - low) * n) for v in values)
            assert strata == list(range(n))  # each of the n strata exactly once
        assert min(s.noise for s in specs) == 0.0
        for s in specs:
            rf, rb = s.camera().radii()
            assert rb == pytest.approx(s.rb_px, abs=1e-6)
            assert s.camera().pinhole_fnumber == s.pinhole_fnumber


def test_split_is_stable_across_processes():
    code = ("import sys; sys.path.insert(0, %r); import validation_split as v; "
            "print(repr([(s.matte, s.background.key, round(s.rb_px, 9), round(s.noise, 9), "
            "round(s.pinhole_fnumber, 9)) for n in v.SPLITS for s in v.scene_specs(n)]))" % str(BENCHMARKS_DIR))
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
            for _ in range(2)]
    here = repr([(s.matte, s.background.key, round(s.rb_px, 9), round(s.noise, 9), round(s.pinhole_fnumber, 9))
                 for n in split.SPLITS for s in split.scene_specs(n)])
    assert runs[0] == runs[1] == here + "\n"


def test_procedural_backgrounds_are_images_and_differ_between_splits():
    images = {}
    for name in split.SPLITS:
        for b in split.backgrounds(name):
            if b.kind == "photo":
                continue
            image = split.background_image(b, (64, 48))
            assert image.shape == (48, 64, 3) and image.dtype == np.float32
            assert np.all(np.isfinite(image)) and image.min() >= 0.0 and image.max() <= 1.0
            again = split.background_image(b, (64, 48))
            np.testing.assert_array_equal(image, again)
            images[(name, b.kind)] = image
    for kind in split.PROCEDURAL_KINDS:
        assert not np.array_equal(images[("tuning", kind)], images[("validation", kind)])
    # a night scene is dim, a sky and a wall have no fine detail, the weave has
    assert np.median(images[("validation", "night")]) < 0.1
    detail = {k: float(np.mean(np.abs(np.diff(v, axis=1)))) for k, v in images.items()}
    assert detail[("validation", "fine")] > 5 * detail[("validation", "wall")]


def test_photo_backgrounds_load_when_scikit_image_is_present():
    pytest.importorskip("skimage")
    for name in split.TUNING_PHOTOS + split.VALIDATION_PHOTOS:
        image = split.background_image(split.BackgroundSpec("photo", name), (64, 48))
        assert image.shape == (48, 64, 3) and image.dtype == np.float32


def test_bench_validation_imports_and_skips_without_data(tmp_path, monkeypatch, capsys):
    bench = _benchmark_module("bench_validation")
    monkeypatch.setattr(alphamatting, "DATA_DIR", tmp_path / "missing")
    assert "Skipped" in bench.run(quick=True)
    assert bench.main(["--split", "validation", "--quick"]) == 0
    assert "skipped" in capsys.readouterr().out


def test_report_renders_ratios_like_for_like_from_fake_measurements(tmp_path, monkeypatch):
    bench = _benchmark_module("bench_validation")
    specs = split.scene_specs("tuning")[:2]
    rows = []
    for spec, ours in zip(specs, (0.5, 3.0)):
        rows.append({"spec": spec, "rf": 5.0, "rb": 5.0, "pinhole_blur": 0.6, "user_unknown": 0.1,
                     "auto_unknown": 0.3, "trimap_wrong": 0.01, "trimap_fg_wrong": 0.01, "trimap_bg_wrong": 0.0,
                     "auto_raw": 2 * ours, "auto_post": ours, "auto_s": 1.0, "user_raw": 0.4, "user_post": 0.3,
                     "user_s": 1.0, "closed_form_raw": 1.0, "closed_form_post": 0.5, "closed_form_s": 0.1,
                     "scene_s": 3.0})
    summ = bench.summary(rows, "closed_form")
    mean, worst, name, wins, count, median = summ["`pull`, auto trimap, post (as shipped) vs peer raw"]
    assert (mean, worst, name, wins, count, median) == (1.75, 3.0, specs[1].label, 1, 2, 1.75)
    assert summ["`pull`, auto trimap, post vs peer post"][:2] == (3.5, 6.0)  # post against post
    assert summ["`pull`, auto trimap, raw vs peer raw"][:2] == (3.5, 6.0)    # raw against raw
    text = bench.report("tuning", rows, None, [], ("closed_form",))
    assert specs[0].label in text and "median ratio" in text
    monkeypatch.setattr(bench, "JSON_DIR", tmp_path)
    assert bench.save_json("tuning", rows, None, [], True).name == "tuning-quick.json"
