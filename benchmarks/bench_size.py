"""Output size at the default settings: Lottie, TGS and dotLottie per second of animation, on three clips.

    python benchmarks/bench_size.py [--tolerance 0.5 0.25] [--minutes 5]

Clips: obama2s with ``male``, the sample clip with ``female``, and a long clip: obama2s's track
played forward and back for ``--minutes`` (replayed without video or dlib, as a track file
exports). For each: Lottie bytes and gzipped bytes per second, keyframes kept (frames at which
a shape's path or transform has a keyframe), the max error the report gives (measured after
rounding), and the TGS (the first 3 s, a sticker's limit: its gzipped size, per second, and the
tolerance it ended at). Target (issue 15): <= 10 KB/s gzipped at the default tolerance with a
max error <= 0.5 px.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from toonvec.contracts import DEFAULT_TOLERANCE, Track  # noqa: E402
from toonvec.formats.dotlottie import export_dotlottie  # noqa: E402
from toonvec.formats.lottie import export_lottie  # noqa: E402
from toonvec.formats.plan import KeyframeOptions  # noqa: E402
from toonvec.formats.tgs import StickerOptions, export_tgs  # noqa: E402
from toonvec.model import load_model  # noqa: E402
from toonvec.pipeline import animation_from_track, load_source  # noqa: E402
from toonvec.tracker.window import window  # noqa: E402

CLIP = ROOT.parent / "shared" / "data" / "obama2s.mp4"
SAMPLE = ROOT / "samples" / "talking.mp4"
TARGET = 10 * 1024


def forward_and_back(track: Track, minutes: float) -> Track:
    """``track`` played forward, then backward, over and over for ``minutes``."""
    fps = track.clip.fps
    cycle = list(track.frames) + list(reversed(track.frames))
    count = round(minutes * 60 * fps)
    frames = tuple(replace(cycle[k % len(cycle)], index=k, time=k / fps) for k in range(count))
    return replace(track, frames=frames, clip=replace(track.clip, frame_count=count), blinks=(), unreliable=())


def measure(name: str, track: Track, model: str, tolerances: list[float], folder: Path) -> None:
    animation = animation_from_track(track, load_model(model), size=512)
    first_seconds = window(track, None, track.frames[0].time + 3.0 - 1.5 / track.clip.fps, source=name)
    sticker = animation_from_track(first_seconds, load_model(model), size=512)
    for tolerance in tolerances:
        lottie = export_lottie(animation, folder / "a.json", KeyframeOptions(tolerance=tolerance))
        tgs = export_tgs(sticker, folder / "a.tgs", StickerOptions(tolerance=tolerance))
        dotlottie = export_dotlottie(animation, folder / "a.lottie", KeyframeOptions(tolerance=tolerance))
        per_second = lottie.gzipped_bytes / lottie.duration
        verdict = "meets" if per_second <= TARGET and lottie.max_error <= 0.5 else "misses"
        print(f"| {name} | {model} | {lottie.frames} ({lottie.duration:.0f} s) | {tolerance:g} | "
              f"{lottie.bytes / lottie.duration / 1024:.1f} | {per_second / 1024:.1f} ({verdict}) | "
              f"{lottie.keyframes_kept} / {lottie.keyframes_total} | {lottie.max_error:.3f} | "
              f"{tgs.bytes / 1024:.1f} KB, {tgs.bytes / tgs.duration / 1024:.1f} KB/s at {tgs.tolerance:.3g} px | "
              f"{dotlottie.bytes / dotlottie.duration / 1024:.1f} |")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tolerance", type=float, nargs="+", default=[DEFAULT_TOLERANCE])
    parser.add_argument("--minutes", type=float, default=5.0, help="length of the long clip")
    args = parser.parse_args(argv)
    print("| clip | model | frames | tol px | Lottie KB/s | gzip KB/s | keyframes kept | max err px | TGS (first 3 s) "
          "| dotLottie KB/s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if SAMPLE.is_file():
            measure("sample", load_source(SAMPLE), "female", args.tolerance, folder)
        if not CLIP.is_file():
            print(f"({CLIP} is absent: obama2s and the long clip skipped)")
            return 0
        obama = load_source(CLIP)
        measure("obama2s", obama, "male", args.tolerance, folder)
        measure(f"obama2s forward and back, {args.minutes:g} min", forward_and_back(obama, args.minutes), "male",
                args.tolerance, folder)
    return 0


if __name__ == "__main__":
    sys.exit(main())
