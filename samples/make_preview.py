"""Export the sample clip as the animated SVGs the README shows (both models).

Run from the repo root: ``python samples/make_preview.py``. It runs the real
pipeline (tracker, transformer, drawer, animated-SVG exporter) on
``samples/talking.mp4`` and writes ``samples/talking-female.svg`` and
``samples/talking-male.svg`` (a tolerance of 0.5 px keeps them small).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

from toonvec.formats.registry import export
from toonvec.model import load_model
from toonvec.pipeline import animation_from_track
from toonvec.tracker import track_clip

HERE = Path(__file__).resolve().parent


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clip", default=str(HERE / "talking.mp4"))
    parser.add_argument("--size", type=int, default=256)
    args = parser.parse_args(argv)
    track = track_clip(args.clip)
    for name in ("female", "male"):
        out = HERE / f"talking-{name}.svg"
        report = export(animation_from_track(track, load_model(name), size=args.size), out, tolerance=0.5)
        print(f"wrote {out.name}: {report.frames} frames, {report.bytes} bytes, max error {report.max_error:.2f} px")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
