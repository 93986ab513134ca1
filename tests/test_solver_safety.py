"""The solver against its users: Ctrl-C, odd thread counts, radii too large
for the frame and frames too large for the memory."""
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest
from solver_scenes import small_problem

from defocusmatte import _core, solver

HERE = Path(__file__).resolve().parent


def _python(code):
    """A Python subprocess running `code` with solver_scenes importable."""
    preamble = (f"import sys, time; sys.path.insert(0, {str(HERE)!r})\n"
                "from solver_scenes import *\nfrom defocusmatte import solver\n")
    return subprocess.Popen([sys.executable, "-c", preamble + textwrap.dedent(code)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_ready(process):
    line = process.stdout.readline()
    assert line.strip() == "ready", process.stderr.read()


def test_ctrl_c_stops_a_solve_promptly():
    code = """
        import signal
        signal.signal(signal.SIGINT, signal.default_int_handler)  # even where the parent ignores SIGINT
        images, trimap, options = long_solve()
        print("ready", flush=True)
        solver.solve(*images, trimap, 6.7, 6.7, options)
        print("finished", flush=True)
    """
    interrupted, twin = _python(code), _python(code)  # the twin shows the solve would run on
    try:
        _wait_ready(interrupted)
        _wait_ready(twin)
        time.sleep(1.5)
        interrupted.send_signal(signal.SIGINT)
        signalled = time.monotonic()
        try:
            out, err = interrupted.communicate(timeout=3.0)
        except subprocess.TimeoutExpired:
            pytest.fail("the solve was still running 3 s after SIGINT")
        stopped = time.monotonic() - signalled
        assert interrupted.returncode != 0 and "KeyboardInterrupt" in err, err
        assert "finished" not in out
        time.sleep(max(0.0, 4.5 - stopped))
        assert twin.poll() is None, "the uninterrupted solve ended within 6 s: the test proves nothing"
    finally:
        for p in (interrupted, twin):
            if p.poll() is None:
                p.kill()
            p.communicate()


def test_a_signal_handler_that_does_not_raise_lets_the_solve_finish():
    """The video runner counts Ctrl-C presses and lets frames in flight finish:
    its handler runs during the solve, and the solve goes on."""
    code = """
        import signal
        calls = []
        signal.signal(signal.SIGINT, lambda *_: calls.append(time.monotonic()))
        images, trimap, options = long_solve()
        options.update(max_iterations=1, max_cg_iterations=300)  # about 5 s on one core
        print("ready", flush=True)
        result = solver.solve(*images, trimap, 6.7, 6.7, options)
        print(len(calls), calls[0] if calls else 0.0, time.monotonic(), result.iterations, flush=True)
    """
    process = _python(code)
    try:
        _wait_ready(process)
        time.sleep(0.5)
        process.send_signal(signal.SIGINT)
        signalled = time.monotonic()
        out, err = process.communicate(timeout=120)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 0, err
    calls, handled, finished, iterations = out.split()
    assert int(calls) == 1 and int(iterations) == 1
    assert float(finished) > float(handled), "the handler ran after the solve"
    assert float(finished) - signalled > 0.5, "the solve ended near the signal: the test proves nothing"
    assert float(handled) - signalled < 0.4, "the handler waited for the solve to end"


@pytest.mark.parametrize("path", ["matrix_free", "projected_gradient", "ceres"])
def test_interrupt_request_stops_every_path(path):
    images, trimap = small_problem()
    options = dict(path=path, levels=1, max_iterations=100000, max_cg_iterations=10000, cg_tolerance=1e-9,
                   function_tolerance=0, alpha_tolerance=0, step_tolerance=0)
    timer = threading.Timer(0.3, _core._testing.request_interrupt)
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as raised:
            solver.solve(*images, trimap, 3.0, 3.0, options)
    finally:
        timer.join()
        _core._testing.clear_interrupt()
    assert isinstance(raised.value, _core.Interrupted)
    assert time.monotonic() - start < 3.3
    solver.solve(*images, trimap, 3.0, 3.0, dict(max_iterations=1))  # cleared: solves again


def test_a_huge_thread_count_is_clamped_to_the_cores():
    """num_threads=10000 made libgomp abort the interpreter under a memory limit
    (thread stacks); it now means all cores, the same result as num_threads=0."""
    code = """
        import hashlib, resource
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
        images, trimap = small_problem()
        for threads in (10000, 0):
            result = solver.solve(*images, trimap, 3.0, 3.0, dict(num_threads=threads, max_iterations=1))
            print(threads, hashlib.sha1(result.alpha.tobytes() + result.foreground.tobytes()).hexdigest(),
                  flush=True)
    """
    process = _python(code)
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    lines = [line.split() for line in out.splitlines()]
    assert [line[0] for line in lines] == ["10000", "0"]
    assert lines[0][1] == lines[1][1]


def test_solve_refuses_a_radius_larger_than_a_quarter_of_the_frame():
    """dm.solve with radius 500 on 96 x 72 ran 172 s; pull refused it, now the solver does."""
    images, trimap = small_problem(72, 96)
    start = time.monotonic()
    for rf, rb in ((500.0, 3.0), (3.0, 500.0), (18.5, 3.0)):
        with pytest.raises(ValueError, match=r"r[fb] = .* px is larger than a quarter of the image \(18 px\)"):
            solver.solve(*images, trimap, rf, rb)
    with pytest.raises(ValueError, match="pinhole_bg_radius = 30 px is larger than a quarter"):
        solver.solve(*images, trimap, 3.0, 3.0, dict(pinhole_bg_radius=30.0))
    for bad in (float("nan"), float("inf"), -1.0):
        with pytest.raises(ValueError, match="rf must be a finite number of pixels >= 0"):
            solver.solve(*images, trimap, bad, 3.0)
    assert time.monotonic() - start < 5.0
    solver.solve(*images, trimap, 18.0, 3.0, dict(max_iterations=0))  # a quarter exactly is allowed


def test_pull_refuses_a_large_radius_before_its_trimap_stage():
    from defocusmatte import pipeline

    images, _ = small_problem(72, 96)
    stages = []
    with pytest.raises(ValueError, match=r"rf = 500 px is larger than a quarter of the image \(18 px\)"):
        pipeline.pull(*images, rf=500.0, rb=3.0, options=pipeline.PullOptions(progress=stages.append))
    assert stages == []
    with pytest.raises(ValueError, match="rb must be a finite number of pixels > 0"):
        pipeline.check_radii(3.0, 0.0, (72, 96))
    pipeline.check_radii(18.0, 18.0, (72, 96))


MEASURE = """
    import json
    def status(key):
        with open("/proc/self/status") as lines:
            return next(int(line.split()[1]) * 1024 for line in lines if line.startswith(key))
    images, trimap = small_problem(HEIGHT, WIDTH)
    with open("/proc/self/clear_refs", "w") as clear:
        clear.write("5")  # peak RSS := RSS
    before = status("VmRSS:")
    solver.solve(*images, trimap, 3.0, 3.0, dict(OPTIONS, max_iterations=1))
    print(json.dumps([float((trimap == 128).mean()), status("VmHWM:") - before]), flush=True)
"""


@pytest.mark.parametrize("options", [{}, {"path": "projected_gradient"}, {"matting_laplacian": 0.1}])
def test_memory_estimate_matches_the_measured_peak(options):
    """Peak RSS of a solve, each size in a fresh process (a heap that has
    been freed and is reused would hide the peak), against the estimate."""
    import json

    for height, width in ((192, 256), (288, 384)):
        process = _python(f"HEIGHT, WIDTH, OPTIONS = {height}, {width}, {options!r}\n" + textwrap.dedent(MEASURE))
        out, err = process.communicate(timeout=300)
        assert process.returncode == 0, err
        share, measured = json.loads(out)
        estimate = solver.estimate_memory(height, width, share, options, radius=3.0)
        assert 0.65 * measured <= estimate <= 1.35 * measured, (height, width, estimate, measured)


def test_a_solve_too_large_for_the_memory_is_refused_before_it_starts():
    images, trimap = small_problem()
    needed = solver.estimate_memory(48, 64, float((trimap == 128).mean()))
    start = time.monotonic()
    with pytest.raises(ValueError, match=r"^this 64x48 solve needs about 0\.\d+ GB, 0\.\d+ GB is allowed "
                                         r"\(memory_limit_bytes\); solve a smaller frame or raise "
                                         r"memory_limit_bytes / --max-memory$"):
        solver.solve(*images, trimap, 3.0, 3.0, dict(memory_limit_bytes=needed / 2))
    assert time.monotonic() - start < 1.0
    solver.solve(*images, trimap, 3.0, 3.0, dict(memory_limit_bytes=needed * 1.01, max_iterations=1))
    # the 5000 x 5000 pull that reached 8 GB: about 1.3 KB a pixel, more than a small machine has
    big = solver.estimate_memory(5000, 5000)
    assert 25e9 < big < 45e9
    assert solver.estimate_memory(5000, 5000, 0.1) < 0.7 * big  # the frame-sized buffers stay
    with pytest.raises(ValueError, match="memory_limit_bytes must be >= 0"):
        solver.make_options(dict(memory_limit_bytes=-1))


def test_available_memory_reads_the_machine():
    available = solver.available_memory()
    with open("/proc/meminfo") as lines:
        total = next(int(line.split()[1]) * 1024 for line in lines if line.startswith("MemTotal:"))
    assert 0 < available <= total


def test_options_dict_round_trips_through_make_options():
    changed = solver.make_options({"matting_laplacian": 0.25, "initial": "estimate", "path": "ceres",
                                   "levels": 2, "paint_untextured": True})
    flat = solver.options_dict(changed)
    assert flat["matting_laplacian"] == 0.25 and flat["initial"] == "estimate" and flat["path"] == "ceres"
    assert solver.options_dict(solver.make_options(flat)) == flat
    assert solver.options_dict(solver.make_options(flat)) != solver.options_dict(None)


def test_a_caller_s_nested_regularisation_weights_win_over_pull_s_preset():
    # pull's preset puts its weights at the top level; the caller's {"regularization": {...}} must win
    # (it was silently overridden by the preset: every pull with nested laplacian/discrimination ignored it)
    from defocusmatte import pipeline
    merged = solver.make_options(pipeline.real_camera_solve_options(
        {"regularization": {"matting_laplacian": 0.3, "foreground_coherence": 0.02}}))
    assert merged.regularization.matting_laplacian == 0.3 and merged.regularization.foreground_coherence == 0.02
    assert merged.regularization.discrimination == pipeline.REAL_CAMERA_SOLVE["discrimination"]
    weights = solver.RegularizationWeights()
    weights.discrimination = 0.5
    taken = solver.make_options({"discrimination": 0.2, "matting_laplacian": 0.2, "regularization": weights})
    assert taken.regularization.discrimination == 0.5 and taken.regularization.matting_laplacian == 0.0


def test_the_binding_takes_enum_values_by_name():
    # options.path = "ceres" (pycolmap's manner): the enums' names convert where the core wants one
    from defocusmatte import _core
    options = _core.SolveOptions()
    options.path = "ceres"
    options.initial = "noise"
    assert options.path == _core.SolverPath.ceres and options.initial == _core.InitialEstimate.noise
    assert _core.SolverPath("projected_gradient") == _core.SolverPath.projected_gradient
    with pytest.raises(ValueError, match="path must be one of 'auto', 'matrix_free', 'ceres', 'projected_gradient', "
                                         "not 'fast'"):
        _core.SolverPath("fast")
    with pytest.raises(TypeError):
        options.path = "fast"  # (an assignment the conversion cannot make)
    with pytest.raises(ValueError, match="path must be one of .*not 'fast'"):
        solver.make_options({"path": "fast"})
    with pytest.raises(ValueError, match="initial must be one of 'neutral', 'defocus', 'estimate', 'noise'"):
        solver.make_options({"initial": 3})


def test_presets_come_from_the_core_and_unknown_names_are_refused():
    from defocusmatte import pipeline
    assert solver.preset_overrides("model") == {}
    camera = solver.preset_overrides("camera")
    assert pipeline.REAL_CAMERA_SOLVE == camera and camera["matting_laplacian"] > 0
    assert solver.options_dict(solver.make_options(camera)) == solver.options_dict(solver.preset_options("camera"))
    with pytest.raises(ValueError, match="preset 'fast'"):
        solver.preset_options("fast")


def test_options_pickle_by_value_compare_by_value_and_say_what_differs():
    import pickle
    options = solver.preset_options("camera")
    options.levels = 2
    options.log = print  # a callable stays in its process
    copy = pickle.loads(pickle.dumps(options))
    assert copy == options and copy is not options and copy.log is None
    assert solver.options_dict(copy) == dict(solver.options_dict(options), log=None)
    assert copy != solver.preset_options("camera")
    assert repr(copy) == ("SolveOptions(discrimination=0.03, matting_laplacian=0.3, laplacian_textured=0.1, "
                          "backtracking_steps=3, bound_margin=0.01, levels=2)")
    assert repr(solver.SolveOptions()) == "SolveOptions()"
