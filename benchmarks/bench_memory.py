"""What tracking holds per frame: the peak memory of exporting a clip as it is tracked (issue 26).

    python benchmarks/bench_memory.py [--short 300] [--long 3000] [--clips DIR] [--format svg-frames]

Two 1080p clips are made by looping obama2s (``-stream_loop``, H.264 by the imageio-ffmpeg
binary): ``--short`` and ``--long`` frames. Each is exported by a process of its own, as
``toonvec export CLIP -o frames/ --format svg-frames -f -q`` would (tracked now, no track file:
the process runs :func:`toonvec.cli.main` and reports its own peak). What one more frame costs
is the slope, (peak long - peak short) / (long - short) frames: the model, the decoder and the
drawing stay the same size, so the difference is what the run keeps per frame. Target: at most
8 KB a frame for toonvec's process (about 17 KB when every frame was dicts and tuples).

Three peaks are printed per clip (``ru_maxrss``): toonvec's process alone; its ffmpeg decoder
(``RUSAGE_CHILDREN``: the largest child it waited for); and the larger of the two, which is
what ``/usr/bin/time -v`` or ``wait4`` on the command reports. The decoder's is no per-frame
cost: its decode-ahead queue (``toonvec.decoder``, up to 32 frames of 1080p) fills while the
tracker is behind, so it is larger for a clip long enough to fill it, then stays the same.

``--clips DIR`` keeps the clips there and reuses them on the next run (they take minutes to
encode); without it they go to a temporary folder. Never commit them.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CLIP = ROOT.parent / "shared" / "data" / "obama2s.mp4"
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
#: Largest slope (KB a frame) that meets the target.
TARGET_KB = 8.0


def make_clip(folder: Path, frames: int) -> Path:
    """obama2s looped to ``frames`` frames of 1920x1080 H.264 (made once per folder)."""
    import imageio_ffmpeg

    out = folder / f"obama2s-loop-{frames}.mp4"
    if out.is_file():
        return out
    partial = out.with_suffix(".part.mp4")
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-y", "-stream_loop", "-1", "-i", str(CLIP),
                    "-an", "-frames:v", str(frames), "-vf", "scale=1920:1080", "-c:v", "libx264", "-preset",
                    "veryfast", "-crf", "20", "-pix_fmt", "yuv420p", str(partial)], check=True)
    partial.rename(out)
    return out


#: Run in the measured process: the command's own code, then its peaks (KB) on the last line of stderr.
MEASURED = """
import resource, sys
from toonvec.cli import main
code = main(sys.argv[1:])
own, children = (resource.getrusage(who).ru_maxrss for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
print(f"peaks {own} {children}", file=sys.stderr)
sys.exit(code)
"""


def peaks_kb(arguments: list[str]) -> tuple[int, int, int]:
    """(own, decoder's, whole command's) peak resident KB of one toonvec process; raises if it fails."""
    process = subprocess.Popen([sys.executable, "-c", MEASURED, *arguments], env=ENV, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE)
    _, status, usage = os.wait4(process.pid, 0)
    error = process.stderr.read().decode(errors="replace") if process.stderr else ""
    lines = error.strip().splitlines()
    if os.waitstatus_to_exitcode(status) != 0 or not lines or not lines[-1].startswith("peaks "):
        raise SystemExit(f"toonvec {' '.join(arguments)} failed: {error.strip()}")
    own, children = map(int, lines[-1].split()[1:])
    return own, children, usage.ru_maxrss


def export_peaks(clip: Path, out: Path, fmt: str) -> tuple[int, int, int]:
    return peaks_kb(["export", str(clip), "-o", str(out), "--format", fmt, "-f", "-q"])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", type=int, default=300, help="frames of the short clip")
    parser.add_argument("--long", type=int, default=3000, help="frames of the long clip")
    parser.add_argument("--clips", type=Path, help="folder that keeps the clips between runs")
    parser.add_argument("--format", default="svg-frames", help="export format (default svg-frames)")
    args = parser.parse_args(argv)
    if not CLIP.is_file():
        print(f"{CLIP} is absent: nothing to measure")
        return 1
    if not 0 < args.short < args.long:
        parser.error("--short must be above 0 and below --long")
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.clips or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        peaks = {}
        for frames in (args.short, args.long):
            clip = make_clip(folder, frames)
            peaks[frames] = export_peaks(clip, Path(tmp) / f"out-{frames}", args.format)
    print(f"## Peak memory of `toonvec export CLIP --format {args.format}` from 1080p clips (tracked in the run)")
    print("| frames | toonvec's process MB | its ffmpeg decoder MB | whole command (wait4) MB |")
    print("|---|---|---|---|")
    for frames, kb in peaks.items():
        print(f"| {frames} | " + " | ".join(f"{value / 1024:.1f}" for value in kb) + " |")
    span = args.long - args.short
    slopes = [(peaks[args.long][k] - peaks[args.short][k]) / span for k in range(3)]
    verdict = "meets" if slopes[0] <= TARGET_KB else "misses"
    print(f"\nper frame: toonvec's process {slopes[0]:.2f} KB ({verdict} the target of {TARGET_KB:g} KB a frame); "
          f"decoder {slopes[1]:.2f} KB, whole command {slopes[2]:.2f} KB (see the docstring)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
