"""Artist's rigs (#11): how close a redrawn template stays to the built-in, and what a rig costs.

    python benchmarks/bench_rig.py [--clip ../shared/data/obama2s.mp4]

The clip is tracked once. For the template that ``toonvec draw --model male``
writes, its Inkscape redraw (samples/rigs/inkscape-male.svg) and the Character
Animator face (samples/rigs/animator-face.svg): the filled-area IoU of the
OpenCV reference raster against the built-in ``male`` on every frame (min and
mean; the Character Animator face is a different drawing, so it has none),
the time to draw a frame as a ratio to the built-in drawer in the same run,
the load time, and the gzipped Lottie per second of animation against the
built-in's. Target: IoU >= 0.97 on every frame for the template's round trip.
"""

from __future__ import annotations

import argparse
import gzip
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import toonvec  # noqa: E402
from toonvec.formats.lottie import export_lottie  # noqa: E402
from toonvec.formats.raster import render_rgba  # noqa: E402
from toonvec.pipeline import animation_from_track  # noqa: E402
from toonvec.tracker import track_clip  # noqa: E402


def _mask(drawing) -> np.ndarray:
    return render_rgba(drawing)[..., 3] >= 0.5


def _timed_frames(animation) -> tuple[list, float]:
    start = time.perf_counter()
    drawings = list(animation.frames())
    return drawings, (time.perf_counter() - start) / len(drawings)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clip", default=str(ROOT.parent / "shared" / "data" / "obama2s.mp4"))
    args = parser.parse_args()
    track = track_clip(args.clip)
    folder = Path(tempfile.mkdtemp())
    template = toonvec.draw_model(folder / "male.svg", model="male")
    builtin = animation_from_track(track, toonvec.load_model("male"))
    reference, per_frame = _timed_frames(builtin)
    base_bytes = _lottie_gzip(builtin, folder / "male.json")
    masks = [_mask(d) for d in reference]
    print(f"{Path(args.clip).name}: {len(reference)} frames; built-in male draws in {per_frame * 1000:.2f} ms/frame, "
          f"Lottie {base_bytes / builtin.duration / 1000:.1f} KB/s gzipped")
    for name, path in (("template", template), ("inkscape redraw", ROOT / "samples/rigs/inkscape-male.svg"),
                       ("character animator", ROOT / "samples/rigs/animator-face.svg")):
        start = time.perf_counter()
        model = toonvec.load_model(path)
        load = time.perf_counter() - start
        animation = animation_from_track(track, model)
        drawings, rig_frame = _timed_frames(animation)
        size = _lottie_gzip(animation, folder / f"{path.stem}.json")
        line = (f"{name:20} load {load * 1000:6.0f} ms  draw {rig_frame * 1000:5.2f} ms/frame "
                f"({rig_frame / per_frame:4.2f}x built-in)  Lottie {size / animation.duration / 1000:5.1f} KB/s gzipped")
        if model.width == 512 and "animator" not in name:
            ious = [_iou(a, _mask(d)) for a, d in zip(masks, drawings)]
            line += f"  IoU vs male min {min(ious):.4f} mean {statistics.mean(ious):.4f}"
        print(line)


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def _lottie_gzip(animation, path: Path) -> int:
    export_lottie(animation, path)
    return len(gzip.compress(path.read_bytes(), compresslevel=9, mtime=0))


if __name__ == "__main__":
    main()
