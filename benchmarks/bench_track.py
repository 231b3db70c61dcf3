"""Decode-only vs decode+track wall time on one clip, in one run (not a test).

    python benchmarks/bench_track.py [CLIP] [--repeat N]

Prints both times (wall clock, and CPU time of all the process's threads), frames per second
and their ratios. The target is a wall-time ratio of at most 1.5 on a 1080p clip: tracking
should cost little more than decoding the video at all. Each is timed ``--repeat`` times
(default 3) and the best run is kept, which filters out a busy machine; the dlib model is
loaded before timing (it is loaded once per tracker anyway). Wall time needs an otherwise
idle machine: the tracker overlaps its work with decoding on a second core.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from toonvec.clip import open_clip
from toonvec.tracker import track_clip
from toonvec.tracker.dlib import DlibTracker

DEFAULT_CLIP = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "obama2s.mp4"


def decode_only(path: Path) -> tuple[float, float, int]:
    """(wall s, CPU s of all threads, frames)."""
    started, cpu = time.perf_counter(), time.process_time()
    frames = 0
    with open_clip(path) as clip:
        for _ in clip:
            frames += 1
    return time.perf_counter() - started, time.process_time() - cpu, frames


def decode_and_track(path: Path, tracker: DlibTracker) -> tuple[float, float, int, int]:
    """(wall s, CPU s of all threads, frames, frames with a face)."""
    started, cpu = time.perf_counter(), time.process_time()
    track = track_clip(path, tracker=tracker)
    elapsed, used = time.perf_counter() - started, time.process_time() - cpu
    return elapsed, used, len(track.frames), sum(1 for obs in track.frames if obs.found)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("clip", nargs="?", type=Path, default=DEFAULT_CLIP)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    tracker = DlibTracker()
    tracker._load()  # time the tracking, not the one-off model load
    decode_only(args.clip)  # warm the file cache and the decoder
    decode_runs, track_runs = [], []
    for _ in range(args.repeat):
        decode_runs.append(decode_only(args.clip))
        track_runs.append(decode_and_track(args.clip, tracker))
    decode_s, decode_cpu, frames = min(decode_runs)
    track_s, track_cpu, tracked, found = min(track_runs)
    with open_clip(args.clip) as clip:
        info = clip.info
    print(f"clip            {args.clip.name}: {info.width}x{info.height}, {frames} frames, {found} with a face")
    print(f"decode only     {decode_s:.3f} s wall  {decode_cpu:.3f} s CPU  ({frames / decode_s:.1f} fps)")
    print(f"decode + track  {track_s:.3f} s wall  {track_cpu:.3f} s CPU  ({tracked / track_s:.1f} fps)")
    print(f"ratio           {track_s / decode_s:.2f}x wall (target <= 1.5x), {track_cpu / decode_cpu:.2f}x CPU")


if __name__ == "__main__":
    main()
