"""The solver against its users: Ctrl-C, odd thread counts, radii too large
for the frame and frames too large for the memory."""
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

from defocusmatte import _core, simulate_sensors, solver, synth

# A 320 x 240 noise scene with a wide unknown band and options under which one
# Levenberg-Marquardt step runs hundreds of CG iterations: about 9 s per step
# on one core of the development machine.
SCENE = textwrap.dedent("""
    import time
    import numpy as np
    from scipy import ndimage
    from defocusmatte import simulate_sensors, solver, synth

    def long_solve():
        scene = synth.noise_scene(240, 320, seed=1)
        images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 6.7, 6.7)
        low = ndimage.minimum_filter(scene.alpha, 25)
        high = ndimage.maximum_filter(scene.alpha, 25)
        trimap = np.where(high <= 0, 0, np.where(low >= 1, 255, 128)).astype(np.uint8)
        options = dict(levels=1, num_threads=1, max_iterations=1000, max_cg_iterations=10000,
                       cg_tolerance=1e-9, function_tolerance=0, alpha_tolerance=0, step_tolerance=0)
        return images, trimap, options
""")


def _python(code):
    return subprocess.Popen([sys.executable, "-c", SCENE + textwrap.dedent(code)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_ready(process):
    line = process.stdout.readline()
    assert line.strip() == "ready", process.stderr.read()


def test_ctrl_c_stops_a_solve_promptly():
    code = """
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
    scene = synth.noise_scene(48, 64, seed=1)
    images = simulate_sensors(scene.alpha, scene.foreground, scene.background, 3.0, 3.0)
    trimap = np.full((48, 64), 128, np.uint8)
    trimap[:, :4] = 0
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
