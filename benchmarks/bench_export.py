"""Exporter speed and size: a synthetic 3 s face at 30 fps, and the obama2s clip.

    python benchmarks/bench_export.py [--tolerance 0.25 0.5] [--no-clip]

For each animation and tolerance: export time per frame for every vector
format, Lottie bytes and gzipped bytes per second of animation, keyframes
kept, the max vertex/handle error, whether a TGS fits (and at what
tolerance), and the ratio of export time to the time the OpenCV reference
raster alone takes for the same frames in the same run. Drawing the frames is
timed once and left out of the export times (exporters get the drawings from
memory), so the numbers are the exporters' own. Targets (issue 5): <= 20 KB/s
gzipped at 30 fps with <= 0.5 px max error; a 3 s clip fits a TGS.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from synthetic import talking_animation  # noqa: E402
from toonvec.contracts import Animation  # noqa: E402
from toonvec.formats.raster import render_rgba  # noqa: E402
from toonvec.formats.registry import exporters  # noqa: E402

CLIP = ROOT.parent / "shared" / "data" / "obama2s.mp4"
SAMPLE = ROOT / "samples" / "talking.mp4"
TARGET_BYTES_PER_SECOND = 20 * 1024
TARGET_ERROR = 0.5


def in_memory(animation: Animation) -> tuple[Animation, float]:
    """The animation with its drawings made once, and how long drawing took."""
    start = time.perf_counter()
    drawings = list(animation.frames())
    took = time.perf_counter() - start
    return Animation(animation.width, animation.height, animation.fps, len(drawings), lambda: iter(drawings), animation.title), took


def clip_animation(clip: Path, model: str = "male") -> Animation | None:
    """The real pipeline on a clip (None when the clip is absent)."""
    if not clip.is_file():
        return None
    from toonvec.model import load_model
    from toonvec.pipeline import animation_from_track, load_source

    return animation_from_track(load_source(clip), load_model(model), size=512)


def bench(name: str, animation: Animation, tolerances: list[float], folder: Path) -> None:
    anim, draw_time = in_memory(animation)
    frames = anim.frame_count
    start = time.perf_counter()
    for drawing in anim.frames():
        render_rgba(drawing)
    raster = time.perf_counter() - start
    print(f"\n## {name}: {frames} frames at {anim.fps:g} fps ({anim.duration:.2f} s), {anim.width}x{anim.height}")
    print(f"drawing {1000 * draw_time / frames:.2f} ms/frame; OpenCV raster {1000 * raster / frames:.2f} ms/frame")
    table = exporters()
    print("| format | tol px | ms/frame | x raster | bytes | gzip | gzip B/s | keyframes | max err px | final tol |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for tol in tolerances:
        for fmt in ("lottie", "svg", "tgs"):
            target = folder / f"{name}-{tol}.{fmt}"
            start = time.perf_counter()
            try:
                report = table[fmt].export(anim, target, table[fmt].options_from({"tolerance": tol}))
            except Exception as exc:  # a TGS that cannot fit: report it, keep going
                print(f"| {fmt} | {tol} | - | - | - | - | - | - | - | {exc} |")
                continue
            took = time.perf_counter() - start
            per_second = report.gzipped_bytes / report.duration
            print(
                f"| {fmt} | {tol} | {1000 * took / frames:.2f} | {took / raster:.2f} | {report.bytes} | "
                f"{report.gzipped_bytes} | {per_second:.0f} | {report.keyframes_kept}/{report.keyframes_total} | "
                f"{report.max_error:.3f} | {report.tolerance:g} |"
            )
            if fmt == "lottie":
                meets = per_second <= TARGET_BYTES_PER_SECOND and report.max_error <= TARGET_ERROR
                verdict = "meets" if meets else "misses"
                print(f"|  | lottie {verdict} the target ({per_second / 1024:.1f} KB/s, {report.max_error:.3f} px) |||||||||")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tolerance", type=float, nargs="+", default=[0.25, 0.5])
    parser.add_argument("--no-clip", action="store_true", help="skip obama2s.mp4 even when it is there")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        bench("synthetic", talking_animation(90, fps=30), args.tolerance, folder)
        bench("sample (female)", clip_animation(SAMPLE, "female"), args.tolerance, folder)
        clip = None if args.no_clip else clip_animation(CLIP)
        if clip is not None:
            bench("obama2s (male)", clip, args.tolerance, folder)
        elif not args.no_clip:
            print(f"\n({CLIP} is absent: clip benchmark skipped)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
