"""The export side's per-frame work, stage by stage, against decoding the same frames.

    python benchmarks/bench_draw.py [--repeat 5] [--models male female child samples/rigs/inkscape-male.svg]

obama2s is tracked once; then, per model, best of ``--repeat`` interleaved rounds (load noise
filtered), in milliseconds a frame: the transformer (track to poses, ``pose_series``), the drawer
(``draw_face`` at 512 px, pose arrays to Drawings), ``read_tracks`` on drawings already made (the
checks and the gathering into per-shape arrays), and the whole of it as a Lottie export meets it
(``read_tracks(animation_from_track(...))``). The baseline, in the same process, is OpenCV decoding
the clip's frames (1080p): the ratio says how many decodes of a frame the export side costs.
Issue 15's target is the whole ``toonvec export`` within 1.5x of a decode-only process.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from toonvec.contracts import Animation  # noqa: E402
from toonvec.draw.face import draw_face  # noqa: E402
from toonvec.formats.tracks import read_tracks  # noqa: E402
from toonvec.model import load_model  # noqa: E402
from toonvec.pipeline import animation_from_track, load_source, resample, timeline_for  # noqa: E402
from toonvec.transform import track_poses  # noqa: E402
from toonvec.transform.series import pose_series  # noqa: E402

CLIP = ROOT.parent / "shared" / "data" / "obama2s.mp4"
SIZE = 512


def decode(path: Path) -> int:
    import cv2

    capture = cv2.VideoCapture(str(path))
    frames = 0
    while capture.read()[0]:
        frames += 1
    return frames


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--models", nargs="+", default=["male", "female", "child", "samples/rigs/inkscape-male.svg"])
    args = parser.parse_args(argv)
    if not CLIP.is_file():
        print(f"{CLIP} is absent: nothing to measure")
        return 1
    track = load_source(CLIP)
    frames = len(track.frames)
    models = {name: load_model(str(ROOT / name) if name.endswith(".svg") else name) for name in args.models}
    stages: dict[str, dict[str, Callable[[], object]]] = {}
    for name, model in models.items():
        poses = pose_series(track_poses(track, model), tuple(model.points), frames)
        chosen = [poses.pose(i) for i in resample(poses, timeline_for(track, None)).tolist()]
        drawings = [draw_face(model, p, size=SIZE) for p in chosen]
        made = Animation(drawings[0].width, drawings[0].height, 30.0, len(drawings), lambda d=drawings: iter(d))
        stages[name] = {
            "poses": lambda m=model: pose_series(track_poses(track, m), tuple(m.points), frames),
            "draw": lambda m=model, c=chosen: [draw_face(m, p, size=SIZE) for p in c],
            "read_tracks": lambda a=made: read_tracks(a),
            "track to tracks": lambda m=model: read_tracks(animation_from_track(track, m, size=SIZE)),
        }
    best: dict[tuple[str, str], float] = {}
    base = float("inf")
    for _ in range(args.repeat):
        start = time.perf_counter()
        decoded = decode(CLIP)
        base = min(base, (time.perf_counter() - start) / decoded)
        for name, timed in stages.items():
            for stage, run in timed.items():
                start = time.perf_counter()
                run()
                key = (name, stage)
                best[key] = min(best.get(key, float("inf")), (time.perf_counter() - start) / frames)
    print(f"\n## Export side per frame: obama2s ({frames} frames), {SIZE} px, best of {args.repeat} "
          f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    print(f"OpenCV decoding of the 1080p clip: {1000 * base:.2f} ms a frame (the baseline)")
    print("| model | poses ms | draw ms | read_tracks ms | track to tracks ms | x decode |")
    print("|---|---|---|---|---|---|")
    for name in stages:
        row = [best[(name, s)] for s in ("poses", "draw", "read_tracks", "track to tracks")]
        cells = " | ".join(f"{1000 * v:.3f}" for v in row)
        print(f"| {Path(name).name} | {cells} | {row[-1] / base:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
