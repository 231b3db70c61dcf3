"""Whole processes, as a user runs them: wall time of `toonvec track` and `toonvec export` against a
process that only decodes the clip, and the peak memory of exporting a long track to every format.

    python benchmarks/bench_process.py [--repeat 3] [--minutes 20] [--raster-minutes 1] [--skip-memory]

Speed: a 1080p clip of a few hundred frames is made from obama2s (its frames forward, then
backward, three times: 360 frames, 12 s, H.264 by the imageio-ffmpeg binary). Each command
runs as its own process (``python -m toonvec ...``, default settings, ``-q``), ``--repeat``
times, interleaved with the decode-only process; the fastest run of each is kept, which filters
out a busy machine, and the ratios are of those. Targets (issue 15): <= 1.5x, moonshot 1.2x.
Each row also gives the CPU seconds of its fastest run, children included (``toonvec track``'s
ffmpeg decoder, OpenCV's decoding threads): on two cores, half the CPU is the wall time an idle
machine could reach at best. The README's "Measured" section has the latest table. A first run
on a machine also fills toonvec's cache (the detector, the landmark model's arrays), which the
timed runs then read: the warm-up run below makes it.

Memory: obama2s is tracked once, and its track is played forward and back for ``--minutes``
(20 min at 29.97 fps is 35,964 frames, the most toonvec makes in one run) into a track file,
which exports without video and without dlib. Every format exports it in its own process
(the TGS its first 3 s, a sticker's limit; the raster formats, PNG frames and the MP4
preview, a ``--raster-minutes`` long one, as drawing 36,000 frames at 8x takes half an hour),
and the process's peak resident memory is reported (``ru_maxrss`` from ``wait4``; the track
files are made by a process of their own, since a child inherits its parent's high-water mark), with
that of a process that only reads the track file, the floor under every format. Target: under 1 GB
at 36,000 frames for every format (the pages too: the SVG page and the Lottie page, without sound).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

CLIP = ROOT.parent / "shared" / "data" / "obama2s.mp4"
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
#: Each process keeps its compiled modules in a cache of the run's own (``PYTHONPYCACHEPREFIX``), as an
#: installed package has them (pip compiles them at install): a machine that sets
#: PYTHONDONTWRITEBYTECODE (the machine this was measured on does) would otherwise compile toonvec's 100-odd modules
#: in every timed process, 0.1-0.2 s that no user pays; the warm-up run fills the cache.
ENV.pop("PYTHONDONTWRITEBYTECODE", None)
DECODE_ONLY = """
import sys, cv2
capture = cv2.VideoCapture(sys.argv[1])
frames = 0
while True:
    ok, image = capture.read()
    if not ok:
        break
    frames += 1
print(frames)
"""
#: Formats of the memory run, and the file name each is written to.
KEYFRAMED = {"lottie": "long.json", "svg": "long.svg", "svg-frames": "long-svg", "tgs": "long.tgs",
             "html": "long.html", "lottie-html": "long-lottie.html"}
RASTER = {"png-frames": "long-png", "mp4": "long.mp4"}
#: Options a format needs in the memory run: the TGS its first 3 s (the last frame included),
#: the Lottie page a player's URL (never fetched), the pages no sound (the clip is not needed).
EXTRA = {"tgs": ["--end", "2.95"], "lottie-html": ["--player-url", "lottie.min.js", "--no-audio"],
         "html": ["--no-audio"]}
#: A process that only reads the track file: the floor every format's peak stands on.
READ_ONLY = "import sys; from toonvec.tracker import load_track; load_track(sys.argv[1])"


def run(command: list[str]) -> tuple[float, int]:
    """(wall seconds, peak resident KB) of one process; raises if it fails."""
    started = time.perf_counter()
    process = subprocess.Popen(command, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(process.pid, 0)
    elapsed = time.perf_counter() - started
    process.returncode = os.waitstatus_to_exitcode(status)
    error = process.stderr.read().decode(errors="replace") if process.stderr else ""
    if process.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({process.returncode}): {error.strip()}")
    return elapsed, usage.ru_maxrss


def toonvec(*args: str) -> list[str]:
    return [sys.executable, "-m", "toonvec", *args, "-q", "-f"]


def make_clip(folder: Path) -> Path:
    """obama2s forward and back, three times: 360 frames of 1080p H.264."""
    import imageio_ffmpeg

    out = folder / "forward-back-1080p.mp4"
    graph = "[0:v]split[a][b];[b]reverse[r];[a][r]concat=n=2:v=1:a=0,loop=loop=2:size=120:start=0[v]"
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-v", "error", "-y", "-i", str(CLIP), "-filter_complex", graph,
                    "-map", "[v]", "-c:v", "libx264", "-preset", "veryfast", "-crf", "20", "-pix_fmt", "yuv420p",
                    str(out)], check=True)
    return out


def speed(folder: Path, repeat: int) -> None:
    clip = make_clip(folder)
    track = folder / "clip.track.json"
    commands = {
        "decode only (OpenCV)": [sys.executable, "-c", DECODE_ONLY, str(clip)],
        "toonvec track": toonvec("track", str(clip), "-o", str(track)),
        "toonvec export (Lottie)": toonvec("export", str(clip), "-o", str(folder / "clip.json")),
        "toonvec export of the track file": toonvec("export", str(track), "-o", str(folder / "from-track.json")),
    }
    run(commands["decode only (OpenCV)"])  # warm the file cache
    run(commands["toonvec track"])  # and toonvec's own (a new machine converts the landmark model once)
    load_before = os.getloadavg()[0]
    best: dict[str, tuple[float, float]] = {}
    for _ in range(repeat):
        for name, command in commands.items():
            timed = wall_and_cpu(command)
            best[name] = min(best.get(name, (float("inf"), 0.0)), timed)
    import cv2

    frames = int(cv2.VideoCapture(str(clip)).get(cv2.CAP_PROP_FRAME_COUNT))
    print(f"\n## Speed: {clip.name}, 1920x1080, {frames} frames; best of {repeat} whole processes "
          f"(load average {load_before:.1f} before, {os.getloadavg()[0]:.1f} after, on {os.cpu_count()} cores)")
    print("| process | wall s | frames/s | x decode only | CPU s (with its children) |")
    print("|---|---|---|---|---|")
    base = best["decode only (OpenCV)"][0]
    for name, (seconds, cpu) in best.items():
        print(f"| {name} | {seconds:.2f} | {frames / seconds:.0f} | {seconds / base:.2f} | {cpu:.2f} |")


def wall_and_cpu(command: list[str]) -> tuple[float, float]:
    """(wall seconds, CPU seconds of the process and the children it waited for: toonvec's ffmpeg
    decoder, OpenCV's decoding threads) of one process; raises if it fails."""
    started = time.perf_counter()
    process = subprocess.Popen(command, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(process.pid, 0)
    elapsed = time.perf_counter() - started
    error = process.stderr.read().decode(errors="replace") if process.stderr else ""
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(command)} failed: {error.strip()}")
    return elapsed, usage.ru_utime + usage.ru_stime


def long_track(folder: Path, minutes: float, name: str) -> tuple[Path, int]:
    """obama2s's track played forward and back for ``minutes``, saved as a track file by a
    process of its own: a child's peak memory counts its parent's at the fork (Linux carries the
    high-water mark across exec), so this process stays small."""
    path = folder / name
    done = subprocess.run([sys.executable, __file__, "--make-track", str(path), str(minutes)], env=ENV, check=True,
                          capture_output=True, text=True)
    return path, int(done.stdout.split()[-1])


def make_track(path: str, minutes: float) -> int:
    from bench_size import forward_and_back

    from toonvec.pipeline import load_source
    from toonvec.tracker.trackfile import save_track

    track = forward_and_back(load_source(CLIP), minutes)
    save_track(track, path)
    return len(track.frames)


def memory(folder: Path, minutes: float, raster_minutes: float, formats: list[str]) -> None:
    keyframed, count = long_track(folder, minutes, "long.track.json")
    raster, raster_count = long_track(folder, raster_minutes, "raster.track.json")
    print(f"\n## Peak memory: obama2s's track forward and back, exported from a track file (no video, no dlib); "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print("| process | frames | wall s | peak MB | KB per frame | under 1 GB |")
    print("|---|---|---|---|---|---|")
    seconds, peak_kb = run([sys.executable, "-c", READ_ONLY, str(keyframed)])
    print(f"| reading the track file only | {count} | {seconds:.1f} | {peak_kb / 1024:.0f} | {peak_kb / count:.1f} | - |")
    for fmt, name in {**KEYFRAMED, **RASTER}.items():
        if fmt not in formats:
            continue
        source, frames = (raster, raster_count) if fmt in RASTER else (keyframed, count)
        shown = round(2.95 * 29.97) + 1 if fmt == "tgs" else frames
        command = toonvec("export", str(source), "--format", fmt, "-o", str(folder / name), *EXTRA.get(fmt, []))
        seconds, peak_kb = run(command)
        verdict = "yes" if peak_kb < 1024 * 1024 else "NO"
        print(f"| {fmt} | {shown} | {seconds:.1f} | {peak_kb / 1024:.0f} | {peak_kb / shown:.1f} | {verdict} |",
              flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--minutes", type=float, default=20.0, help="length of the long track (memory)")
    parser.add_argument("--raster-minutes", type=float, default=1.0, help="length of the raster formats' track")
    parser.add_argument("--skip-speed", action="store_true")
    parser.add_argument("--skip-memory", action="store_true")
    parser.add_argument("--make-track", nargs=2, help=argparse.SUPPRESS)
    parser.add_argument("--formats", nargs="+", default=[*KEYFRAMED, *RASTER], help="formats of the memory run")
    args = parser.parse_args(argv)
    if args.make_track:
        print(make_track(args.make_track[0], float(args.make_track[1])))
        return 0
    if not CLIP.is_file():
        print(f"{CLIP} is absent: nothing to measure")
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        ENV["PYTHONPYCACHEPREFIX"] = os.path.join(tmp, "bytecode")
        if not args.skip_speed:
            speed(Path(tmp), args.repeat)
        if not args.skip_memory:
            memory(Path(tmp), args.minutes, args.raster_minutes, args.formats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
