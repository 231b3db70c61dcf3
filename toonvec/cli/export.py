"""``toonvec export CLIP|TRACK.json``: the main job on the command line.

Only argument handling lives here: the pipeline makes the animation, the
registry picks the exporter, and ``toonvec.cli`` turns any ToonvecError into
one line on stderr and its exit code.
"""

from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

from ..errors import UsageError

#: Longest clip toonvec takes in one run: 20 minutes at 30 fps. A longer one is
#: refused before any work, so a runaway input cannot exhaust memory or disk.
MAX_FRAMES = 36_000


def add_export_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``export`` subcommand's options."""
    from ..formats.registry import exporters

    formats = list(exporters())
    parser.add_argument("source", metavar="CLIP|TRACK.json", help="a video, a still image, or a track file from 'toonvec track'")
    parser.add_argument("-o", "--output", default=None,
                        help="output file (.json .svg .tgs .mp4) or folder (frame sequences); default: beside the clip")
    parser.add_argument("--format", choices=formats, default=None,
                        help="output format (default: from OUT's extension, else lottie)")
    parser.add_argument("--model", default="male", help="built-in model name or a model JSON file (default: male)")
    parser.add_argument("--size", type=int, default=None, metavar="N", help="canvas width in pixels (default: the model's, 512)")
    parser.add_argument("--fps", type=float, default=None, metavar="F", help="output frame rate (default: the clip's)")
    parser.add_argument("--start", type=float, default=None, metavar="S", help="first second of the clip to use")
    parser.add_argument("--end", type=float, default=None, metavar="E", help="last second of the clip to use")
    parser.add_argument("--tolerance", type=float, default=None, metavar="PX",
                        help="largest vertex error, in canvas pixels, that keyframe reduction may leave (default 0.25)")
    parser.add_argument("--face", type=int, default=0, metavar="N", help="which face to follow (0 = the largest)")
    parser.add_argument("--neutral-frame", type=int, default=None, metavar="N",
                        help="calibrate on this clip frame (default: the first frame with a well-exposed face)")
    parser.add_argument("--side-by-side", action="store_true", help="mp4: show the input frame beside the cartoon")
    parser.add_argument("--partial", action="store_true",
                        help="use the frames decoded before a broken clip's break (with a warning) instead of failing")
    parser.add_argument("-f", "--force", action="store_true", help="overwrite the output if it exists")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bar and no summary on stderr")


def default_output(source: Path, extensions: tuple[str, ...], directory: bool) -> Path:
    """Beside the clip: ``talk.mp4`` -> ``talk.json``; a track ``talk.mp4.track.json`` -> ``talk.json``."""
    name = source.name
    for ending in (".track.json", ".json"):
        if name.lower().endswith(ending):
            name = name[: -len(ending)]
            break
    stem = Path(name).stem if Path(name).suffix else name
    if directory:
        return source.with_name(f"{stem}_frames")
    candidate = source.with_name(stem + extensions[0])
    if candidate.resolve() == source.resolve():
        candidate = source.with_name(f"{stem}.toon{extensions[0]}")
    return candidate


def _check_numbers(args: argparse.Namespace) -> None:
    if args.size is not None and not 16 <= args.size <= 4096:
        raise UsageError(f"--size must be between 16 and 4096 pixels, not {args.size}")
    if args.tolerance is not None and not (math.isfinite(args.tolerance) and 0 < args.tolerance <= 50):
        raise UsageError(f"--tolerance must be more than 0 and at most 50 pixels, not {args.tolerance}")
    if args.face < 0:
        raise UsageError(f"--face must be 0 or more, not {args.face}")


def _check_length(source: Path, start: float | None, end: float | None) -> None:
    """Refuse a clip (or the window of it asked for) too long for one run, before decoding it."""
    from ..clip import open_clip
    from ..pipeline import is_track_file

    if is_track_file(source):
        return
    with open_clip(source) as clip:
        count, fps = clip.info.frame_count, clip.info.fps
    if fps > 0 and (start is not None or end is not None):
        last = count / fps if end is None else min(end, count / fps)
        count = int((last - (start or 0.0)) * fps) + 1
    _refuse_beyond_limit(count, source)


def _refuse_beyond_limit(count: int, source: Path) -> None:
    if count > MAX_FRAMES:
        raise UsageError(
            f"has {count} frames; toonvec exports at most {MAX_FRAMES} in one run: pick a window with --start/--end",
            path=source,
        )


def source_inputs(source: Path) -> list[Path]:
    """Every file a run reads from ``source``: the clip, an image sequence's frames, or a track
    file and the clip it names (which a side-by-side preview reads again)."""
    from ..atomic import sequence_files
    from ..clip import is_sequence_pattern
    from ..pipeline import is_track_file

    text = str(source)
    if is_sequence_pattern(text):
        return [source, *sequence_files(text)]
    if not is_track_file(source) or not source.is_file():
        return [source]
    from ..track.trackfile import load_track

    clip = Path(load_track(source).clip.path)
    return [source, clip, source.parent / clip]


def run_export(args: argparse.Namespace) -> int:
    """Export ``args.source`` as an animation; returns the exit code."""
    from ..atomic import check_output_path, is_toonvec_folder
    from ..formats.registry import exporters, find_exporter
    from ..model import load_model
    from ..pipeline import animation_from_track, load_source
    from ..progress import Progress

    _check_numbers(args)
    source = Path(args.source)
    if args.output is None:
        exporter = exporters()[args.format or "lottie"]
        output = default_output(source, exporter.extensions or ("",), exporter.directory)
    else:
        output = Path(args.output)
        exporter = find_exporter(output, args.format)
    model = load_model(args.model)
    check_output_path(output, force=args.force, inputs=[*source_inputs(source), Path(model.source)])
    if output.exists() and output.is_dir() != exporter.directory:
        kind = "a folder" if exporter.directory else "a file"
        raise UsageError(f"exists and is not {kind}; choose another output", path=output)
    if exporter.directory and output.is_dir() and not is_toonvec_folder(output):
        raise UsageError("is a folder toonvec did not write; it is never replaced, choose another output", path=output)
    if args.side_by_side and exporter.name != "mp4":
        raise UsageError("--side-by-side only applies to the mp4 preview")
    _check_length(source, args.start, args.end)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a partial clip's warning is printed below as one line
        track = load_source(source, face=args.face, progress=not args.quiet, partial=args.partial,
                            start=args.start, end=args.end)
    _refuse_beyond_limit(len(track.frames), source)
    animation = animation_from_track(track, model, size=args.size, fps=args.fps,
                                     neutral_frame=args.neutral_frame, with_source=args.side_by_side)
    with Progress(animation.frame_count, not args.quiet, exporter.name) as bar:
        options = exporter.options_from({"tolerance": args.tolerance, "side_by_side": args.side_by_side})
        report = exporter.export(animation, output, options, bar.update)
    for message in track.warnings:
        print(f"toonvec: warning: {message}", file=sys.stderr)
    if not args.quiet:
        print(f"toonvec: {summary(report)}", file=sys.stderr)
    return 0


def summary(report) -> str:
    """One line: what was written, how long, how big, how exact."""
    parts = [f"{report.frames} frames", f"{report.duration:.2f} s", _size(report.bytes)]
    if report.gzipped_bytes is not None:
        parts[-1] += f" ({_size(report.gzipped_bytes)} gzipped)"
    if report.keyframes_kept is not None and report.keyframes_total:
        parts.append(f"{report.keyframes_kept}/{report.keyframes_total} keyframes")
    if report.max_error is not None:
        parts.append(f"max error {report.max_error:.3f} px")
    return f"wrote {report.path} ({report.format}): " + ", ".join(parts)


def _size(n: int) -> str:
    return f"{n} B" if n < 1024 else f"{n / 1024:.1f} KB" if n < 1024 * 1024 else f"{n / 1024 / 1024:.1f} MB"
