"""The trimap's segmentation stage (issue 19), chosen on the TUNING split only.

For every tuning scene (``validation_split.scene_specs("tuning")``, rendered
as ``bench_validation`` renders them): the automatic trimap with the
segmentation off, and on with each band width given,
then `pull` on that trimap (camera.json given, product defaults otherwise).
The variants: the stage off, on without its ratio test, and on (with the
ratio test) for each band width given.
Prints wrong known pixels (%), the unknown share and pull's post-processed
frame SAD (/1000) against pymatting closed form with the user trimap.

    .venv/bin/python benchmarks/adhoc/trimap_segment.py --bands 3,6,10
    .venv/bin/python benchmarks/adhoc/trimap_segment.py --extended --no-pull

``--extended`` takes, instead of the ten tuning scenes, every tuning matte
over every tuning background (60 scenes) under conditions drawn from seed
777 in the split's ranges: still only tuning material, more of it.

Never run this on the validation split: that split only judges.
"""
from __future__ import annotations

import argparse
import dataclasses
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import bench_validation  # noqa: E402
import peers  # noqa: E402
import validation_split  # noqa: E402
from defocusmatte import metrics, pipeline, trimap  # noqa: E402


def extended_specs():
    """Every tuning matte over every tuning background, capture drawn from seed 777."""
    rng = np.random.default_rng(777)
    specs = []
    for matte in validation_split.TUNING_MATTES:
        for background in validation_split.backgrounds("tuning"):
            specs.append(validation_split.SceneSpec(
                "tuning", len(specs), matte, background, float(rng.uniform(*validation_split.RB_RANGE)),
                float(rng.uniform(*validation_split.NOISE_RANGE)),
                float(rng.uniform(*validation_split.PINHOLE_FNUMBER_RANGE)), 5_000_000 + len(specs)))
    return specs


def variants(bands):
    yield "off", {"segment": False}
    yield "no ratio test", {"segment_ratio_test": False}
    for band in bands:
        yield f"band {band:g}", {"segment_band": band}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bands", default="6", help="comma-separated segment_band values (px)")
    parser.add_argument("--no-pull", action="store_true", help="trimap figures only")
    parser.add_argument("--extended", action="store_true", help="the 60 extended tuning scenes")
    args = parser.parse_args(argv)
    bands = [float(v) for v in args.bands.split(",")]
    table = {}
    for spec in extended_specs() if args.extended else validation_split.scene_specs("tuning"):
        scene, user = validation_split.build_scene(spec)
        sensors, camera = bench_validation._render(scene, spec)
        camera = camera.to_dict()
        rf, rb = pipeline.radii_from_camera(camera)
        closed_form = metrics.sad(peers.PEERS["closed_form"](sensors[0], user)[0], scene.alpha)
        base = pipeline.trimap_options_for(None, pipeline.real_camera_solve_options(None, camera))
        for name, change in variants(bands):
            tri = trimap.trimap_from_defocus(*sensors, rf, rb, dataclasses.replace(base, **change))
            errors = metrics.trimap_errors(tri, scene.alpha)
            ratio = float("nan")
            if not args.no_pull:
                result = pipeline.pull(*sensors, camera=camera, trimap=tri)
                ratio = metrics.sad(result.alpha, scene.alpha) / closed_form
            table.setdefault(name, []).append((errors["known_wrong"], errors["unknown_share"], ratio))
            print(f"{spec.label:32s} {name:20s} wrong {100 * errors['known_wrong']:5.2f} % "
                  f"unknown {errors['unknown_share']:.2f} SAD / closed form {ratio:.2f}", flush=True)
    print("\nvariant              worst wrong %  mean unknown  mean ratio  worst ratio  wins")
    for name, rows in table.items():
        wrong, unknown, ratio = (np.array(v) for v in zip(*rows))
        print(f"{name:20s} {100 * wrong.max():12.2f} {unknown.mean():13.2f} {ratio.mean():11.2f} "
              f"{ratio.max():12.2f} {int(np.sum(ratio < 1)):5d}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
