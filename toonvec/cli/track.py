"""``toonvec track CLIP -o CLIP.track.json``: the tracker on the command line.

Only argument handling lives here; ``toonvec.cli`` turns any ToonvecError into one line on
stderr and its exit code.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import UsageError


def _smoothing_pair(text: str) -> tuple[str, float]:
    key, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE such as eyes.min_cutoff=1.5, not {text!r}")
    try:
        number = float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{key}: {value!r} is not a number") from None
    if not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"{key}: {value!r} is not a finite number")
    return key.strip(), number


def add_track_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``track`` subcommand's options."""
    parser.add_argument("clip", metavar="CLIP", help="a video (mp4, mov, avi, mkv, webm ...), an image sequence "
                        "pattern such as frames/%%04d.png, or a still image")
    parser.add_argument("-o", "--output", default=None, help="track file to write (default: CLIP.track.json)")
    parser.add_argument("--face", type=int, default=0, metavar="N",
                        help="which face to follow: 0 = the largest at the first detection (default), 1 = the next ...")
    parser.add_argument("--start", type=float, default=None, metavar="SECONDS", help="track from this time on")
    parser.add_argument("--end", type=float, default=None, metavar="SECONDS", help="track up to this time")
    parser.add_argument("--partial", action="store_true",
                        help="keep the frames decoded before a broken clip's break (with a warning) instead of failing")
    parser.add_argument("--no-smoothing", action="store_true", help="write the raw tracker output")
    parser.add_argument("--smoothing", action="append", type=_smoothing_pair, default=[], metavar="KEY=VALUE",
                        help="One Euro setting, e.g. eyes.min_cutoff=1.0 or mouth.beta=20 (groups: points, eyes, "
                        "mouth, head, pose; parameters: min_cutoff, beta, d_cutoff); repeatable")


def default_output(clip: str) -> Path:
    """``talk.mp4`` -> ``talk.mp4.track.json``; an image-sequence pattern -> ``track.json`` beside its files."""
    if "%" in clip:
        return Path(clip).parent / "track.json"
    return Path(clip + ".track.json")


def run_track(args: argparse.Namespace) -> int:
    """Track ``args.clip`` and write the track file; returns the exit code."""
    from ..api import track
    from . import say

    if args.no_smoothing and args.smoothing:
        raise UsageError("--no-smoothing and --smoothing contradict each other")
    smoothing: dict[str, float] | bool | None = False if args.no_smoothing else (dict(args.smoothing) or None)
    output = Path(args.output) if args.output else default_output(args.clip)
    result = track(args.clip, output, force=args.force, face=args.face, smoothing=smoothing, progress=not args.quiet,
                   partial=args.partial, start=args.start, end=args.end)
    if not args.quiet:
        for message in result.warnings:
            say("warning: ", message)
        found = sum(1 for obs in result.frames if obs.found)
        blinks = f", {len(result.blinks)} blink(s)" if result.blinks else ""
        dark = sum(b - a + 1 for a, b in result.unreliable)
        unsure = f", {dark} dark or unsure frame(s)" if dark else ""
        say("", f"a face in {found} of {len(result.frames)} frames{blinks}{unsure} -> {output}")
    return 0
