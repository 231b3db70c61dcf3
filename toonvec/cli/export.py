"""``toonvec export CLIP|TRACK.json``: the main job on the command line.

Arguments become a job (:func:`toonvec.job.make_job`, where every value is
checked) and the pipeline runs it; this module only translates and reports.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..contracts import ExportReport


def add_export_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``export`` subcommand's options."""
    from ..contracts import DEFAULT_TOLERANCE
    from ..formats.registry import exporters

    parser.add_argument("source", nargs="+", metavar="CLIP|TRACK.json",
                        help="a video, a still image, a sound file (.wav .mp3 .m4a .flac .ogg: the voice drives the "
                        "face), or a track file from 'toonvec track'; several, a folder of "
                        "clips or @LIST.txt (one path a line) export a batch into OUT, a folder (exit code: 0 when all "
                        "were written, the failures' own when they agree, else 1)")
    parser.add_argument("-o", "--output", default=None,
                        help="output file (.json .lottie .svg .tgs .mp4 .html .m4a .tsv) or folder (frame sequences); default: beside the clip")
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help="batch: worker processes, each loading the tracker once (default: one per core)")
    parser.add_argument("--dask", default=None, metavar="ADDRESS",
                        help="batch: run the clips on a Dask cluster's workers (tcp://scheduler:8786; toonvec[dask])")
    parser.add_argument("--format", choices=list(exporters()), default=None,
                        help="output format (default: from OUT's extension, else lottie)")
    parser.add_argument("--model", default="male", help="built-in model name, a model JSON file, or an SVG drawing with named parts (default: male)")
    parser.add_argument("--size", type=int, default=None, metavar="N", help="canvas width in pixels (default: the model's, 512)")
    parser.add_argument("--fps", type=float, default=None, metavar="F", help="output frame rate (default: the clip's)")
    parser.add_argument("--start", type=float, default=None, metavar="S", help="first second of the clip to use")
    parser.add_argument("--end", type=float, default=None, metavar="E", help="last second of the clip to use")
    parser.add_argument("--tolerance", type=float, default=None, metavar="PX",
                        help="lottie, svg, tgs, html: largest vertex error, in canvas pixels, that keyframe reduction may "
                        f"leave (default {DEFAULT_TOLERANCE:g})")
    parser.add_argument("--face", type=int, default=0, metavar="N", help="which face to follow (0 = the largest)")
    parser.add_argument("--neutral-frame", type=int, default=None, metavar="N",
                        help="calibrate on this clip frame (default: the first frame with a well-exposed face)")
    parser.add_argument("--side-by-side", action="store_true", help="mp4: show the input frame beside the cartoon")
    parser.add_argument("--audio", action=argparse.BooleanOptionalAction, default=None,
                        help="the clip's sound: inside mp4 and html (default), beside a lottie, svg, tgs, html or "
                        "frame output as OUT.m4a with --audio; --no-audio leaves it out")
    parser.add_argument("--player-url", default=None, metavar="URL",
                        help="lottie-html: where the page loads lottie-web's player from (toonvec never fetches it)")
    parser.add_argument("--mouth", choices=("video", "voice", "both"), default="video",
                        help="what drives the mouth: the tracked video (default), the voice alone (a sound file always "
                        "is), or both: the video's opening with the voice's closures, rounding and teeth")
    parser.add_argument("--text", default=None, metavar="TRANSCRIPT.txt",
                        help="voice: the words spoken (Rhubarb's dialog file), aligned to the speech for better timing")
    parser.add_argument("--language", default="en", metavar="CODE",
                        help="voice: the speech's language; other than en, the mouth follows the sound's energy and "
                        "spectrum (default en)")
    parser.add_argument("--partial", action="store_true",
                        help="use the frames decoded before a broken clip's break (with a warning) instead of failing")


def run_export(args: argparse.Namespace) -> int:
    """Export ``args.source`` as an animation (or a batch of sources, see ``cli/batch.py``); returns the exit code."""
    from ..job import make_job
    from ..pipeline import run
    from . import say
    from .batch import is_batch, run_batch

    if is_batch(args):
        return run_batch(args, export_options(args))
    job = make_job(args.source[0], args.output, **export_options(args))
    for report in run(job, progress=not args.quiet):
        if not args.quiet:
            for message in report.warnings:
                say("warning: ", message)
            say("", summary(report))
    return 0


def export_options(args: argparse.Namespace) -> dict[str, Any]:
    """``make_job``'s keyword arguments from the flags: everything but the source and the output."""
    return {
        "format": args.format, "model": args.model, "size": args.size, "fps": args.fps, "start": args.start,
        "end": args.end, "face": args.face, "neutral_frame": args.neutral_frame, "partial": args.partial,
        "force": args.force, "tolerance": args.tolerance, "side_by_side": args.side_by_side, "audio": args.audio,
        "player_url": args.player_url, "mouth": args.mouth, "text": args.text, "language": args.language,
    }


def summary(report: ExportReport) -> str:
    """One line: what was written, how long, how big, how exact."""
    from . import size_text as _size

    parts = [f"{report.frames} frames", f"{report.duration:.2f} s", _size(report.bytes)]
    if report.gzipped_bytes is not None:
        parts[-1] += f" ({_size(report.gzipped_bytes)} gzipped)"
    if report.keyframes_kept is not None and report.keyframes_total:
        parts.append(f"{report.keyframes_kept}/{report.keyframes_total} keyframes")
    if report.max_error is not None:
        parts.append(f"max error {report.max_error:.3f} px")
    if report.blinks:
        spans = " ".join(f"{a}-{b}" for a, b in report.blinks[:5]) + (" ..." if len(report.blinks) > 5 else "")
        parts.append(f"{len(report.blinks)} blink{'s' if len(report.blinks) > 1 else ''} (frames {spans})")
    if report.unreliable:
        count = sum(b - a + 1 for a, b in report.unreliable)
        parts.append(f"{count} dark or unsure frame{'s' if count > 1 else ''} eased")
    return f"wrote {report.path} ({report.format}): " + ", ".join(parts)
