"""Issue 14's "fail before the work" bars, timed through the real entry point:
a bad --out, a 5000x5000 pull refused for memory, Ctrl-C during a pull, and
the same for `defocusmatte-cli solve`.  Prints one line per case (seconds).

    .venv/bin/python benchmarks/adhoc/fail_fast.py
"""
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from defocusmatte import io, simulate_sensors, synth


def _sigint_default():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def timed(args):
    started = time.perf_counter()
    result = subprocess.run(args, capture_output=True)
    return time.perf_counter() - started, result.returncode, result.stderr.decode().strip()


def interrupted_after(args, delay):
    process = subprocess.Popen(args, stderr=subprocess.PIPE, preexec_fn=_sigint_default)
    time.sleep(delay)
    sent = time.perf_counter()
    process.send_signal(signal.SIGINT)
    err = process.communicate()[1].decode().strip()
    return time.perf_counter() - sent, process.returncode, err


def write_scene(folder, height, width, radius):
    s = synth.noise_scene(height, width, seed=8)
    images = simulate_sensors(s.alpha, s.foreground, s.background, radius, radius)
    for name, image in zip(("pinhole", "foreground", "background"), images):
        io.write_image(folder / f"{name}.png", image)
    trimap = np.where(s.alpha > 0.99, 255, np.where(s.alpha < 0.01, 0, 128)).astype(np.float32)
    io.write_image(folder / "trimap.png", trimap / 255, bits=8, encoding="linear")


def main():
    root = Path(tempfile.mkdtemp(prefix="fail_fast-"))
    tool = [sys.executable, "-m", "defocusmatte.cli"]
    candidates = [Path(sys.executable).parent / "defocusmatte-cli", Path(__file__).resolve().parents[2] / "build" /
                  "dev" / "defocusmatte-cli"]  # installed, or an editable install's build tree
    cli = next((str(c) for c in candidates if c.is_file()), shutil.which("defocusmatte-cli"))
    try:
        small = root / "small"
        small.mkdir()
        write_scene(small, 240, 320, 6.7)
        pull = [*tool, "pull", "--pinhole", small / "pinhole.png", "--foreground", small / "foreground.png",
                "--background", small / "background.png", "--rf", "6.7", "--rb", "6.7", "--quiet"]
        seconds, code, err = timed([*pull, "--out", "/nonexistent/dir/out"])
        print(f"pull, bad --out: {seconds:.2f} s, exit {code}: {err}")
        seconds, code, err = interrupted_after([*pull, "--out", root / "out1"], 4.0)
        print(f"pull, Ctrl-C 4 s in: stopped {seconds:.2f} s after the signal, exit {code}: {err}; "
              f"output written: {(root / 'out1').exists()}")
        solve = [cli, "solve", "--pinhole", small / "pinhole.png", "--foreground", small / "foreground.png",
                 "--background", small / "background.png", "--trimap", small / "trimap.png", "--rf", "6.7",
                 "--rb", "6.7", "--quiet"]
        seconds, code, err = interrupted_after([*solve, "--out", root / "out2"], 3.0)
        print(f"defocusmatte-cli solve, Ctrl-C 3 s in: stopped {seconds:.2f} s after the signal, exit {code}: "
              f"{err}; output written: {(root / 'out2').exists()}")
        big = root / "big"
        big.mkdir()
        flat = np.full((5000, 5000, 3), 0.4, np.float32)
        for name in ("pinhole", "foreground", "background"):
            io.write_image(big / f"{name}.png", flat)
        seconds, code, err = timed([*tool, "pull", "--pinhole", big / "pinhole.png", "--foreground",
                                    big / "foreground.png", "--background", big / "background.png", "--rf", "6.7",
                                    "--rb", "6.7", "--out", root / "out3"])
        print(f"pull 5000x5000: {seconds:.2f} s, exit {code}: {err}")
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
