"""Issue 18's refocus bar: `refocus` with the captured radii gives the captured
images back, on ray-traced scenes.

    .venv/bin/python benchmarks/bench_refocus.py [--split validation] [--out FILE.md]
    .venv/bin/python benchmarks/run_all.py --only refocus    # into BENCHMARKS.md

Per scene of the split (`validation_split.scene_specs`: a real alphamatting
matte over a background, ray-traced by the thin-lens renderer at the scene's
r_B and pinhole f-number, here noise-free so that the figure measures the
layers and the model, not the sensor noise): `pull` with the camera's
CAMERA.json and its automatic trimap, then `defocusmatte.refocus` of the
pulled layers (alpha as `pull` returns it, straight F, B) with each sensor's
captured radii -- (0, the pinhole's own background blur) for the pinhole,
(0, r_B) for the foreground-focused and (r_F, 0) for the background-focused
image -- against that sensor's image: mean |difference| over the RGB values
more than ceil(max(r_F, r_B)) px from the border (linear values in [0, 1]).
Bars (issue 18): pinhole <= 0.01, focused images <= 0.015.

A measurement, not a tuning: no default is chosen on it.  Needs
``../shared/data/alphamatting``; without it, says so and exits 0.
"""
from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import alphamatting  # noqa: E402
import common  # noqa: E402
from common import fmt, table  # noqa: E402
import validation_split as split_module  # noqa: E402

BARS = {"pinhole": 0.01, "foreground-focused": 0.015, "background-focused": 0.015}


def refocus_errors(sensors, camera):
    """(mean |refocus - sensor| per sensor name, the pull) for one scene's three images."""
    from defocusmatte import layers, pipeline

    result = pipeline.pull(*sensors, camera=camera.to_dict())
    rf, rb = result.rf, result.rb
    captured = {"pinhole": (0.0, camera.pinhole_background_radius()), "foreground-focused": (0.0, rb),
                "background-focused": (rf, 0.0)}
    m = int(math.ceil(max(rf, rb)))
    errors = {}
    for (name, (a, b)), image in zip(captured.items(), sensors):
        rendered = layers.refocus(result, a, b)
        errors[name] = float(np.mean(np.abs(rendered - image)[m:-m, m:-m]))
    return errors, result


def measure(split, quick=False):
    """(markdown table and verdict lines, worst per sensor) over the split's scenes (the first four with
    `quick`); scenes the time budget leaves out are listed as skipped."""
    rows, worst = [], {k: 0.0 for k in BARS}
    specs = list(split_module.scene_specs(split))
    for spec in specs[:4] if quick else specs:
        if common.over_budget():
            rows.append([spec.label, "-", "-"] + [common.SKIPPED] * len(BARS))
            continue
        spec = dataclasses.replace(spec, noise=0.0)
        scene, _ = split_module.build_scene(spec)
        camera = spec.camera()
        sensors = tuple(np.ascontiguousarray(s, np.float32) for s in common.render_thin_lens(scene, camera,
                                                                                              seed=spec.seed))
        errors, result = refocus_errors(sensors, camera)
        for k, v in errors.items():
            worst[k] = max(worst[k], v)
        rows.append([spec.label, fmt(result.rf), fmt(result.rb)] + [fmt(errors[k]) for k in BARS])
        common.log(" | ".join(rows[-1]))
    lines = [table(["scene", "r_F", "r_B", *(f"{k}: mean abs diff" for k in BARS)], rows), ""]
    for k, bar in BARS.items():
        lines.append(f"- {k}: worst {worst[k]:.4f} (bar <= {bar}) -> **{'met' if worst[k] <= bar else 'not met'}**")
    return "\n".join(lines), worst


def run(quick=False):
    """The run_all section: the validation split."""
    if not alphamatting.available(names=alphamatting.ALL_SCENES):
        return (f"**Skipped:** the seventeen alphamatting mattes are not at `{alphamatting.DATA_DIR}` "
                "(research data, not part of the repository).\n")
    intro = (__doc__.split("\n\n")[2].replace("\n", " ") + "\n\n")  # the paragraph that says what is measured
    return intro + measure("validation", quick)[0] + "\n"


def main(argv=None):
    return common.split_table_main(argv, "bench_refocus", __doc__.splitlines()[0],
                                   lambda args: measure(args.split)[0])


if __name__ == "__main__":
    sys.exit(main())
