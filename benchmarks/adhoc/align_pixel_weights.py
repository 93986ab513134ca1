"""Tuning scenes only (issue 15, session 17): `pull --align` on `bench_calibrate.rig_faults`'s misregistered rig
with the focused sensors' rows dropped in the border the registration warp moved in (`pipeline.
sensor_pixel_weights`, what `pull` does) and without (the weights None: what `pull` did before).  Per tuning
scene, as bench_calibrate.py renders it (faults before the sensors' noise, the true camera's radii): frame
SAD /1000 of the ideal rig, of --align with and without the weights, the part of each in that border, and
the ratios to the ideal rig; then the mean and median ratio.

    .venv/bin/python benchmarks/adhoc/align_pixel_weights.py 0,1,2,3,4,5,6,7,8,9

Never run on the validation split.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import bench_calibrate  # noqa: E402
import common  # noqa: E402
import validation_split  # noqa: E402
from bench_validation import _render  # noqa: E402
from defocusmatte import calibrate, metrics, pipeline  # noqa: E402


def scene_keys(arg):
    """The scenes of a comma-separated argument as `misregistered_tuning_scene` takes them: tuning indices
    as ints, untextured_regions.py names as they are."""
    return [int(a) if a.isdigit() else a for a in arg.split(",")]


def misregistered_scenes(arg):
    """`misregistered_tuning_scene` of each scene of a comma-separated argument (`scene_keys`)."""
    for k in scene_keys(arg):
        yield misregistered_tuning_scene(k)


def aligned_pull(faulty, camera):
    """`pull --align` on the misregistered rig's sensors, the true camera's lens keys given."""
    return pipeline.pull(*faulty, camera=camera.to_dict(), options=pipeline.PullOptions(align=True))


def misregistered_tuning_scene(k, draw=0):
    """(spec, scene, the ideal rig's sensors, camera, the misregistered rig's sensors) of tuning scene k (an
    index of the tuning split, or a scene name of untextured_regions.py: ``"fN"`` its fine-weave scenes,
    ``"xN"`` the extended tuning scenes), as bench_calibrate.py renders them (`rig_faults` before the
    sensors' noise); `draw` > 0: both rigs' noise, and the misregistered rig's gains and cross-talk, drawn
    from seed spec.seed + draw (`bench_calibrate.rig_draw`; the faults' geometry stays the spec's)."""
    if isinstance(k, str):
        import untextured_regions

        spec = untextured_regions.scene_spec(k)
    else:
        spec = validation_split.scene_specs("tuning")[k]
    scene, _ = validation_split.build_scene(spec)
    sensors, camera = _render(scene, spec)
    ideal = common.render_thin_lens(scene, camera, seed=spec.seed)
    ideal_rig, faulty = bench_calibrate.rig_draw(spec, ideal, spec.seed + draw)
    return spec, scene, sensors if draw == 0 else ideal_rig, camera, faulty


def main(argv):
    ratios = {"weights": [], "none": []}
    with_weights = pipeline.sensor_pixel_weights
    for k in (int(a) for a in argv[0].split(",")):
        spec, scene, sensors, camera, faulty = misregistered_tuning_scene(k)
        given = metrics.sad(pipeline.pull(*sensors, camera=camera.to_dict()).alpha, scene.alpha)
        line = f"{spec.label:30s} ideal {given:6.3f}"
        for name, weights in (("weights", with_weights), ("none", lambda valid: None)):
            pipeline.sensor_pixel_weights = weights
            try:
                result = pipeline.pull(*faulty, camera=camera.to_dict(), options=pipeline.PullOptions(align=True))
            finally:
                pipeline.sensor_pixel_weights = with_weights
            *_, valid = calibrate.apply_camera(*faulty, result.registration)
            sad = metrics.sad(result.alpha, scene.alpha)
            border = float(np.abs(result.alpha - scene.alpha)[~valid].sum()) / 1000
            ratios[name].append(sad / given)
            line += f" | {name}: {sad:6.3f} (border {border:6.3f}) ratio {sad / given:5.2f}"
        print(line, flush=True)
    for name, r in ratios.items():
        print(f"{name}: mean ratio {np.mean(r):.2f}, median {np.median(r):.2f}, worst {np.max(r):.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
