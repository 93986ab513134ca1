"""Section "model": the forward model (Eq. 5) plus its exact gradient.

Three ways of computing one three-sensor composite + J^T e, side by side in
one run on the same machine:

* the C++ core through ``defocusmatte-cli bench-model`` (SetScene + Residuals
  + J^T e on random images, median of 21 repeats, warm-up excluded);
* the Python call ``Model(rig, H, W).set_scene(...)`` + ``.gradient(images)``
  (includes the bindings' input checks and array allocation);
* the NumPy oracle ``reference.composite`` + ``reference.gradient``.
"""
from __future__ import annotations

import glob
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from common import REPO_ROOT, fmt, log, median, table, verdict

SIZES = ((320, 240), (640, 480))
RADII = (3.0, 6.7, 13.0)
THREADS = (1, 2)
PAPER_MS = 10.0   # McGuire et al.: a 320x240 composite
GOAL_MS = 5.0     # three-sensor composite + gradient, 320x240, r = 6.7, this machine


def find_cli():
    """The defocusmatte-cli binary: the newest of the one installed beside this
    Python, the one on PATH and any build/*/ (an editable install leaves the
    installed copy stale)."""
    candidates = [Path(sys.executable).parent / "defocusmatte-cli", shutil.which("defocusmatte-cli")]
    candidates += glob.glob(str(REPO_ROOT / "build" / "*" / "defocusmatte-cli"))
    found = [Path(c) for c in candidates if c and Path(c).is_file() and os.access(c, os.X_OK)]
    return str(max(found, key=lambda c: c.stat().st_mtime)) if found else None


def cli_ms(cli, width, height, radius, threads, repeats=21):
    completed = subprocess.run(
        [cli, "bench-model", "--width", str(width), "--height", str(height), "--radius", str(radius),
         "--threads", str(threads), "--repeats", str(repeats)],
        capture_output=True, text=True, check=True, timeout=300)
    line = [ln for ln in completed.stdout.splitlines() if ln.strip().startswith("{")][-1]
    record = json.loads(line)
    return float(record["median_ms"]), float(record["min_ms"])


def _inputs(width, height, seed=1):
    rng = np.random.default_rng(seed)
    alpha = rng.random((height, width), dtype=np.float32)
    fg = rng.random((height, width, 3), dtype=np.float32)
    bg = rng.random((height, width, 3), dtype=np.float32)
    images = [rng.random((height, width, 3), dtype=np.float32) for _ in range(3)]
    return alpha, fg, bg, images


def python_ms(width, height, radius, threads, repeats):
    from defocusmatte.model import Model, Rig

    alpha, fg, bg, images = _inputs(width, height)
    model = Model(Rig.three_sensor(radius, radius), height, width, num_threads=threads)
    times = []
    for i in range(repeats + 2):
        start = time.perf_counter()
        model.set_scene(alpha, fg, bg)
        model.gradient(images)
        if i >= 2:
            times.append(1e3 * (time.perf_counter() - start))
    return median(times)


def reference_ms(width, height, radius, repeats):
    from defocusmatte import reference

    alpha, fg, bg, images = _inputs(width, height)
    rig = reference.three_sensor_rig(radius, radius)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        reference.composite(alpha, fg, bg, rig)
        reference.gradient(alpha, fg, bg, images, rig)
        times.append(1e3 * (time.perf_counter() - start))
    return median(times)


def run(quick=False):
    rounds = 1 if quick else 5  # the machine is shared: more rounds, a steadier median
    py_repeats = 5 if quick else 21
    ref_repeats = 1 if quick else 3
    cli = find_cli()
    out = []
    load = os.getloadavg()[0]
    out.append(
        f"Load average (1 min) when the section started: {load:.2f} on {os.cpu_count()} cores; with "
        "another busy process on the machine the 2-thread runs suffer most (a thread that "
        "waits for the busy core stalls the whole call), so compare the median with the min.\n")
    out.append(
        "One three-sensor composite (paper Eq. 5: pinhole, foreground- and background-focused, "
        "r_F = r_B = r) plus its exact gradient J^T e, in milliseconds (medians). "
        f"C++: `defocusmatte-cli bench-model ... --repeats 21`, run {rounds}× round-robin over the "
        "grid and the median of those medians taken (the machine is shared; absolute times "
        "are noisy, ratios from the same run less so). Python: `Model(rig, H, W, num_threads=T)"
        f".set_scene(...)` + `.gradient(images)`, median of {py_repeats}. NumPy: "
        "`reference.composite` + `reference.gradient` (float64, single-threaded), median of "
        f"{ref_repeats}{' (320×240 only in --quick)' if quick else ''}.\n")
    cli_results, cli_minima = {}, {}
    if cli is None:
        out.append("**defocusmatte-cli not found** (not on PATH, not in build/dev or build/*): "
                   "C++ column left empty.\n")
    else:
        out.append(f"CLI binary: `{cli.replace(str(REPO_ROOT) + '/', '')}`.\n")
        grid = [(w, h, r, t) for (w, h) in SIZES for r in RADII for t in THREADS]
        samples = {key: [] for key in grid}
        minima = {key: [] for key in grid}
        for round_index in range(rounds):
            log(f"model: CLI round {round_index + 1}/{rounds}")
            for key in grid:
                try:
                    med, low = cli_ms(cli, *key)
                    samples[key].append(med)
                    minima[key].append(low)
                except (subprocess.SubprocessError, OSError, ValueError, IndexError) as error:
                    log(f"model: CLI {key} failed: {error}")
        cli_results = {key: median(v) for key, v in samples.items() if v}
        cli_minima = {key: min(v) for key, v in minima.items() if v}

    py_results = {}
    for (w, h) in SIZES:
        for r in RADII:
            for t in THREADS:
                log(f"model: Python {w}x{h} r={r} T={t}")
                py_results[(w, h, r, t)] = python_ms(w, h, r, t, py_repeats)
    ref_results = {}
    for (w, h) in (SIZES[:1] if quick else SIZES):
        for r in RADII:
            log(f"model: NumPy reference {w}x{h} r={r}")
            ref_results[(w, h, r)] = reference_ms(w, h, r, ref_repeats)

    rows = []
    for (w, h) in SIZES:
        for r in RADII:
            c1, c2 = cli_results.get((w, h, r, 1)), cli_results.get((w, h, r, 2))
            p1, p2 = py_results[(w, h, r, 1)], py_results[(w, h, r, 2)]
            ref = ref_results.get((w, h, r))
            m2 = cli_minima.get((w, h, r, 2))
            rows.append([f"{w}×{h}", fmt(r, 2), c1, c2, m2, None if not (c1 and c2) else c1 / c2,
                         p1, p2, None if not c2 else p2 / c2, ref,
                         None if not (c1 and ref) else ref / c1,
                         None if not (c2 and ref) else ref / c2])
    out.append(table(["size", "r (px)", "C++ 1 thr", "C++ 2 thr", "C++ 2 thr (min)",
                      "2-thread speed-up (medians)",
                      "Python 1 thr", "Python 2 thr", "Python / C++ (2 thr)", "NumPy ref",
                      "ref / C++ 1 thr", "ref / C++ 2 thr"], rows))
    out.append("")

    key = (320, 240, 6.7, 2)
    best = cli_results.get(key)
    if best is not None:
        low = cli_minima[key]
        one = cli_results.get((320, 240, 6.7, 1))
        out.append(f"- Goal (three-sensor composite + gradient at 320×240, r = 6.7, on this 2-core "
                   f"machine, ≤ {GOAL_MS:g} ms): C++ with 2 threads took {best:.2f} ms (median; "
                   f"fastest repeat {low:.2f} ms; 1 thread {fmt(one)} ms) → "
                   f"{verdict(best <= GOAL_MS)}.")
        relation = (f"{PAPER_MS / best:.1f}× faster than" if best < PAPER_MS else
                    f"{best / PAPER_MS:.1f}× slower than")
        out.append(f"- Paper: {PAPER_MS:g} ms for one 320×240 composite (composite only, their "
                   f"hardware). Ours does composite + gradient in {best:.2f} ms, {relation} "
                   f"that figure.")
        ref = ref_results[(320, 240, 6.7)]
        out.append(f"- NumPy reference at the same point: {ref:.0f} ms, {ref / best:.0f}× the C++ "
                   f"time.")
    py = py_results[key]
    out.append(f"- Through Python (input checks, output allocation) at the same point: "
               f"{py:.2f} ms.")
    out.append("")
    return "\n".join(out)
