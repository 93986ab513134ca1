"""Tuning scenes only (issues 17 and 19 §2): what each trimap stage does.
For the tuning split's ten scenes and the 30 extended tuning scenes over
procedural backgrounds (``pull_options_tuning.scene_names("smooth")``), the
automatic trimap as `pull` makes it, with the TrimapOptions overrides of each
option set given as JSON: wrong known pixels (%, `metrics.trimap_errors`) and
the unknown share, per scene, then the mean / worst wrong share, the number of
scenes over 2 % and the mean unknown share.  Renders are cached in CACHE_DIR.

    .venv/bin/python benchmarks/adhoc/trimap_ablation.py CACHE_DIR '{}' '{"grow_fg":0}' ...
    .venv/bin/python benchmarks/adhoc/trimap_ablation.py --judge-validation CACHE_DIR '{}'

Choose only on the tuning scenes.  ``--judge-validation`` prints the
validation split's eleven scenes instead, to judge a change already made
(e.g. the same command before and after it), never to choose one.
"""
from __future__ import annotations

import dataclasses
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import pull_options_tuning as tuning  # noqa: E402
from defocusmatte import metrics, pipeline, trimap  # noqa: E402


def _load_validation(name):
    import bench_validation
    import validation_split
    spec = validation_split.scene_specs("validation")[int(name[1:])]
    scene, _ = validation_split.build_scene(spec)
    sensors, camera = bench_validation._render(scene, spec)
    return spec.label, sensors, camera.to_dict(), scene.alpha, None


def scene(name, cache):
    path = os.path.join(cache, f"{name}.npz")
    if not os.path.exists(path):
        label, sensors, camera, gt, _ = (_load_validation if name[0] == "v" else tuning.load)(name)
        np.savez_compressed(path, label=label, sensors=np.stack(sensors), gt=gt, camera=json.dumps(camera))
    data = np.load(path)
    return str(data["label"]), list(data["sensors"]), json.loads(str(data["camera"])), data["gt"]


def main(argv):
    judge = argv[0] == "--judge-validation"
    argv = argv[1:] if judge else argv
    cache = argv[0]
    os.makedirs(cache, exist_ok=True)
    option_sets = [json.loads(a) for a in argv[1:]] or [{}]
    names = [f"v{k}" for k in range(11)] if judge else [f"t{k}" for k in range(10)] + tuning.scene_names("smooth")
    results = [[] for _ in option_sets]
    for name in names:
        label, sensors, camera, gt = scene(name, cache)
        rf, rb = pipeline.radii_from_camera(camera)
        solve_options = pipeline.real_camera_solve_options(None, camera)
        base = pipeline.trimap_options_for(None, solve_options)
        line = f"{name:4s} {label:30s}"
        for k, overrides in enumerate(option_sets):
            tri = trimap.trimap_from_defocus(*sensors, rf, rb, dataclasses.replace(base, **overrides))
            e = metrics.trimap_errors(tri, gt)
            results[k].append((100 * e["known_wrong"], 100 * e["unknown_share"]))
            line += f" | {100 * e['known_wrong']:5.2f} {100 * e['unknown_share']:4.1f}"
        print(line, flush=True)
    for k, rows in enumerate(results):
        wrong, unknown = np.array(rows).T
        print(f"set {k} {json.dumps(option_sets[k])}: wrong mean {wrong.mean():.3f} worst {wrong.max():.2f} "
              f"over 2 %: {int(np.sum(wrong > 2))} of {len(wrong)}, unknown mean {unknown.mean():.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
