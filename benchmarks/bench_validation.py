"""The validation protocol of issue 19: `pull` against closed-form matting on a
split fixed in ``benchmarks/validation_split.py`` (choose on "tuning", judge on
"validation").

    .venv/bin/python benchmarks/bench_validation.py --split validation [--quick] [--bayer RGGB] [--out FILE.md]
    .venv/bin/python benchmarks/run_all.py --only validation    # both splits into BENCHMARKS.md

Per scene (a real alphamatting matte over a background of its split, ray-traced
by the thin-lens renderer under the scene's drawn r_B, noise and pinhole
f-number; the camera's CAMERA.json given to `pull`):

* `pull` with its automatic trimap, and `pull` with the user trimap (the
  benchmark's Trimap1, conservatively scaled to the frame), with the product's
  defaults.  Each call gives both the post-processed alpha (what `pull`
  returns) and the raw solve (``PullResult.raw_alpha``: exactly what
  ``PullOptions(post_process=False)`` returns, from the same solve);
* each peer (default: pymatting's closed form) on the pinhole image with the
  user trimap, raw, and passed through the same post step
  (``defocusmatte.post.post_process`` with ``PostOptions()``, the user trimap and
  the radius `pull` uses);
* frame SAD (``metrics.sad`` over the whole frame, /1000), its ratio to the
  peer's (< 1: we are better), like for like: raw against raw, post-processed
  against post-processed, and the shipped `pull` (post-processed) against the
  raw peer -- the comparison of the hold-out and of issue 19's bars;
* the automatic trimap's wrong known pixels (``metrics.trimap_errors``: called
  foreground where alpha_gt < 0.95, background where alpha_gt > 0.05);
* seconds of each call.

Then the mean ratio, the worst ratio and the number of scenes where we beat each
peer; and the split's noise-on-noise scene (`pull`, automatic trimap, against
the peer given the true band trimap: mixed pixels grown by 4 px).

With ``--bayer PATTERN`` every sensor image (noise included) is recorded as that
Bayer mosaic and demosaiced (`defocusmatte.bayer.demosaic`, as ``pull --bayer``
does) before `pull` and the peers read it, and `pull` is told so
(``TrimapOptions.demosaiced``, as ``pull --bayer`` sets it); the JSON goes to
``<split>-bayer.json``; ``--untold`` leaves `pull` untold (``<split>-bayer-untold.json``).
Not part of run_all.

Needs ``../shared/data/alphamatting`` and the bench extra; without the data it
says so and exits 0.
"""
from __future__ import annotations

import argparse
import os
import shlex
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import common  # noqa: E402
from common import log, table  # noqa: E402
import validation_split as split_module  # noqa: E402

DEFAULT_PEERS = ("closed_form",)
#: The issue 19 bars (validation split), for the verdict lines.
BARS = {"auto_mean": 0.8, "auto_worst": 1.5, "auto_wins": 0.75, "user_mean": 0.7, "user_worst": 1.1,
        "trimap_wrong": 0.02, "noise_factor": 3.0}


def _first_line(error):
    if isinstance(error, common.OverBudget):
        return common.SKIPPED
    text = str(error).strip()
    return f"{type(error).__name__}: {text.splitlines()[0] if text else ''}"[:200]


BAYER = None  # --bayer: the pattern every sensor is recorded in and demosaiced from (None: RGB sensors)
TELL_PULL = True  # with BAYER: pull is told its sensors were demosaiced (--untold: not, as before session 20)


def _render(scene, spec):
    from defocusmatte import bayer, synth

    camera = spec.camera()
    sensors = common.render_thin_lens(scene, camera, seed=spec.seed)
    if spec.noise > 0:
        sensors = tuple(synth.degrade(tuple(sensors), spec.degrade_options(), seed=spec.seed))
    sensors = tuple(np.ascontiguousarray(s, np.float32) for s in sensors)
    if BAYER:
        sensors = tuple(bayer.demosaic(bayer.mosaic(s, BAYER), BAYER) for s in sensors)
    return sensors, camera


def _pull(sensors, camera, trimap):
    from defocusmatte import pipeline

    options = None
    if BAYER and TELL_PULL:  # (as pull --bayer: the trimap allows for the demosaic's aliasing)
        options = pipeline.PullOptions(trimap=pipeline.trimap_module.TrimapOptions(demosaiced=True))
    start = time.perf_counter()
    result = pipeline.pull(*sensors, camera=camera.to_dict(), trimap=trimap, options=options)
    return result, time.perf_counter() - start


def _peer(name, sensors, trimap, radius):
    import peers
    from defocusmatte import post

    alpha, seconds = peers.PEERS[name](sensors[0], trimap)
    return alpha, post.post_process(alpha, trimap, post.PostOptions(), radius=radius), seconds


def run_scene(spec, peer_names, size=split_module.SIZE):
    """All measurements of one matte scene; a dict (see the module docstring)."""
    from defocusmatte import metrics

    scene, user = split_module.build_scene(spec, size)
    sensors, camera = _render(scene, spec)
    gt = scene.alpha
    rf, rb = camera.radii()
    row = {"spec": spec, "rf": rf, "rb": rb, "pinhole_blur": camera.pinhole_background_radius(),
           "user_unknown": float(np.mean(common.unknown_of(user)))}
    for key, trimap in (("auto", None), ("user", user)):
        result, seconds = _pull(sensors, camera, trimap)
        row[f"{key}_post"] = metrics.sad(result.alpha, gt)
        row[f"{key}_raw"] = metrics.sad(result.raw_alpha, gt)
        row[f"{key}_s"] = seconds
        if key == "auto":
            errors = metrics.trimap_errors(result.trimap, gt)
            row["trimap_wrong"] = errors["known_wrong"]
            row["trimap_fg_wrong"] = errors["fg_wrong"]
            row["trimap_bg_wrong"] = errors["bg_wrong"]
            row["auto_unknown"] = errors["unknown_share"]
    radius = max(result.rf, result.rb)  # the post step's radius, as pull uses it
    for name in peer_names:
        raw, processed, seconds = _peer(name, sensors, user, radius)
        row[f"{name}_raw"] = metrics.sad(raw, gt)
        row[f"{name}_post"] = metrics.sad(processed, gt)
        row[f"{name}_s"] = seconds
    return row


def run_noise_scene(spec, peer_names, size=split_module.SIZE):
    """The noise-on-noise scene: `pull` (automatic trimap) against each peer with the band trimap."""
    from defocusmatte import metrics

    scene, _ = split_module.build_scene(spec, size)
    sensors, camera = _render(scene, spec)
    gt = scene.alpha
    band = common.true_trimap(gt, 4)
    result, seconds = _pull(sensors, camera, None)
    errors = metrics.trimap_errors(result.trimap, gt)
    row = {"spec": spec, "rf": camera.radii()[0], "rb": camera.radii()[1],
           "pinhole_blur": camera.pinhole_background_radius(),
           "auto_post": metrics.sad(result.alpha, gt), "auto_raw": metrics.sad(result.raw_alpha, gt),
           "auto_s": seconds, "trimap_wrong": errors["known_wrong"], "auto_unknown": errors["unknown_share"]}
    for name in peer_names:
        raw, processed, peer_seconds = _peer(name, sensors, band, max(result.rf, result.rb))
        row[f"{name}_raw"] = metrics.sad(raw, gt)
        row[f"{name}_post"] = metrics.sad(processed, gt)
        row[f"{name}_s"] = peer_seconds
    return row


#: Where each run leaves its measurements as JSON (ignored by git), one file per split.
JSON_DIR = common.BENCH_DIR / "_work" / "validation"


def _jsonable(row):
    return {k: (dict(v.__dict__, background=None if v.background is None else v.background.__dict__)
                if k == "spec" else v) for k, v in row.items()}


def save_json(split, rows, noise_row, notes, quick):
    """Write the raw measurements of a split run to JSON_DIR/<split>[-quick].json."""
    import json

    JSON_DIR.mkdir(parents=True, exist_ok=True)
    tag = ("-bayer" if TELL_PULL else "-bayer-untold") if BAYER else ""
    path = JSON_DIR / f"{split}{tag}{'-quick' if quick else ''}.json"
    path.write_text(json.dumps({"commit": common.git_commit(), "split": split, "quick": bool(quick),
                                "rows": [_jsonable(r) for r in rows],
                                "noise": None if noise_row is None else _jsonable(noise_row),
                                "notes": notes}, indent=1))
    return path


def measure(split, quick=False, peer_names=DEFAULT_PEERS):
    """Run one split; returns (rows, noise_row or None, notes) and saves them (save_json)."""
    _warm_up(peer_names)
    specs = split_module.scene_specs(split)
    if quick:
        specs = specs[:2]
    rows, notes = [], []
    for spec in specs:
        if common.over_budget():
            notes.append(f"{spec.label} and later scenes: {common.SKIPPED}")
            break
        log(f"validation/{split}: scene {spec.index} {spec.label} (r_B {spec.rb_px:.2f} px, noise "
            f"{100 * spec.noise:.2f} %, pinhole f/{spec.pinhole_fnumber:.1f})")
        start = time.perf_counter()
        try:
            row = run_scene(spec, peer_names)
        except Exception as error:  # noqa: BLE001 - a failing scene is a result
            notes.append(f"{spec.label}: {_first_line(error)}")
            log(f"validation/{split}: {spec.label} FAILED: {_first_line(error)}")
            continue
        row["scene_s"] = time.perf_counter() - start
        rows.append(row)
    noise_row = None
    if common.over_budget():
        notes.append(f"noise-on-noise scene: {common.SKIPPED}")
    else:
        spec = split_module.noise_scene_spec(split)
        log(f"validation/{split}: noise-on-noise (r_B {spec.rb_px:.2f} px, noise {100 * spec.noise:.2f} %, "
            f"pinhole f/{spec.pinhole_fnumber:.1f})")
        try:
            noise_row = run_noise_scene(spec, peer_names)
        except Exception as error:  # noqa: BLE001
            notes.append(f"noise-on-noise: {_first_line(error)}")
    log(f"validation/{split}: measurements in {save_json(split, rows, noise_row, notes, quick)}")
    return rows, noise_row, notes


def _warm_up(peer_names):
    """Compile pymatting's kernels before any timing (not the infoflow build unless asked)."""
    import peers

    size = 41
    rows, columns = np.mgrid[0:size, 0:size] / (size - 1.0)
    image = np.stack([columns, rows, np.full((size, size), 0.5)], axis=2)
    trimap = np.full((size, size), 128, dtype=np.uint8)
    trimap[:, :size // 4] = 0
    trimap[:, -size // 4:] = 255
    for name in peer_names:
        peers.PEERS[name](image, trimap)


# --------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------

def _ratio(ours, theirs):
    if ours is None or theirs is None:
        return None
    return ours / theirs if theirs > 0 else float("inf")


#: (label, our key, the peer's key) of the like-for-like comparisons.
COMPARISONS = (
    ("`pull`, auto trimap, raw vs peer raw", "auto_raw", "raw"),
    ("`pull`, auto trimap, post vs peer post", "auto_post", "post"),
    ("`pull`, auto trimap, post (as shipped) vs peer raw", "auto_post", "raw"),
    ("`pull --trimap USER`, raw vs peer raw", "user_raw", "raw"),
    ("`pull --trimap USER`, post vs peer post", "user_post", "post"),
    ("`pull --trimap USER`, post (as shipped) vs peer raw", "user_post", "raw"),
)


def summary(rows, peer_name):
    """{comparison label: (mean ratio, worst ratio, worst scene, wins, scenes, median ratio)}.

    The median is there because one catastrophic scene (ratios of 100 and more
    over smooth tuning backgrounds) decides the mean on its own."""
    out = {}
    for label, ours, theirs in COMPARISONS:
        ratios = [(_ratio(r[ours], r[f"{peer_name}_{theirs}"]), r["spec"].label) for r in rows]
        ratios = [(v, name) for v, name in ratios if v is not None]
        if not ratios:
            continue
        worst = max(ratios)
        out[label] = (float(np.mean([v for v, _ in ratios])), worst[0], worst[1],
                      sum(1 for v, _ in ratios if v < 1.0), len(ratios),
                      float(np.median([v for v, _ in ratios])))
    return out


def report(split, rows, noise_row, notes, peer_names, quick=False):
    """The markdown of one split."""
    specs = split_module.scene_specs(split)
    mattes = ", ".join(split_module.mattes(split))
    grounds = ", ".join(b.label for b in split_module.backgrounds(split))
    out = [f"### Split: {split}{' (--quick: first two scenes)' if quick else ''}\n",
           f"Mattes: {mattes}. Backgrounds: {grounds}. {len(specs)} scenes "
           f"(`validation_split.scene_specs('{split}')`), {split_module.SIZE[0]}×{split_module.SIZE[1]}.\n"]

    cond = []
    for r in rows:
        s = r["spec"]
        cond.append([s.index, s.label, r["rf"], r["rb"], 100 * s.noise, s.pinhole_fnumber, r["pinhole_blur"],
                     r["user_unknown"], r["auto_unknown"], 100 * r["trimap_wrong"], 100 * r["trimap_fg_wrong"],
                     100 * r["trimap_bg_wrong"]])
    out += ["Capture conditions and the automatic trimap (wrong known pixels in %, `metrics.trimap_errors`):\n",
            table(["#", "scene", "r_F px", "r_B px", "noise %", "pinhole f/", "pinhole bg blur px",
                   "unknown (user)", "unknown (auto)", "auto known wrong %", "fg wrong %", "bg wrong %"], cond),
            ""]
    for peer in peer_names:
        sad_rows = []
        for r in rows:
            sad_rows.append([r["spec"].label, r[f"{peer}_raw"], r[f"{peer}_post"],
                             r["auto_raw"], _ratio(r["auto_raw"], r[f"{peer}_raw"]),
                             r["auto_post"], _ratio(r["auto_post"], r[f"{peer}_post"]),
                             _ratio(r["auto_post"], r[f"{peer}_raw"]),
                             r["user_raw"], _ratio(r["user_raw"], r[f"{peer}_raw"]),
                             r["user_post"], _ratio(r["user_post"], r[f"{peer}_post"]),
                             _ratio(r["user_post"], r[f"{peer}_raw"])])
        out += [f"Frame SAD (/1000) against **{peer}** given the user trimap; ratio = ours / {peer} "
                "(< 1: ours better). raw = no post step on either side; post = both through "
                "`post.post_process` (`PostOptions()`, the trimap each used); shipped = `pull`'s "
                f"post-processed alpha against the raw {peer}.\n",
                table(["scene", f"{peer} raw", f"{peer} post", "auto raw", "ratio raw", "auto post",
                       "ratio post", "ratio shipped", "user raw", "ratio raw", "user post", "ratio post",
                       "ratio shipped"], sad_rows), ""]
        summ = summary(rows, peer)
        out += [f"Summary against **{peer}** ({len(rows)} scenes):\n",
                table(["comparison", "mean ratio", "median ratio", "worst ratio", "worst scene", f"beats {peer} on"],
                      [[label, m, med, w, name, f"{wins} of {n}"]
                       for label, (m, w, name, wins, n, med) in summ.items()]),
                ""]
    time_rows = [[r["spec"].label, r["auto_s"], r["user_s"]] + [r[f"{p}_s"] for p in peer_names] + [r["scene_s"]]
                 for r in rows]
    if time_rows:
        means = ["**mean**"] + [float(np.mean([t[i] for t in time_rows])) for i in range(1, len(time_rows[0]))]
        out += ["Seconds (wall, one call at a time; the scene's total includes loading and rendering):\n",
                table(["scene", "pull auto s", "pull user s"] + [f"{p} s" for p in peer_names] + ["scene total s"],
                      time_rows + [means]), ""]
    if rows:
        wrong = max(rows, key=lambda r: r["trimap_wrong"])
        out.append(f"- Automatic trimap, wrong known pixels: mean {100 * np.mean([r['trimap_wrong'] for r in rows]):.2f} %, "
                   f"worst {100 * wrong['trimap_wrong']:.2f} % ({wrong['spec'].label}); "
                   f"{sum(1 for r in rows if r['trimap_wrong'] <= BARS['trimap_wrong'])} of {len(rows)} scenes "
                   f"at or under {100 * BARS['trimap_wrong']:.0f} %.")
        if "closed_form" in peer_names:
            summ = summary(rows, "closed_form")
            auto = summ.get(COMPARISONS[2][0])
            user = summ.get(COMPARISONS[5][0])
            if auto:
                out.append(f"- Issue 19 bar, `pull` (auto) against closed form with the user trimap (shipped vs raw): "
                           f"mean {auto[0]:.2f} (bar ≤ {BARS['auto_mean']}), worst {auto[1]:.2f} "
                           f"(bar ≤ {BARS['auto_worst']}), better on {auto[3]} of {auto[4]} "
                           f"(bar ≥ {BARS['auto_wins']:.0%}).")
            if user:
                out.append(f"- Issue 19 bar, `pull --trimap USER` against closed form (shipped vs raw): "
                           f"mean {user[0]:.2f} (bar ≤ {BARS['user_mean']}), worst {user[1]:.2f} "
                           f"(bar ≤ {BARS['user_worst']}).")
        out.append("")
    if noise_row is not None:
        s = noise_row["spec"]
        noise_rows = []
        for peer in peer_names:
            noise_rows.append([peer, noise_row["auto_raw"], noise_row[f"{peer}_raw"],
                               _ratio(noise_row[f"{peer}_raw"], noise_row["auto_raw"]),
                               noise_row["auto_post"], noise_row[f"{peer}_post"],
                               _ratio(noise_row[f"{peer}_post"], noise_row["auto_post"]),
                               _ratio(noise_row[f"{peer}_raw"], noise_row["auto_post"]),
                               noise_row["auto_s"], noise_row[f"{peer}_s"]])
        out += [f"Noise on noise (`synth.noise_scene`, seed {s.seed}, texture background; r_F {noise_row['rf']:.2f} / "
                f"r_B {noise_row['rb']:.2f} px, noise {100 * s.noise:.2f} %, pinhole f/{s.pinhole_fnumber:.1f} "
                f"(its background blur {noise_row['pinhole_blur']:.2f} px)): `pull` with its automatic trimap "
                f"(known wrong {100 * noise_row['trimap_wrong']:.2f} %, unknown {noise_row['auto_unknown']:.2f}) "
                "against the peer given the true band trimap. Here the factor is peer SAD / ours "
                f"(> 1: ours better; bar ≥ {BARS['noise_factor']:g}).\n",
                table(["peer", "pull raw", "peer raw", "factor raw", "pull post", "peer post", "factor post",
                       "factor shipped (pull post / peer raw)", "pull s", "peer s"], noise_rows), ""]
    if notes:
        out += ["Not measured:\n"] + [f"- {note}" for note in notes] + [""]
    return "\n".join(out)


PREAMBLE = (
    "The protocol of issue 19: the split is fixed in `benchmarks/validation_split.py` (its docstring is the "
    "rule) and was fixed before anything was tuned on it. **Tuning** (the only place any default may be "
    "chosen): the six mattes the project has tuned and benchmarked on since the start, over the five "
    "photographs its earlier tuning used and one of each procedural kind. **Validation** (judge only, never "
    "choose on it): the eleven mattes added later, over bundled scikit-image photographs no earlier choice "
    "saw and procedural backgrounds from other seeds. Procedural kinds in both: smooth sky (day to dusk), "
    "smooth gradient field, dim night scene with small lights, large out-of-focus wall, fine regular weave. "
    "Per scene, by Latin hypercube over the split: r_B 3–13 px, noise 0–2 % (shot; read a quarter; pinhole "
    "×2; the lowest stratum noise-free), pinhole f/8–16. Thin-lens ray tracer, 320×240, CAMERA.json given "
    "to `pull`; product defaults throughout. Peer: pymatting closed form on the sRGB pinhole image with the "
    "benchmark's user trimap (Trimap1 scaled conservatively).\n")
#: What has been chosen on the tuning split so far; update it with every default
#: that a tuning-split measurement changes (issue 19 §2), so the section says so.
TUNING_STATUS = ("Chosen on the tuning split since it was fixed (docs/tuning_history.md, the scripts there): the "
                 "segmentation stage of the automatic trimap and its colour start and background label "
                 "(sessions 8 and 9), the post-processing levels (session 10), the solver's geodesic start "
                 "over texture-less background (session 13), the camera preset's matting Laplacian (session "
                 "15), the post step's snap of alpha to its bounds (session 16), the trimap's mixed-colour "
                 "test of the definite foreground (session 18), the trimap's allowance for a demosaic's aliasing "
                 "and its agreement of three segmentation runs (session 20), the colour mixtures' minimum "
                 "share of the frame and the removal of cross_margin (session 21), the exact disk kernel and, with "
                 "a user trimap, the start at 1/2 over texture-less background (session 22). The defaults before "
                 "the split "
                 "existed were chosen on the six tuning mattes and five tuning photographs. Nothing has been "
                 "chosen on the validation split; each change was judged on it after it was committed.")


def run(quick=False, splits=("validation", "tuning"), peer_names=DEFAULT_PEERS):
    """The run_all section: both splits, validation first."""
    import alphamatting

    if not alphamatting.available(names=alphamatting.ALL_SCENES):
        return (f"**Skipped:** the seventeen alphamatting mattes are not at `{alphamatting.DATA_DIR}` "
                "(research data, not part of the repository).\n")
    parts = [PREAMBLE, TUNING_STATUS + "\n"]
    for split in splits:
        rows, noise_row, notes = measure(split, quick, peer_names)
        parts.append(report(split, rows, noise_row, notes, peer_names, quick))
    return "\n".join(parts)


def _command(argv):
    script = Path(sys.argv[0]).resolve()
    try:
        script = script.relative_to(common.REPO_ROOT)
    except ValueError:
        pass
    python = Path(sys.executable)
    try:
        python = python.relative_to(common.REPO_ROOT)
    except ValueError:
        pass
    return " ".join(shlex.quote(str(part)) for part in [python, script, *argv])


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--split", choices=split_module.SPLITS, default="validation")
    parser.add_argument("--quick", action="store_true", help="the first two scenes of the split (smoke run)")
    parser.add_argument("--peers", default=",".join(DEFAULT_PEERS),
                        help="comma-separated peers of benchmarks/peers.py (default closed_form)")
    from defocusmatte import bayer

    parser.add_argument("--bayer", choices=bayer.PATTERNS,
                        help="record every sensor as this Bayer mosaic and demosaic it before anything reads it")
    parser.add_argument("--untold", action="store_true",
                        help="with --bayer: do not tell pull its sensors were demosaiced (the trimap as for RGB)")
    parser.add_argument("--out", help="write the markdown here (default: stdout only)")
    args = parser.parse_args(argv)
    if args.untold and not args.bayer:
        parser.error("--untold needs --bayer")
    global BAYER, TELL_PULL
    BAYER, TELL_PULL = args.bayer, not args.untold
    peer_names = tuple(p.strip() for p in args.peers.split(",") if p.strip())
    import peers

    unknown = [p for p in peer_names if p not in peers.PEERS]
    if unknown:
        parser.error(f"unknown peer(s) {', '.join(unknown)}; choose from {', '.join(peers.PEERS)}")
    import alphamatting

    if not alphamatting.available(names=alphamatting.ALL_SCENES):
        print(f"bench_validation: skipped: the alphamatting data is not at {alphamatting.DATA_DIR}")
        return 0
    started, clock, load = common.now(), time.monotonic(), os.getloadavg()[0]
    rows, noise_row, notes = measure(args.split, args.quick, peer_names)
    body = report(args.split, rows, noise_row, notes, peer_names, args.quick)
    demosaiced = f", every sensor recorded as an {BAYER} mosaic and demosaiced" if BAYER else ""
    demosaiced += ", `pull` not told so" if BAYER and not TELL_PULL else ""
    text = (f"## Validation split (issue 19 protocol): {args.split}{demosaiced}\n\n"
            f"{common.provenance(_command(argv), started, time.monotonic() - clock, load)}\n\n{PREAMBLE}\n{TUNING_STATUS}\n\n{body}")
    print(text)
    if args.out:
        Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
