"""Which resampling the registration warps with (calibrate._warp): a 160x120 thin-lens noise scene (r = 4)
whose focused sensors are shifted (5, -3) / (-7, 4) px, rotated 2 / -3 degrees, scaled 1.5 % and gained
+-4 %; `pull` (camera given, automatic trimap) frame SAD /1000 for the ideal rig, the misaligned rig, and the
misaligned rig with PullOptions(align=True) under bilinear, cubic and Lanczos resampling.  A synthetic
scene, no split involved.

    .venv/bin/python benchmarks/adhoc/align_interpolation.py
"""
import cv2
import numpy as np

from defocusmatte import calibrate, metrics, pipeline, synth

H, W = 120, 160


def moved(image, dx, dy, degrees, scale, gain):
    matrix = cv2.getRotationMatrix2D(((W - 1) / 2, (H - 1) / 2), degrees, scale)
    matrix[:, 2] += (dx, dy)
    out = cv2.warpAffine(image, matrix, (W, H), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    return (out * np.float32(gain)).astype(np.float32)


def main():
    camera = synth.camera_for_radius(4.0)
    scene = synth.noise_scene(H, W, seed=2)
    ideal = synth.render_thin_lens(scene, camera, seed=1)
    bad = (ideal[0], moved(ideal[1], 5.0, -3.0, 2.0, 1.015, (1.04, 0.98, 1.01)),
           moved(ideal[2], -7.0, 4.0, -3.0, 0.985, (0.96, 1.02, 0.99)))
    sad = lambda images, **kw: metrics.sad(pipeline.pull(*images, camera=camera.to_dict(),  # noqa: E731
                                                         options=pipeline.PullOptions(**kw)).alpha, scene.alpha)
    print(f"ideal rig {sad(ideal):.3f}; misaligned {sad(bad):.3f}")
    original = calibrate._warp
    for name, flag in (("bilinear", cv2.INTER_LINEAR), ("cubic", cv2.INTER_CUBIC), ("Lanczos", cv2.INTER_LANCZOS4)):
        calibrate._warp = lambda image, to_pinhole, size, flag=flag: cv2.warpPerspective(
            np.ascontiguousarray(image, np.float32), to_pinhole, size, flags=flag, borderMode=cv2.BORDER_REPLICATE)
        print(f"misaligned, align, {name}: {sad(bad, align=True):.3f}")
    calibrate._warp = original


if __name__ == "__main__":
    main()
