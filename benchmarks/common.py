"""Shared helpers of the benchmark suite (benchmark-only code).

* where things live (:data:`REPO_ROOT`, :data:`RESULTS_DIR`, :data:`PLOTS_DIR`),
* the provenance block every section starts with (command, machine, commit),
* markdown tables and number formatting,
* the true trimap of a synthetic scene,
* :func:`run_solve_worker`: one solve (or one ``pipeline.pull``) in a fresh
  Python process, so that its time and peak memory (ru_maxrss, which counts
  the C++ allocations tracemalloc cannot see) belong to that solve alone and
  a crash of the core cannot take the benchmark run down with it.
"""
from __future__ import annotations

import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[1]
BENCH_DIR = REPO_ROOT / "benchmarks"
RESULTS_DIR = BENCH_DIR / "_results"
PLOTS_DIR = BENCH_DIR / "plots"

if str(BENCH_DIR) not in sys.path:
    sys.path.insert(0, str(BENCH_DIR))


# --------------------------------------------------------------------------
# Provenance
# --------------------------------------------------------------------------

def cpu_model():
    """The CPU model name from /proc/cpuinfo (or platform.processor())."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def git_commit():
    """``git rev-parse --short HEAD``, plus ``+dirty`` if the tree has changes other than the benchmark's own
    outputs (BENCHMARKS.md, benchmarks/_results, benchmarks/plots: an earlier section of the same run writes
    them)."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO_ROOT,
                              capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    try:
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                                ":!BENCHMARKS.md", ":!benchmarks/_results", ":!benchmarks/plots"],
                               cwd=REPO_ROOT, capture_output=True, text=True,
                               check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        dirty = ""
    return head + ("+dirty" if dirty else "")


def machine_line():
    return (f"`{platform.platform()}`, {cpu_model()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}")


def provenance(command, started, seconds, load=None):
    """The block under each section title."""
    load_text = "" if load is None else f", load average {load:.2f} at its start"
    return "\n".join([
        f"- Command: `{command}`",
        f"- Machine: {machine_line()}",
        f"- Date: {started:%Y-%m-%d %H:%M} (local), section took {seconds:.0f} s{load_text}",
        f"- Commit: `{git_commit()}`",
    ])


def now():
    return datetime.datetime.now()


# --------------------------------------------------------------------------
# Formatting
# --------------------------------------------------------------------------

def options_text(options):
    """``key = value, ...`` of an options dict: floats with 3 significant digits."""
    return ", ".join(f"{key} = {value:.3g}" if isinstance(value, float) else f"{key} = {value}"
                     for key, value in options.items())


def fmt(value, digits=3):
    """A table cell: numbers with ``digits`` significant digits, None as a dash."""
    if value is None:
        return "–"
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    value = float(value)
    if not np.isfinite(value):
        return str(value)
    if value == 0:
        return "0"
    magnitude = abs(value)
    if magnitude >= 10 ** digits:
        return f"{value:.0f}"
    return f"{value:.{digits}g}" if magnitude < 1e-3 else \
        f"{value:.{max(0, digits - 1 - int(np.floor(np.log10(magnitude))))}f}"


def table(headers, rows):
    """A markdown table; cells go through :func:`fmt`."""
    lines = ["| " + " | ".join(headers) + " |",
             "|" + "|".join("---" for _ in headers) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(fmt(cell) for cell in row) + " |")
    return "\n".join(lines)


def verdict(met):
    return "**met**" if met else "**not met**"


def error_block(what, error=None):
    """A short markdown note about a failure, with the traceback's last lines."""
    text = traceback.format_exc() if error is None or error is sys.exc_info()[1] else \
        "".join(traceback.format_exception(type(error), error, error.__traceback__))
    tail = "\n".join(text.strip().splitlines()[-12:])
    return f"**{what} failed:**\n\n```text\n{tail}\n```\n"


def guarded(what, function, *args, **kwargs):
    """Run ``function``; on an exception return an error block instead of raising."""
    try:
        return function(*args, **kwargs)
    except KeyboardInterrupt:
        raise
    except Exception:  # noqa: BLE001 - a benchmark part must not kill the run
        print(f"[bench] {what} failed:\n{traceback.format_exc()}", file=sys.stderr)
        return error_block(what)


def split_table_main(argv, name, description, measure, add_arguments=None):
    """The command line of a benchmark that prints one markdown table per split of real mattes
    (bench_calibrate, bench_refocus): --split, --out FILE (the table there too) and whatever
    `add_arguments(parser)` adds; `measure(args)` returns the table's text.  Prints a line and
    returns 0 without measuring when ../shared/data/alphamatting is absent."""
    import argparse

    import alphamatting
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--split", default="validation", choices=("tuning", "validation"))
    parser.add_argument("--out", help="write the table (markdown) here too")
    if add_arguments is not None:
        add_arguments(parser)
    args = parser.parse_args(argv)
    if not alphamatting.available(names=alphamatting.ALL_SCENES):
        print(f"{name}: ../shared/data/alphamatting is absent; nothing to measure")
        return 0
    text = measure(args)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return 0


def median(values):
    return float(statistics.median(values)) if values else float("nan")


def log(message):
    print(f"[bench {time.strftime('%H:%M:%S')}] {message}", flush=True)


# --------------------------------------------------------------------------
# Trimaps and scenes
# --------------------------------------------------------------------------

MIXED_LOW, MIXED_HIGH = 0.004, 0.996


def mixed_pixels(alpha):
    alpha = np.asarray(alpha)
    return (alpha > MIXED_LOW) & (alpha < MIXED_HIGH)


def true_trimap(alpha, grow_px=4):
    """Mixed pixels grown by ``grow_px`` (a (2g+1)^2 square) as unknown (128),
    else 255 where alpha > 0.5 and 0 elsewhere."""
    import cv2

    mixed = mixed_pixels(alpha).astype(np.uint8)
    size = 2 * int(grow_px) + 1
    unknown = cv2.dilate(mixed, np.ones((size, size), np.uint8)) > 0 if grow_px > 0 else mixed > 0
    return np.where(unknown, 128, np.where(np.asarray(alpha) > 0.5, 255, 0)).astype(np.uint8)


def trimap_for_share(alpha, share=0.40, min_grow_px=4, max_grow_px=40):
    """The true trimap grown by the smallest g >= min_grow_px whose unknown share
    reaches ``share``; returns (trimap, grow_px, unknown_share)."""
    for grow in range(int(min_grow_px), int(max_grow_px) + 1):
        trimap = true_trimap(alpha, grow)
        unknown = float(np.mean(trimap == 128))
        if unknown >= share:
            return trimap, grow, unknown
    return trimap, max_grow_px, unknown


def unknown_of(trimap):
    trimap = np.asarray(trimap)
    return (trimap != 0) & (trimap != 255)


def camera_radii_for(r):
    """(rf, rb, camera): the thin-lens camera of ``synth.camera_for_radius(r)``."""
    from defocusmatte import synth

    camera = synth.camera_for_radius(float(r))
    rf, rb = camera.radii()
    return float(rf), float(rb), camera


def render_thin_lens(scene, camera, seed=0):
    """The three sensors of ``scene`` ray-traced through ``camera``."""
    from defocusmatte import synth

    rf, rb = camera.radii()
    samples = synth.samples_for_radius(max(rf, rb), 2)
    return synth.render_thin_lens(scene, camera, samples=samples, supersample=2, seed=seed)


#: Mild sensor noise: 1% shot noise at signal 1, 0.25% read noise, pinhole twice as noisy.
MILD_NOISE = dict(shot_noise=0.01, read_noise=0.0025)


def mild_noise(sensors, seed=0):
    from defocusmatte import synth

    return tuple(synth.degrade(tuple(sensors), synth.DegradeOptions(**MILD_NOISE), seed=seed))


# --------------------------------------------------------------------------
# Time budget
# --------------------------------------------------------------------------

_DEADLINE = None


class OverBudget(RuntimeError):
    """The section's time budget is spent; the rest of it is skipped."""


def set_deadline(deadline):
    """Set (a time.monotonic() value) or clear (None) the current section's deadline."""
    global _DEADLINE
    _DEADLINE = deadline


def time_left():
    return float("inf") if _DEADLINE is None else _DEADLINE - time.monotonic()


def over_budget():
    return time_left() <= 0


SKIPPED = "skipped (time budget)"


# --------------------------------------------------------------------------
# Solves in a fresh process
# --------------------------------------------------------------------------

def run_jobs(jobs, parallel=1):
    """Run ``run_solve_worker(**job)`` for every job, ``parallel`` at a time.

    Returns one entry per job: its stats dict, or the exception it raised
    (:class:`OverBudget` for jobs not started because the budget ran out).
    """
    from concurrent.futures import ThreadPoolExecutor

    def one(job):
        if over_budget():
            return OverBudget(SKIPPED)
        try:
            return run_solve_worker(**job)
        except Exception as error:  # noqa: BLE001 - reported in the tables
            return error

    if parallel <= 1:
        return [one(job) for job in jobs]
    with ThreadPoolExecutor(parallel) as pool:
        return list(pool.map(one, jobs))


def run_solve_worker(images, trimap, rf, rb, options=None, *, mode="solve", timeout=900):
    """Solve (``mode="solve"``) or pull (``mode="pull"``, trimap may be None) in a
    fresh interpreter.

    Returns a dict: ``alpha`` (H x W float32), ``wall_s`` (the solve call, timed
    in the worker), ``seconds`` (the solver's own stage times), ``iterations``,
    ``termination``, ``cost_history``, ``cpu_s`` (CPU seconds of all the
    worker's threads during the call), ``rss_before_mb`` (resident size once
    imports and inputs are loaded), ``solve_peak_mb`` (the highest resident size
    during the call: VmHWM, reset just before it), ``peak_rss_mb`` (ru_maxrss of
    the finished worker from wait4: its peak over its whole life), ``trimap`` for pulls; or raises RuntimeError with the
    worker's stderr tail.
    """
    with tempfile.TemporaryDirectory(prefix="dm-bench-") as work:
        work = Path(work)
        inputs = {"pinhole": images[0], "foreground": images[1], "background": images[2],
                  "radii": np.array([rf, rb], np.float64)}
        if trimap is not None:
            inputs["trimap"] = np.asarray(trimap, np.uint8)
        np.savez(work / "inputs.npz", **{k: np.ascontiguousarray(v) for k, v in inputs.items()})
        (work / "options.json").write_text(json.dumps({"mode": mode, "options": options or {}}))
        out_log = open(work / "stdout.txt", "w")
        err_log = open(work / "stderr.txt", "w")
        try:
            process = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--worker", str(work)],
                                       stdout=out_log, stderr=err_log, cwd=REPO_ROOT)
            # a solve may run past the section's deadline by a minute, not more
            timeout = max(60.0, min(float(timeout), time_left() + 60.0))
            deadline = time.monotonic() + timeout
            while True:
                pid, status, usage = os.wait4(process.pid, os.WNOHANG)
                if pid:
                    break
                if time.monotonic() > deadline:
                    process.kill()
                    pid, status, usage = os.wait4(process.pid, 0)
                    process.returncode = -9
                    raise RuntimeError(f"solve worker ran past {timeout:.0f} s and was killed "
                                       f"(process peak {usage.ru_maxrss / 1024.0:.0f} MiB by then)")
                time.sleep(0.02)
            process.returncode = os.waitstatus_to_exitcode(status)
        finally:
            out_log.close()
            err_log.close()
        if process.returncode != 0:
            tail = "\n".join((work / "stderr.txt").read_text().strip().splitlines()[-8:])
            raise RuntimeError(f"solve worker exited with {process.returncode}:\n{tail}")
        stats = json.loads((work / "result.json").read_text())
        arrays = np.load(work / "result.npz")
        stats["alpha"] = arrays["alpha"]
        if "trimap" in arrays:
            stats["trimap"] = arrays["trimap"]
        stats["peak_rss_mb"] = usage.ru_maxrss / 1024.0  # kB on Linux
        if stats.get("solve_peak_mb") is not None and stats.get("rss_before_mb") is not None:
            stats["solve_own_mb"] = stats["solve_peak_mb"] - stats["rss_before_mb"]
        else:
            stats["solve_own_mb"] = None
        return stats


def _proc_status_mb(field):
    """A memory field of /proc/self/status (VmRSS, VmHWM) in MiB, or None."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError, IndexError):
        pass
    return None


def _worker_main(work):
    """The worker side of :func:`run_solve_worker` (``python common.py --worker DIR``)."""
    import resource

    work = Path(work)
    spec = json.loads((work / "options.json").read_text())
    data = np.load(work / "inputs.npz")
    images = (data["pinhole"], data["foreground"], data["background"])
    rf, rb = (float(x) for x in data["radii"])
    trimap = data["trimap"] if "trimap" in data else None
    if spec["mode"] == "pull":
        from defocusmatte import pipeline
        pipeline.pull  # noqa: B018 - import errors surface before the clock starts
    else:
        from defocusmatte import solver
    rss_before = _proc_status_mb("VmRSS")
    try:  # reset the high-water mark so that VmHWM afterwards is the solve's own peak
        Path("/proc/self/clear_refs").write_text("5")
        hwm_reset = True
    except OSError:
        hwm_reset = False
    start = time.perf_counter()
    cpu_start = time.process_time()
    if spec["mode"] == "pull":
        options = pipeline.PullOptions(solve=spec["options"] or None)
        result = pipeline.pull(*images, rf=rf, rb=rb, trimap=trimap, options=options)
        wall = time.perf_counter() - start
        cpu = time.process_time() - cpu_start
        solve = result.solve
        arrays = {"alpha": result.alpha, "trimap": result.trimap}
        seconds = {**{f"pull_{k}": v for k, v in dict(result.seconds).items()}}
    else:
        solve = solver.solve(*images, trimap, rf, rb, options=spec["options"])
        wall = time.perf_counter() - start
        cpu = time.process_time() - cpu_start
        arrays = {"alpha": solve.alpha}
        seconds = {}
    peak = _proc_status_mb("VmHWM") if hwm_reset else None
    if peak is None:
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    seconds.update(solve.seconds)
    np.savez(work / "result.npz", **{k: np.asarray(v) for k, v in arrays.items()})
    stats = {"wall_s": wall, "cpu_s": cpu, "seconds": {k: float(v) for k, v in seconds.items()},
             "iterations": int(solve.iterations), "cg_iterations": int(solve.cg_iterations),
             "termination": str(solve.termination),
             "cost_history": [float(c) for c in solve.cost_history],
             "final_cost": float(sum(solve.final_costs.values())) if solve.final_costs else None,
             "rss_before_mb": rss_before, "solve_peak_mb": peak}
    (work / "result.json").write_text(json.dumps(stats))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--worker":
        _worker_main(sys.argv[2])
    else:
        sys.exit("usage: common.py --worker DIR (internal: used by run_solve_worker)")
