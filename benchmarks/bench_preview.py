"""The MP4 preview's encoder: H.264 through ffmpeg against OpenCV's mp4v, on the same frames.

    python benchmarks/bench_preview.py [--frames 90] [--size 512]

The synthetic face is rastered once (the reference raster is the same for both
and costs far more than either encoder); then the frames are written by OpenCV's
``mp4v`` writer (what the preview used before #13) and by toonvec's ffmpeg
pipe (libx264, yuv420p, +faststart; no sound, so only the video is compared).
Prints the wall time of each (and of the raster), their ratio and the file sizes.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

import cv2  # noqa: E402
from synthetic import talking_animation  # noqa: E402
from toonvec.formats import ffmpeg  # noqa: E402
from toonvec.formats.raster import render_bgr  # noqa: E402
from toonvec.formats.video import CRF, PRESET  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=90)
    parser.add_argument("--size", type=int, default=512)
    args = parser.parse_args()
    animation = talking_animation(args.frames, size=args.size)
    start = time.perf_counter()
    images = [render_bgr(d) for d in animation.frames()]
    raster = time.perf_counter() - start
    height, width = images[0].shape[:2]
    with tempfile.TemporaryDirectory() as folder:
        old, new = Path(folder) / "mp4v.mp4", Path(folder) / "h264.mp4"
        start = time.perf_counter()
        writer = cv2.VideoWriter(str(old), cv2.VideoWriter_fourcc(*"mp4v"), animation.fps, (width, height))
        for image in images:
            writer.write(image)
        writer.release()
        opencv = time.perf_counter() - start
        start = time.perf_counter()
        rate = Fraction(animation.fps).limit_denominator(100_000)
        ffmpeg.encode(["-f", "rawvideo", "-pix_fmt", "bgr24", "-video_size", f"{width}x{height}", "-framerate",
                       str(rate), "-i", "pipe:0", "-c:v", "libx264", "-preset", PRESET, "-crf", CRF, "-pix_fmt",
                       "yuv420p", "-movflags", "+faststart", "-f", "mp4", ffmpeg.url(new)], new,
                      (image.tobytes() for image in images))
        h264 = time.perf_counter() - start
        print(f"{args.frames} frames at {width}x{height}, {animation.fps:g} fps")
        print(f"reference raster: {raster:.3f} s ({raster / args.frames * 1000:.1f} ms per frame)")
        print(f"OpenCV mp4v: {opencv:.3f} s, {old.stat().st_size / 1024:.1f} KB")
        print(f"ffmpeg H.264 (crf {CRF}, {PRESET}): {h264:.3f} s, {new.stat().st_size / 1024:.1f} KB")
        print(f"time ratio H.264 / mp4v: {h264 / opencv:.2f}x; size ratio: {new.stat().st_size / old.stat().st_size:.2f}x")


if __name__ == "__main__":
    main()
