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
0.3 px; `pull` with no lens information within 1.2x of the SAD with the true camera.  The misregistered rig
(`rig_faults`) is judged over `ALIGN_DRAWS` draws of its gains, cross-talk and noise (`rig_draw`; its
geometry fixed), each against the ideal rig of the same draw: one draw's ratio moved by up to 17x on the
tuning split (docs/tuning_history.md, session 30), so the bar reads each scene's median over the draws.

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

BARS = {"radius": 0.03, "pinhole": 0.3, "sad_ratio": 1.2, "align_rms": 0.2, "colour": 0.02, "aligned_blind_ratio": 1.3,
        "bayer_psnr": 38.0}
ALIGN_DRAWS = 3  # noise draws of the misregistered rig per scene (draw 0: the scene's own seed)


def _psnr(a, b):
    return float(10.0 * np.log10(1.0 / max(float(np.mean((a - b) ** 2)), 1e-20)))


def linear_photograph(name):
    """An alphamatting photograph at its native size, its 8-bit sRGB decoded to linear float32 (H, W, 3)."""
    import cv2

    from defocusmatte.io import srgb_to_linear

    path = alphamatting._scene_paths(name, alphamatting.DATA_DIR)["Images"]
    srgb = cv2.cvtColor(cv2.imread(str(path), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB).astype(np.float64) / 255
    return srgb_to_linear(srgb).astype(np.float32)


def bayer_round_trip(names=alphamatting.ALL_SCENES):
    """Issue 15's Bayer bar: each alphamatting photograph (`linear_photograph`)
    recorded as a mosaic of each pattern and demosaiced by `bayer.demosaic`; per photograph the worst
    pattern's PSNR (peak 1) in linear values over the frame and over its outer 2-px strip, and in sRGB."""
    from defocusmatte import bayer
    from defocusmatte.io import linear_to_srgb8

    rows = []
    for name in names:
        linear = linear_photograph(name)
        strip = np.ones(linear.shape[:2], bool)
        strip[2:-2, 2:-2] = False
        worst = [np.inf, np.inf, np.inf]
        for pattern in bayer.PATTERNS:
            rgb = bayer.demosaic(bayer.mosaic(linear, pattern), pattern)
            worst = [min(worst[0], _psnr(rgb, linear)), min(worst[1], _psnr(rgb[strip], linear[strip])),
                     min(worst[2], _psnr(linear_to_srgb8(rgb) / 255.0, linear_to_srgb8(linear) / 255.0))]
        rows.append((f"{name} ({linear.shape[1]}x{linear.shape[0]})", *worst))
    body = [[r[0], f"{r[1]:.1f}", f"{r[2]:.1f}", f"{r[3]:.1f}"] for r in rows]
    lines = ["Bayer round trip (`bayer_round_trip`): each photograph recorded as a mosaic of each of the four "
             "patterns and demosaiced (`bayer.demosaic`, Malvar-He-Cutler); the worst pattern's PSNR (dB, peak 1). "
             "Bar: 38 dB.", "", table(["photograph", "linear, frame", "linear, outer 2 px", "sRGB 8-bit, frame"],
                                      body), ""]
    low = min(r[1] for r in rows)
    lines.append(f"- Linear PSNR: worst {low:.1f} dB, median {np.median([r[1] for r in rows]):.1f} dB (bar 38) -> "
                 f"**{'met' if low >= BARS['bayer_psnr'] else 'not met'}**")
    return "\n".join(lines)


def rig_faults(spec):
    """The misregistered rig of a scene, at the edges of issue 15's ranges: the background-focused sensor
    shifted 8 px in a random direction, rotated 3 deg and scaled 2 % (random signs), the foreground-focused
    one 5 px, 2 deg and 1.5 %; gains up to 5 % per channel and 3 % channel cross-talk on both."""
    rng = np.random.default_rng(spec.seed)
    shifts, rotations, scales = [(0.0, 0.0)], [0.0], [1.0]
    for length, degrees, scale in ((5.0, 2.0, 0.015), (8.0, 3.0, 0.02)):
        angle = rng.uniform(0, 2 * np.pi)
        shifts.append((length * np.cos(angle), length * np.sin(angle)))
        rotations.append(degrees * rng.choice([-1.0, 1.0]))
        scales.append(1.0 + scale * rng.choice([-1.0, 1.0]))
    return dict(shift_px=shifts, rotation_deg=rotations, scale=scales, random_gain=0.05, random_colour=0.03)


def fault_options(spec):
    """The spec's sensor degradation (its noise) with `rig_faults` added: the misregistered rig's."""
    import dataclasses

    return dataclasses.replace(spec.degrade_options(), **rig_faults(spec))


def rig_draw(spec, ideal, seed):
    """(the ideal rig's sensors, the misregistered rig's) of the ray-traced `ideal` images with the noise, and
    for the misregistered rig also the gains and cross-talk, of `seed` (`rig_faults`' geometry is the spec's
    own whatever the seed); seed = spec.seed gives the scene as bench_validation.py renders it."""
    from defocusmatte import synth

    return tuple(tuple(np.ascontiguousarray(s, np.float32) for s in synth.degrade(tuple(ideal), options, seed=seed))
                 for options in (spec.degrade_options(), fault_options(spec)))


def registration_errors(found, truth, pinhole):
    """(RMS px over a 4-px grid of the frame, colour error) per sensor of a registration `found` against the
    `truth` (synth.sensor_registration).  The colour error is over the scene's own colours (2000 pinhole
    pixels): the mean |found map - true map| of the sensor's colours, over their mean value."""
    h, w = pinhole.shape[:2]
    ys, xs = np.mgrid[0:h:4, 0:w:4]
    points = np.stack([xs.ravel(), ys.ravel(), np.ones(xs.size)])
    pixels = pinhole.reshape(-1, 3).astype(np.float64)
    colours = pixels[np.random.default_rng(0).choice(len(pixels), 2000, replace=False)]
    out = {}
    for name in ("foreground", "background"):
        a, b = (np.array(m[name]) @ points for m in (found["align"], truth["align"]))
        rms = float(np.sqrt(((a[:2] / a[2] - b[:2] / b[2]) ** 2).sum(axis=0).mean()))
        # the sensor's colours of those pinhole colours, mapped back by the found map
        ct, cf = np.array(truth["colour"][name]), np.array(found["colour"][name])
        sensor = (colours - ct[:, 3]) @ np.linalg.inv(ct[:, :3]).T
        back = sensor @ cf[:, :3].T + cf[:, 3]
        out[name] = (rms, float(np.abs(back - colours).mean() / colours.mean()))
    return out


def measure_scene(spec, pull=True):
    from defocusmatte import calibrate, metrics, pipeline

    scene, _ = split_module.build_scene(spec)
    sensors, camera = _render(scene, spec)
    rf, rb = camera.radii()
    p = camera.pinhole_background_radius()
    c = calibrate.estimate_radii(*sensors)
    row = {"scene": spec.label, "rf": rf, "rb": rb, "p": p, "fit": c,
           "rf_err": c.rf.value / rf - 1, "rb_err": c.rb.value / rb - 1, "p_err": c.pinhole_bg.value - p}
    # the same scene through a misregistered rig (faults before the sensors' noise), registered
    from defocusmatte import synth
    ideal = common.render_thin_lens(scene, camera, seed=spec.seed)
    faulty = rig_draw(spec, ideal, spec.seed)[1]
    truth = synth.sensor_registration(fault_options(spec), scene.alpha.shape, seed=spec.seed)
    found = calibrate.register(*faulty)
    row["registration"] = registration_errors(found, truth, sensors[0])
    if pull:
        estimated = pipeline.pull(*sensors)
        given = pipeline.pull(*sensors, camera=camera.to_dict())
        row["sad_estimated"] = metrics.sad(estimated.alpha, scene.alpha)
        row["sad_given"] = metrics.sad(given.alpha, scene.alpha)
        row["sad_ratio"] = row["sad_estimated"] / max(row["sad_given"], 1e-12)
        aligned, blind = [], []  # per draw: (SAD, over the ideal rig's of the same draw)
        for draw in range(ALIGN_DRAWS):
            ideal_rig, faulty_rig = rig_draw(spec, ideal, spec.seed + draw)
            reference = row["sad_given"] if draw == 0 else metrics.sad(
                pipeline.pull(*ideal_rig, camera=camera.to_dict()).alpha, scene.alpha)
            for out, options in ((aligned, {"camera": camera.to_dict()}), (blind, {})):
                result = pipeline.pull(*faulty_rig, options=pipeline.PullOptions(align=True), **options)
                sad = metrics.sad(result.alpha, scene.alpha)
                out.append((sad, sad / max(reference, 1e-12)))
        row["aligned_draws"], row["aligned_blind_draws"] = aligned, blind
        row["sad_aligned"], row["sad_aligned_blind"] = aligned[0][0], blind[0][0]
        row["aligned_ratio"] = float(np.median([r for _, r in aligned]))
        row["aligned_blind_ratio"] = float(np.median([r for _, r in blind]))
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
    if rows:
        lines += ["", "Registration (`calibrate.register`, no lens information) of the same scene through a "
                  "misregistered rig (`rig_faults`: background-focused sensor 8 px / 3 deg / 2 %, "
                  "foreground-focused 5 px / 2 deg / 1.5 %, gains up to 5 %, 3 % cross-talk; applied before "
                  "the sensors' noise), against the truth (`synth.sensor_registration`): RMS px over the "
                  "frame and colour error (over the scene's own colours, relative to their mean)" + ("; then `pull --align --camera` and "
                  "`pull --align` with no lens information on it, frame SAD over the ideal rig's (`pull --camera`), "
                  f"over {ALIGN_DRAWS} draws of the rig's gains, cross-talk and noise (`rig_draw`, seeds spec.seed + "
                  "0, 1, ...; its geometry and so the registration columns are draw 0's), each over the ideal rig "
                  "of the same draw; SAD columns draw 0, ratios per draw and their median"
                  if pull else "") + ". Bars: 0.2 px RMS, 2 %" + (", `pull --align` with no lens information within "
                  f"{BARS['aligned_blind_ratio']}x (each scene's median over the draws)" if pull else "") + ".", ""]
        headers = ["scene", "fg RMS px", "fg colour", "bg RMS px", "bg colour"] + \
            (["SAD, --align --camera", "SAD, ideal rig", "ratio per draw (median)", "SAD, --align, no lens info",
              "ratio per draw (median)"] if pull else [])
        body = []
        for r in rows:
            reg = r["registration"]
            line = [r["scene"]] + [v for name in ("foreground", "background")
                                   for v in (f"{reg[name][0]:.3f}", f"{100 * reg[name][1]:.2f} %")]
            if pull:
                per_draw = lambda draws, median: " / ".join(fmt(q) for _, q in draws) + f" ({fmt(median)})"  # noqa: E731
                line += [fmt(r["sad_aligned"]), fmt(r["sad_given"]), per_draw(r["aligned_draws"], r["aligned_ratio"]),
                         fmt(r["sad_aligned_blind"]), per_draw(r["aligned_blind_draws"], r["aligned_blind_ratio"])]
            body.append(line)
        lines += [table(headers, body), ""]
        rms = max(v[0] for r in rows for v in r["registration"].values())
        colour = max(v[1] for r in rows for v in r["registration"].values())
        lines.append(f"- Alignment: worst {rms:.3f} px RMS (bar 0.2) -> **{'met' if rms <= BARS['align_rms'] else 'not met'}**; "
                     f"colour maps: worst {100 * colour:.2f} % (bar 2 %) -> "
                     f"**{'met' if colour <= BARS['colour'] else 'not met'}**")
        if pull:
            ratios = np.array([r["aligned_ratio"] for r in rows])
            every = np.array([q for r in rows for _, q in r["aligned_draws"]])
            lines.append(f"- `pull --align --camera` on the misregistered rig over `pull --camera` on the ideal one, "
                         f"per-scene medians: mean {ratios.mean():.2f}, median {np.median(ratios):.2f}, worst "
                         f"{ratios.max():.2f} (over all {every.size} draws: median {np.median(every):.2f}, worst "
                         f"{every.max():.2f})")
            blind = np.array([r["aligned_blind_ratio"] for r in rows])
            every = np.array([q for r in rows for _, q in r["aligned_blind_draws"]])
            within = int(np.sum(blind <= BARS["aligned_blind_ratio"]))
            lines.append(f"- `pull --align` with no lens information on the misregistered rig over `pull --camera` on "
                         f"the ideal one, per-scene medians: mean {blind.mean():.2f}, median {np.median(blind):.2f}, "
                         f"worst {blind.max():.2f}; within {BARS['aligned_blind_ratio']}x on {within} of {len(rows)} "
                         f"scenes (bar: every scene) -> **{'met' if within == len(rows) else 'not met'}**; over all "
                         f"{every.size} draws within it on {int(np.sum(every <= BARS['aligned_blind_ratio']))}, worst "
                         f"{every.max():.2f}")
    if len(rows) < (4 if quick else len(specs)):
        lines.append(f"- {len(rows)} of {len(specs)} scenes (time budget).")
    lines += ["", bayer_round_trip(alphamatting.ALL_SCENES[:4] if quick else alphamatting.ALL_SCENES)]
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
