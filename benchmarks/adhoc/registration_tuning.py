"""Tuning scenes only (issue 15): RMS alignment error (px over the frame) and colour error of
`calibrate.register` on the tuning split's scenes through `bench_calibrate.rig_faults`'s misregistered rig,
per scene and sensor, the sums and the worst.  Scene indices of ``validation_split.scene_specs("tuning")``,
or ``fN``: untextured_regions.py's fine-weave scenes (the pinhole's own blur near the weave's first zero).

    .venv/bin/python benchmarks/adhoc/registration_tuning.py 0,1,2,3,4,5,6,7,8,9
    .venv/bin/python benchmarks/adhoc/registration_tuning.py f0,f1,f2,f3,f4,f5
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import bench_calibrate  # noqa: E402
import validation_split  # noqa: E402


def main(argv):
    sums, worst = {"foreground": 0.0, "background": 0.0}, 0.0
    for k in argv[0].split(","):
        if k[0] == "f":
            import untextured_regions

            spec = untextured_regions.scene_spec(k)
        else:
            spec = validation_split.scene_specs("tuning")[int(k)]
        reg = bench_calibrate.measure_scene(spec, pull=False)["registration"]
        print(f"{spec.label:30s} " + "  ".join(f"{n} {reg[n][0]:.3f} px {100 * reg[n][1]:.1f} %" for n in sums),
              flush=True)
        for n in sums:
            sums[n] += reg[n][0]
            worst = max(worst, reg[n][0])
    print(f"sum fg {sums['foreground']:.2f} bg {sums['background']:.2f}, worst {worst:.3f} px")


if __name__ == "__main__":
    main(sys.argv[1:])
