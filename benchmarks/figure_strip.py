"""The README's figure strip: what `pull`, `composite` and `refocus` give on
the built-in thin-lens hair scene (no download).

Panels, left to right: the pinhole image, the automatic trimap, alpha,
alpha_sigma (x4, white = 0.25 or more), the foreground over a new background,
and the frame refocused on the background (foreground blurred by 6 px, the
background sharp).  Written to docs/figure_strip.png (8-bit sRGB).

    .venv/bin/python benchmarks/figure_strip.py [--width 320 --height 240]
"""
import argparse
import sys
from pathlib import Path

import numpy as np

from defocusmatte import io, layers, outputs, pipeline, synth

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--height", type=int, default=240)
    p.add_argument("--out", default=str(ROOT / "docs" / "figure_strip.png"))
    args = p.parse_args(argv)
    scene = synth.hair_scene(args.height, args.width, seed=0)
    camera = synth.camera_for_radius(6.7)
    sensors = synth.render_thin_lens(scene, camera, samples=synth.samples_for_radius(6.7), seed=0)
    result = pipeline.pull(*sensors, camera=camera.to_dict())
    grey = lambda a: np.repeat(np.asarray(a, np.float32)[..., None], 3, axis=2)  # noqa: E731
    shown = lambda a: io.srgb_to_linear(grey(np.clip(a, 0, 1)))  # display values, stored as drawn  # noqa: E731
    h, w = result.alpha.shape
    panels = [sensors[0], shown(result.trimap / 255.0), shown(result.alpha),
              shown(4.0 * getattr(result, "alpha_sigma", np.zeros_like(result.alpha))),
              outputs.composite_over(result.alpha, result.foreground, outputs.new_background(h, w)),
              layers.refocus(result, 6.0, 0.0)]
    gap = np.ones((h, 4, 3), np.float32)
    strip = np.concatenate([x for panel in panels for x in (np.clip(panel, 0, 1), gap)][:-1], axis=1)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    io.write_image(args.out, strip, bits=8)
    sad = float(np.abs(result.alpha - scene.alpha).sum() / 1000)
    print(f"wrote {args.out} ({strip.shape[1]}x{strip.shape[0]}); alpha SAD {sad:.2f} (thousands)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
