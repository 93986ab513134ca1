"""Ad-hoc measurement quoted in the session notes; arguments: see the command lines in benchmarks/adhoc/README.md."""
import sys
import tempfile
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import numpy as np
import bench_video as bv
from defocusmatte import synth, video
camera = synth.Camera(); radii = camera.radii()
frames = bv._clip(4, camera)
with tempfile.TemporaryDirectory() as tmp:
    tmp = Path(tmp); patterns = bv._write_sequences(tmp, frames)
    for label, kw in (("default 1 proc", {"jobs": 1}),
                      ("start_from_previous", {"jobs": 1,
                                               "temporal": video.TemporalOptions(start_from_previous=True)})):
        try:
            res, wall = bv._run(patterns, tmp / label.replace(" ", "_"), radii, {}, **kw)
        except TypeError as e:
            print(label, "error", e); continue
        print(label, "%.1fs" % wall, "fpm %.2f" % res.report["frames_per_minute"], "it", res.report["iterations"], "sad %.3f" % np.mean(bv._sads(res, frames)), flush=True)
