"""How libgomp's wait policy changes solve time, idle and with a competing busy process.

Each setting runs the same 320x240 hair solve (r = 6.7, 40% trimap, `max_iterations`
6 per level) in a fresh interpreter (libgomp reads the variables when it loads);
'loaded' adds one busy-looping process beside it.  Prints one line per setting:
median wall seconds over `repeats`.  Usage: openmp_wait.py [repeats]
"""
import json
import os
import statistics
import subprocess
import sys
import time

SETTINGS = {"PASSIVE": {"OMP_WAIT_POLICY": "PASSIVE"},
            "GOMP_SPINCOUNT=1000": {"GOMP_SPINCOUNT": "1000"},
            "GOMP_SPINCOUNT=5000 (package default)": {"GOMP_SPINCOUNT": "5000"},
            "GOMP_SPINCOUNT=50000 (the default before session 13)": {"GOMP_SPINCOUNT": "50000"},
            "libgomp default (300 ms spin)": {"GOMP_SPINCOUNT": "30000000"}}

SOLVE = r"""
import sys, time
sys.path.insert(0, sys.argv[1])
import common, defocusmatte
from defocusmatte import synth, solver
rf, rb, _ = common.camera_radii_for(6.7)
scene = synth.make_scene("hair", 240, 320, seed=0)
images = defocusmatte.simulate_sensors(scene.alpha, scene.foreground, scene.background, rf, rb)
trimap, _, _ = common.trimap_for_share(scene.alpha, 0.40)
t = time.perf_counter()
solver.solve(*images, trimap, rf, rb, dict(max_iterations=6))
print(time.perf_counter() - t)
"""


def one(env, loaded):
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    full = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    full.update(env)
    busy = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if loaded else None
    try:
        out = subprocess.run([sys.executable, "-c", SOLVE, here], env=full, capture_output=True, text=True,
                             check=True)
    finally:
        if busy:
            busy.kill()
            busy.wait()
    return float(out.stdout.strip().splitlines()[-1])


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    for loaded in (False, True):
        for name, env in SETTINGS.items():
            times = [one(env, loaded) for _ in range(repeats)]
            print(json.dumps({"setting": name, "loaded": loaded, "median_s": round(statistics.median(times), 2),
                              "runs": [round(t, 2) for t in times]}), flush=True)


if __name__ == "__main__":
    started = time.time()
    main()
    print(f"# {time.time() - started:.0f} s", file=sys.stderr)
