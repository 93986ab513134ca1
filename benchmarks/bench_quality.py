"""Section "quality": real ground-truth mattes rendered as defocus scenes.

Scenes from the alpha matting benchmark (``benchmarks/alphamatting.py``): the
ground-truth alpha and a foreground estimated from the photograph, over a
textured photograph as background, ray-traced through the thin-lens rig at
r ~ 6.7 px with mild noise.  Our solver and the single-image peers of
``benchmarks/peers.py`` (on the pinhole image) are scored with the
benchmark's four errors.
"""
from __future__ import annotations

import numpy as np

import common
from common import log, table, verdict

RADIUS = 6.7
#: (label, trimap key) of every method, in table order.
USER, BAND, AUTO = "user", "band", "auto"


def _methods(peer_names, with_pull):
    methods = [("ours", USER)]
    for name in peer_names:
        methods += [(name, USER), (name, BAND)]
    if with_pull:
        methods += [("pull", AUTO), ("closed_form", AUTO)]
    return methods


def _pull_available():
    try:
        from defocusmatte import pipeline

        return callable(getattr(pipeline, "pull", None)), None
    except Exception as error:  # noqa: BLE001 - any import failure means "skip"
        return False, f"{type(error).__name__}: {error}"


def _render(scene, camera, rf, rb, seed):
    from defocusmatte import synth

    try:
        sensors, renderer = common.render_thin_lens(scene, camera, seed=seed), "thin lens"
    except ValueError as error:
        log(f"quality: thin-lens renderer refused ({error}); using the filter model")
        sensors, renderer = synth.ideal_sensors(scene, rf, rb), "filter model"
    return common.mild_noise(sensors, seed=seed), renderer


def _score(alpha, alpha_gt, trimap, seconds):
    from defocusmatte import metrics

    row = metrics.all_metrics(alpha, alpha_gt, common.unknown_of(trimap))
    row["frame_sad"] = metrics.sad(alpha, alpha_gt)
    row["seconds"] = float(seconds)
    return row


def run(quick=False):
    import alphamatting

    if not alphamatting.available():
        return (f"**Skipped:** the alpha matting benchmark data is not at "
                f"`{alphamatting.DATA_DIR}` (research data, not part of the repository; see "
                "`benchmarks/alphamatting.py`).\n")
    import peers
    from defocusmatte import metrics, synth

    size = (160, 120) if quick else (320, 240)
    names = alphamatting.SCENES[:2] if quick else alphamatting.SCENES
    rf, rb, camera = common.camera_radii_for(RADIUS)
    from defocusmatte import pipeline
    camera_options = {"pinhole_bg_radius": float(camera.pinhole_background_radius())}
    ours_options = pipeline.real_camera_solve_options(camera_options)
    log("quality: warming up the peers")
    has_info_flow = peers.warm_up()
    peer_names = [name for name in peers.PEERS if name != "info_flow" or has_info_flow]
    with_pull, pull_error = _pull_available()
    methods = _methods(peer_names, with_pull)
    results = {}      # (scene, method, trimap) -> metrics dict or None
    trimap_rows, notes, renderers = [], [], set()

    for index, name in enumerate(names):
        if common.over_budget():
            notes.append(f"{name} and later scenes: {common.SKIPPED}")
            break
        log(f"quality: {name}")
        loaded = alphamatting.load_scene(name, size)
        backdrop = alphamatting.BACKGROUNDS[index % len(alphamatting.BACKGROUNDS)]
        scene = synth.Scene(name, loaded.alpha_gt, loaded.foreground,
                            alphamatting.background(backdrop, size))
        sensors, renderer = _render(scene, camera, rf, rb, seed=index)
        renderers.add(renderer)
        gt = loaded.alpha_gt
        trimaps = {USER: loaded.trimap, BAND: common.true_trimap(gt, 4)}

        # our solve and the pull, one after the other in fresh processes, both with the options
        # pull uses for camera data (and the pinhole's background blur this camera has)
        jobs = [dict(images=sensors, trimap=trimaps[USER], rf=rf, rb=rb, options=ours_options)]
        if with_pull:
            jobs.append(dict(images=sensors, trimap=None, rf=rf, rb=rb, mode="pull", options=camera_options))
        log(f"quality: {name}: {len(jobs)} solve(s)")
        outcomes = common.run_jobs(jobs)
        for key, outcome in zip((USER,), outcomes):
            if isinstance(outcome, Exception):
                notes.append(f"{name}: our solve ({key} trimap): {_first_line(outcome)}")
            else:
                results[(name, "ours", key)] = _score(outcome["alpha"], gt, trimaps[key],
                                                      outcome["wall_s"])
        for peer in peer_names:
            for key in (USER, BAND):
                log(f"quality: {name} {peer}, {key} trimap")
                try:
                    outcome = peers.PEERS[peer](sensors[0], trimaps[key])
                except Exception as error:  # noqa: BLE001 - a peer failing is a result
                    outcome = None
                    notes.append(f"{name}: {peer} ({key}) failed: {_first_line(error)}")
                if outcome is not None:
                    results[(name, peer, key)] = _score(outcome[0], gt, trimaps[key], outcome[1])
        if with_pull:
            outcome = outcomes[1]
            if isinstance(outcome, Exception):
                notes.append(f"{name}: pull: {_first_line(outcome)}")
            else:
                auto = outcome["trimap"]
                trimaps[AUTO] = auto
                results[(name, "pull", AUTO)] = _score(outcome["alpha"], gt, auto,
                                                       outcome["wall_s"])
                errors = metrics.trimap_errors(auto, gt)
                user_errors = metrics.trimap_errors(trimaps[USER], gt)
                trimap_rows.append([name, errors["known_wrong"], errors["fg_wrong"],
                                    errors["bg_wrong"], errors["unknown_share"],
                                    user_errors["unknown_share"]])
                try:
                    alpha, seconds = peers.closed_form(sensors[0], auto)
                    results[(name, "closed_form", AUTO)] = _score(alpha, gt, auto, seconds)
                except Exception as error:  # noqa: BLE001
                    notes.append(f"{name}: closed_form (auto): {_first_line(error)}")

    body = _report(size, names, methods, results, trimap_rows, notes, renderers, rf, rb,
                   with_pull, pull_error, has_info_flow, ours_options)
    if with_pull:
        body += "\n" + (f"### Procedural scenes\n\n{common.SKIPPED}.\n" if common.over_budget()
                        else _procedural(size, camera, rf, rb, camera_options))
    return body


#: Procedural scenes of the unassisted comparison: (kind, background, seed).
PROCEDURAL = (("noise", "texture", 11), ("hair", "texture", 12))
NOISE_BAR = 3.0  # pull (auto) at least this many times lower SAD than closed form on noise-on-noise


def _procedural(size, camera, rf, rb, camera_options):
    """pull with its automatic trimap against closed form with the true band
    trimap (the stand-in for a user's) on ray-traced procedural scenes."""
    import peers
    from defocusmatte import metrics, synth

    rows, ratio = [], {}
    for kind, background, seed in PROCEDURAL:
        log(f"quality: procedural {kind}/{background}")
        scene = synth.make_scene(kind, size[1], size[0], seed=seed, background=background)
        sensors = common.mild_noise(common.render_thin_lens(scene, camera, seed=seed), seed=seed)
        band = common.true_trimap(scene.alpha, 4)
        outcome = common.run_jobs([dict(images=sensors, trimap=None, rf=rf, rb=rb, mode="pull",
                                        options=camera_options)])[0]
        alpha_cf, seconds_cf = peers.closed_form(sensors[0], band)
        cf = metrics.sad(alpha_cf, scene.alpha)
        if isinstance(outcome, Exception):
            rows.append([f"{kind} / {background}", _first_line(outcome), None, None, None, cf, seconds_cf, None])
            continue
        ours = metrics.sad(outcome["alpha"], scene.alpha)
        errors = metrics.trimap_errors(outcome["trimap"], scene.alpha)
        ratio[kind] = cf / ours if ours > 0 else float("inf")
        rows.append([f"{kind} / {background}", ours, errors["known_wrong"], errors["unknown_share"],
                     outcome["wall_s"], cf, seconds_cf, ratio[kind]])
    out = ["### Procedural scenes\n",
           f"`synth.make_scene` at {size[0]}×{size[1]}, ray-traced through the same thin-lens camera with "
           "the same mild noise. `pull` with its automatic trimap (the camera options above) against "
           "closed-form matting given the true band trimap (mixed pixels grown by 4 px), the stand-in "
           "for a user's trimap. SAD over the whole frame (/1000).\n",
           table(["scene", "pull (auto) SAD", "auto trimap known wrong", "auto unknown share", "pull s",
                  "closed_form (band) SAD", "closed_form s", "closed_form SAD / pull SAD"], rows), ""]
    if "noise" in ratio:
        out.append(f"- Bar: on noise-on-noise at least {NOISE_BAR:g}× lower SAD than closed form: "
                   f"{ratio['noise']:.2f}× → {verdict(ratio['noise'] >= NOISE_BAR)}.")
        out.append("")
    return "\n".join(out)


def _first_line(error):
    if isinstance(error, common.OverBudget):
        return common.SKIPPED
    text = str(error).strip()
    return f"{type(error).__name__}: {text.splitlines()[0] if text else ''}"[:200]


def _label(method, key):
    return f"{method} ({key})"


def _mean(values):
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def _report(size, names, methods, results, trimap_rows, notes, renderers, rf, rb, with_pull,
            pull_error, has_info_flow, ours_options):
    out = [
        f"Six scenes of the alpha matting benchmark (Rhemann et al. 2009, low-resolution "
        f"training set{'; the first two in --quick' if len(names) < 6 else ''}) at "
        f"{size[0]}×{size[1]}: ground-truth α and an ML-estimated foreground over a textured "
        f"scikit-image photograph, rendered by the {' / '.join(sorted(renderers))} renderer "
        f"(`camera_for_radius({RADIUS})`: r_F = {rf:.2f}, r_B = {rb:.2f} px) with mild noise "
        f"(shot {common.MILD_NOISE['shot_noise']}, read {common.MILD_NOISE['read_noise']}, "
        "pinhole twice as noisy). Trimaps: **user** = the benchmark's Trimap1; **band** = the "
        "ground truth's mixed pixels grown by 4 px; **auto** = the automatic trimap of "
        "`pipeline.pull` (trimap=None). Ours: `solver.solve` with the options `pull` uses for "
        f"camera data (`pipeline.real_camera_solve_options`: {common.options_text(ours_options)}) and the "
        "user trimap on the three images; pull gets the same pinhole blur; peers "
        "(`benchmarks/peers.py`), one at a time: single-image matting on the "
        "sRGB-encoded pinhole image. Metrics: `metrics.all_metrics` over the unknown region "
        "of the trimap each method used (SAD and gradient /1000, MSE mean); 'frame SAD' is "
        "over the whole frame, so it also counts mistakes a trimap made in the region it "
        "called known — the fair comparison across trimaps. Seconds: the matting call only.\n"]
    if not has_info_flow:
        out.append("info_flow (OpenCV alphamat) unavailable here: left out.\n")
    if not with_pull:
        out.append(f"`defocusmatte.pipeline.pull` not importable ({pull_error}): auto-trimap "
                   "rows left out.\n")

    headers = ["scene"] + [_label(m, k) for m, k in methods]
    rows = []
    for name in names:
        rows.append([name] + [(results.get((name, m, k)) or {}).get("sad") for m, k in methods])
    rows.append(["**mean**"] + [_mean([(results.get((n, m, k)) or {}).get("sad") for n in names])
                                for m, k in methods])
    out += ["### SAD over the unknown region, per scene\n", table(headers, rows), ""]

    rows = []
    for name in names:
        rows.append([name] + [(results.get((name, m, k)) or {}).get("frame_sad")
                              for m, k in methods])
    rows.append(["**mean**"] + [_mean([(results.get((n, m, k)) or {}).get("frame_sad")
                                       for n in names]) for m, k in methods])
    out += ["### SAD over the whole frame, per scene\n", table(headers, rows), ""]

    rows = []
    for method, key in methods:
        cells = [_label(method, key)]
        for metric in ("sad", "mse", "gradient", "connectivity", "frame_sad", "seconds"):
            cells.append(_mean([(results.get((n, method, key)) or {}).get(metric) for n in names]))
        cells.append(sum(1 for n in names if results.get((n, method, key))))
        rows.append(cells)
    out += ["### Means over the scenes\n",
            table(["method (trimap)", "SAD", "MSE", "gradient", "connectivity", "frame SAD",
                   "seconds", "scenes"], rows), ""]

    pull_sad = _mean([(results.get((n, "pull", AUTO)) or {}).get("frame_sad") for n in names])
    peer_sad = _mean([(results.get((n, "closed_form", USER)) or {}).get("frame_sad") for n in names])
    if pull_sad is not None and peer_sad is not None:
        out += [f"- Bar: `pull` (automatic trimap) lower mean SAD than closed form with the user trimap "
                f"(frame SAD, the fair measure across trimaps): {pull_sad:.3g} against {peer_sad:.3g} → "
                f"{verdict(pull_sad < peer_sad)}.", ""]
    if trimap_rows:
        means = ["**mean**"] + [_mean([r[i] for r in trimap_rows]) for i in range(1, 6)]
        # every scene has the same size, so the known pixels weigh as 1 - unknown share
        known = [1.0 - r[4] for r in trimap_rows]
        pooled = sum(r[1] * k for r, k in zip(trimap_rows, known)) / max(sum(known), 1e-12)
        worst = max(((r[0], r[1]) for r in trimap_rows), key=lambda row: row[1])
        out += ["### The automatic trimap\n",
                "Wrong known pixels (`metrics.trimap_errors`): called foreground where "
                "α_gt < 0.95, or background where α_gt > 0.05, as a share of the known pixels.\n",
                table(["scene", "known wrong", "fg wrong", "bg wrong", "unknown share (auto)",
                       "unknown share (user)"], trimap_rows + [means]), "",
                f"- Bar: at most 2% wrong pixels in the automatic trimap's known regions, in every scene: "
                f"mean {100 * means[1]:.2f}%, over all the known pixels of the six {100 * pooled:.2f}%, "
                f"worst scene {worst[0]} {100 * worst[1]:.2f}% → {verdict(worst[1] <= 0.02)}.", ""]
    if notes:
        out += ["Failures:\n"] + [f"- {note}" for note in notes] + [""]
    return "\n".join(out)
