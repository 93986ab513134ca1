"""Tuning scenes only (issue 15): which estimate costs `pull --align` with no lens information its loss against
`pull --align` given the camera.  On `bench_calibrate.rig_faults`'s misregistered rig of each tuning scene k,
`pull --align` with a CAMERA.json holding measured radii: all three true (the camera's own r_F, r_B and
pinhole blur), r_F / r_B as `calibrate` estimates them on the registered images with the true pinhole blur,
the true r_F / r_B with the estimated pinhole blur, all three estimated as `calibrate` measured them
before session 29 (not told the registration the images went through), and all three estimated with the pinhole's blur measured on the pinhole as the registered background sensor sees it
(`calibrate.pinhole_as_registered`).  Frame
SAD /1000 over the ideal rig's `pull --camera`.

    .venv/bin/python benchmarks/adhoc/align_blind_parts.py 0,1

Never run on the validation split.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from align_pixel_weights import misregistered_scenes  # noqa: E402
from defocusmatte import calibrate, metrics, pipeline  # noqa: E402


def main(argv):
    for spec, scene, sensors, camera, faulty in misregistered_scenes(argv[0]):
        ideal = metrics.sad(pipeline.pull(*sensors, camera=camera.to_dict()).alpha, scene.alpha)
        registration = calibrate.register(*faulty)
        *registered, _ = calibrate.apply_camera(*faulty, registration)
        found = calibrate.calibrate(*registered, align=False)
        rf, rb = camera.radii()
        true = {"rf_px": rf, "rb_px": rb, "pinhole_bg_radius_px": camera.pinhole_background_radius()}
        est = {key: found[key] for key in true}
        seen = calibrate.pinhole_as_registered(registered[0], registration["align"]["background"])
        trip = calibrate.estimate_radii(*registered, pinhole_as_background=seen).camera_keys()
        variants = {"all true": true, "radii est.": {**true, "rf_px": est["rf_px"], "rb_px": est["rb_px"]},
                    "pinhole est.": {**true, "pinhole_bg_radius_px": est["pinhole_bg_radius_px"]},
                    "all est.": est, "all est., round trip": {key: trip[key] for key in true}}
        line = [f"{spec.label:30s} ideal {ideal:6.3f}"]
        for name, values in variants.items():
            result = pipeline.pull(*faulty, camera=values, options=pipeline.PullOptions(align=True))
            sad = metrics.sad(result.alpha, scene.alpha)
            line.append(f"{name} {sad / ideal:5.2f}")
        print(" | ".join(line), f"(true {rf:.2f} / {rb:.2f} / {true['pinhole_bg_radius_px']:.2f}, est. "
              f"{est['rf_px']:.2f} / {est['rb_px']:.2f} / {est['pinhole_bg_radius_px']:.2f}, round trip {trip['pinhole_bg_radius_px']:.2f})", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
