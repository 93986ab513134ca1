"""Issue 15's calibration bars: the radii `calibrate` measures from the three images, and `pull` with no lens
information against `pull` given the scene's true CAMERA.json.

    .venv/bin/python benchmarks/bench_calibrate.py [--split validation] [--no-pull] [--out FILE.md]
    .venv/bin/python benchmarks/run_all.py --only calibrate    # into BENCHMARKS.md

Per scene of the split (`validation_split.scene_specs`: a real alphamatting matte over a background,
ray-traced by the thin-lens renderer at the scene's r_B, noise and pinhole f-number, as bench_validation.py
renders it): `defocusmatte.calibrate.estimate_radii` on the three images against the camera's true r_F,
r_B and pinhole background blur (where a value was not fitted, the table says where it came from); then
`pull` (automatic trimap, defaults) with no lens information and with the true CAMERA.json, frame SAD /1000
against the ground truth and their ratio.  Bars (issue 15): radii within 3 %, the pinhole's blur within
0.3 px; `pull` with no lens information within 1.2x of the SAD with the true camera.

A measurement, not a tuning: calibrate's constants were set on synthetic scenes and the tuning split.
Needs ``../shared/data/alphamatting``; without it, says so and exits 0.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import alphamatting  # noqa: E402
import common  # noqa: E402
from common import fmt, table  # noqa: E402
import validation_split as split_module  # noqa: E402
from bench_validation import _render  # noqa: E402

BARS = {"radius": 0.03, "pinhole": 0.3, "sad_ratio": 1.2}


def measure_scene(spec, pull=True):
    from defocusmatte import calibrate, metrics, pipeline

    scene, _ = split_module.build_scene(spec)
    sensors, camera = _render(scene, spec)
    rf, rb = camera.radii()
    p = camera.pinhole_background_radius()
    c = calibrate.estimate_radii(*sensors)
    row = {"scene": spec.label, "rf": rf, "rb": rb, "p": p, "fit": c,
           "rf_err": c.rf.value / rf - 1, "rb_err": c.rb.value / rb - 1, "p_err": c.pinhole_bg.value - p}
    if pull:
        estimated = pipeline.pull(*sensors)
        given = pipeline.pull(*sensors, camera=camera.to_dict())
        row["sad_estimated"] = metrics.sad(estimated.alpha, scene.alpha)
        row["sad_given"] = metrics.sad(given.alpha, scene.alpha)
        row["sad_ratio"] = row["sad_estimated"] / max(row["sad_given"], 1e-12)
    return row


def _source(fit):
    return "" if fit.source == "fit" else f" ({fit.source.split(':')[0]})"


def measure(split, quick=False, pull=True):
    specs = list(split_module.scene_specs(split))
    rows = []
    for spec in specs[:4] if quick else specs:
        if common.over_budget():
            break
        rows.append(measure_scene(spec, pull))
        common.log(f"{rows[-1]['scene']}: rf {rows[-1]['rf_err']:+.1%} rb {rows[-1]['rb_err']:+.1%} "
                   f"p {rows[-1]['p_err']:+.2f} px" + (f", SAD ratio {rows[-1]['sad_ratio']:.2f}" if pull else ""))
    headers = ["scene", "r_F true", "r_F est", "error", "r_B true", "r_B est", "error", "pinhole blur true",
               "est", "error (px)"]
    if pull:
        headers += ["SAD, no lens info", "SAD, true camera", "ratio"]
    body = []
    for r in rows:
        c = r["fit"]
        line = [r["scene"], fmt(r["rf"]), fmt(c.rf.value) + _source(c.rf), f"{r['rf_err']:+.1%}", fmt(r["rb"]),
                fmt(c.rb.value) + _source(c.rb), f"{r['rb_err']:+.1%}", fmt(r["p"]),
                fmt(c.pinhole_bg.value) + _source(c.pinhole_bg), f"{r['p_err']:+.2f}"]
        if pull:
            line += [fmt(r["sad_estimated"]), fmt(r["sad_given"]), fmt(r["sad_ratio"])]
        body.append(line)
    lines = [table(headers, body), ""]
    if rows:
        radius_ok = sum(abs(r["rf_err"]) <= BARS["radius"] and abs(r["rb_err"]) <= BARS["radius"] for r in rows)
        pinhole_ok = sum(abs(r["p_err"]) <= BARS["pinhole"] for r in rows)
        lines.append(f"- Radii within 3 %: {radius_ok} of {len(rows)} scenes -> "
                     f"**{'met' if radius_ok == len(rows) else 'not met'}**")
        lines.append(f"- Pinhole blur within 0.3 px: {pinhole_ok} of {len(rows)} scenes -> "
                     f"**{'met' if pinhole_ok == len(rows) else 'not met'}**")
        if pull:
            ratios = np.array([r["sad_ratio"] for r in rows])
            lines.append(f"- `pull` with no lens information over `pull` with the true camera: mean "
                         f"{ratios.mean():.2f}, worst {ratios.max():.2f} (bar <= 1.2 on every scene) -> "
                         f"**{'met' if ratios.max() <= BARS['sad_ratio'] else 'not met'}**")
    if len(rows) < (4 if quick else len(specs)):
        lines.append(f"- {len(rows)} of {len(specs)} scenes (time budget).")
    return "\n".join(lines)


def run(quick=False):
    """The run_all section: the validation split."""
    if not alphamatting.available(names=alphamatting.ALL_SCENES):
        return (f"**Skipped:** the seventeen alphamatting mattes are not at `{alphamatting.DATA_DIR}` "
                "(research data, not part of the repository).\n")
    return __doc__.split("\n\n")[2].replace("\n", " ") + "\n\n" + measure("validation", quick) + "\n"


def main(argv=None):
    def no_pull(parser):
        parser.add_argument("--no-pull", action="store_true", help="the radii only (no pulls)")
    return common.split_table_main(argv, "bench_calibrate", __doc__.splitlines()[0],
                                   lambda args: measure(args.split, pull=not args.no_pull), no_pull)


if __name__ == "__main__":
    sys.exit(main())
