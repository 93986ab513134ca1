"""Peak memory of a solve against solver.estimate_memory.

A noise scene of H x W, the top SHARE of its rows unknown (the rest the true
binary trimap), blur R, max_iterations 2; each option set in a fresh
interpreter: peak RSS (VmHWM after resetting it via /proc/self/clear_refs)
minus RSS before the solve, the images already allocated.  Prints one line per
option set.  Usage: solve_memory.py H W SHARE R '{options}' ...
"""
import json
import subprocess
import sys

SOLVE = r"""
import json, sys
import numpy as np
from defocusmatte import simulate_sensors, solver, synth
H, W, share, r, options = int(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), json.loads(sys.argv[5])
scene = synth.noise_scene(H, W, seed=1)
images = simulate_sensors(scene.alpha, scene.foreground, scene.background, r, r)
trimap = np.where(scene.alpha > 0.5, 255, 0).astype(np.uint8)
trimap[:int(round(share * H))] = 128
del scene
def status(key):
    with open("/proc/self/status") as lines:
        return next(int(line.split()[1]) * 1024 for line in lines if line.startswith(key))
with open("/proc/self/clear_refs", "w") as clear:
    clear.write("5")
before = status("VmRSS:")
solver.solve(*images, trimap, r, r, dict(options, max_iterations=2))
unknown = float((trimap == 128).mean())
print(json.dumps({"unknown_share": unknown, "peak_bytes": status("VmHWM:") - before,
                  "estimate_bytes": solver.estimate_memory(H, W, unknown, options, radius=r)}))
"""

if __name__ == "__main__":
    height, width, share, radius = sys.argv[1:5]
    for options in sys.argv[5:]:
        out = subprocess.run([sys.executable, "-c", SOLVE, height, width, share, radius, options],
                             capture_output=True, text=True, check=True).stdout
        row = json.loads(out)
        pixels = int(height) * int(width)
        print(json.dumps({"size": f"{width}x{height}", "r": float(radius), "options": json.loads(options),
                          "unknown_share": round(row["unknown_share"], 3),
                          "peak_B_per_px": round(row["peak_bytes"] / pixels),
                          "estimate_B_per_px": round(row["estimate_bytes"] / pixels),
                          "ratio": round(row["estimate_bytes"] / row["peak_bytes"], 2)}), flush=True)
