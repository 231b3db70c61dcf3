"""A batch's wall time on one worker and on two, in one run (not a test).

    python benchmarks/bench_batch.py [--copies N] [--repeat N]

The batch is the shared clip and the sample clip, each ``--copies`` times (default 2: four
clips), exported to Lottie as ``toonvec export ... --jobs N`` does
(``toonvec.export_many(jobs, workers=N)``: pool start-up and each worker's model load
included). Prints the wall time with one worker and with two, their ratio (the target on two
cores is at most 0.6), the CPU time the workers spent on the clips (the same for one worker and
two when the workers do not compete for threads), the peak resident memory of a worker, the
start-up a batch pays once, and, as the baseline, a shell loop of ``toonvec export`` over the
clips, which starts a process and loads dlib's models for every clip. Each is timed
``--repeat`` times (default 1) and the best kept. The ratio needs two otherwise idle cores;
the load average is printed beside it.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import toonvec

ROOT = Path(__file__).resolve().parent.parent
CLIPS = (ROOT.parent / "shared" / "data" / "obama2s.mp4", ROOT / "samples" / "talking.mp4")


def batch(folder: Path, copies: int) -> list[Path]:
    """The clips, each ``copies`` times, under their own names in ``folder``."""
    sources = []
    for k in range(copies):
        for clip in CLIPS:
            copy = folder / f"{clip.stem}-{k}{clip.suffix}"
            shutil.copy(clip, copy)
            sources.append(copy)
    return sources


def timed_batch(sources: list[Path], out: Path, workers: int) -> tuple[float, int, int, float, float]:
    """(wall s, frames written, the largest peak resident memory a worker reported in bytes,
    the CPU seconds and the wall seconds the workers spent on the clips)."""
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    jobs = [toonvec.ExportJob(s, out / f"{s.stem}.json") for s in sources]
    started = time.perf_counter()
    results = list(toonvec.export_many(jobs, workers=workers))
    elapsed = time.perf_counter() - started
    failed = [str(r.error) for r in results if r.error is not None]
    if failed:
        raise SystemExit("\n".join(failed))
    return (elapsed, sum(r.report.frames for r in results if r.report), max(r.peak_memory for r in results),
            sum(r.cpu_seconds for r in results), sum(r.seconds for r in results))


def timed_loop(sources: list[Path], out: Path) -> float:
    """``toonvec export`` once per clip, one after another: a shell loop over the clips."""
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir()
    started = time.perf_counter()
    for source in sources:
        subprocess.run([sys.executable, "-m", "toonvec", "export", str(source), "-o", str(out / f"{source.stem}.json"),
                        "-q"], check=True)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        sources = batch(folder, args.copies)
        print(f"{len(sources)} clips on {os.cpu_count()} cores, load average before "
              f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}")
        runs = {}
        for workers in (1, 2):
            best = min(timed_batch(sources, folder / f"out{workers}", workers) for _ in range(args.repeat))
            runs[workers] = best
            print(f"--jobs {workers}: {best[0]:6.2f} s for {best[1]} frames ({best[1] / best[0]:.1f} fps), "
                  f"{best[3]:.1f} CPU s in the workers' clips, peak memory of a worker {best[2] / 2**20:.0f} MB")
        print(f"start-up (pool, imports, model load; --jobs 1's wall time beyond its clips'): "
              f"{runs[1][0] - runs[1][4]:.2f} s")
        ratio = runs[2][0] / runs[1][0]
        print(f"ratio --jobs 2 / --jobs 1: {ratio:.2f} (target <= 0.6 on two idle cores)")
        loop = min(timed_loop(sources, folder / "loop") for _ in range(args.repeat))
        print(f"a shell loop of toonvec export (a process and a model load per clip): {loop:6.2f} s; "
              f"--jobs 1 takes {runs[1][0] / loop:.2f} of it, --jobs 2 {runs[2][0] / loop:.2f}")
        same = all((folder / "out1" / f"{s.stem}.json").read_bytes() == (folder / "out2" / f"{s.stem}.json").read_bytes()
                   == (folder / "loop" / f"{s.stem}.json").read_bytes() for s in sources)
        print(f"outputs byte-identical across the three: {same}; load average after "
              f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
