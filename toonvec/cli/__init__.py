"""The command line: parse arguments, call the library, report errors in one line.

Every failure a user can cause is a :class:`~toonvec.errors.ToonvecError`;
it becomes one line on stderr and that class's exit code. A traceback is
shown only with ``--verbose``.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from collections.abc import Sequence
from pathlib import Path

from .. import __version__
from ..atomic import check_output_path
from ..errors import (
    ClipError,
    ExportError,
    Interrupted,
    ModelError,
    NoFaceError,
    ToonvecError,
    TopologyError,
    TrackError,
    UsageError,
)

EXIT_CODES = (UsageError, ClipError, NoFaceError, ModelError, TrackError, TopologyError, ExportError, Interrupted)


class _Parser(argparse.ArgumentParser):
    """argparse that raises UsageError instead of printing usage and exiting with 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{message} (see '{self.prog} --help')")


def _epilog() -> str:
    lines = ["exit codes:", "  0    success", "  1    other error"]
    for cls in EXIT_CODES:
        lines.append(f"  {cls.exit_code:<4} {cls.__name__}: {(cls.__doc__ or '').strip().splitlines()[0]}")
    return "\n".join(lines)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="toonvec",
        description="Turn a video of a talking face into a vector cartoon animation.",
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"toonvec {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="show a traceback on errors")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    models = commands.add_parser("models", help="list the built-in face models")
    models.set_defaults(run=_run_models)

    draw = commands.add_parser(
        "draw",
        help="draw a model's neutral face (frontal or turned) as SVG or PNG",
        description="Draw a face model's neutral pose. OUT's extension picks the format: .svg or .png.",
    )
    draw.add_argument("--model", default="male", help="built-in model name or a model JSON file (default: male)")
    draw.add_argument("--turn", type=float, default=0.0, help="head turn t of Algorithm 2.4, in model units (default 0)")
    draw.add_argument("--size", type=int, default=None, help="canvas width in pixels (default: the model's)")
    draw.add_argument("--background", default=None, help="PNG background colour #rrggbb (default: transparent)")
    draw.add_argument("-o", "--output", required=True, help="OUT.svg or OUT.png")
    draw.add_argument("-f", "--force", action="store_true", help="overwrite OUT if it exists")
    draw.set_defaults(run=_run_draw)

    from .track import add_track_arguments, run_track

    track = commands.add_parser(
        "track",
        help="track the face in a clip and write a track file (points, head pose, confidence per frame)",
        description="Track a talking face: dlib 68-point landmarks mapped to the face model's point names.",
    )
    add_track_arguments(track)
    track.set_defaults(run=run_track)

    from .export import add_export_arguments, run_export

    export = commands.add_parser(
        "export",
        help="turn a clip (or a track file) into a cartoon animation: lottie, svg, tgs, frames, mp4",
        description="Track the face in a clip, drive a face model with it, and write the animation. "
        "The format comes from --format, else from OUT's extension (.json lottie, .svg animated SVG, "
        ".tgs Telegram sticker, .mp4 preview, a folder for frame sequences), else lottie.",
    )
    add_export_arguments(export)
    export.set_defaults(run=run_export)
    return parser


def _check_size(size: int | None) -> None:
    if size is not None and not 16 <= size <= 4096:
        raise UsageError(f"--size must be between 16 and 4096 pixels, not {size}")


def _run_models(args: argparse.Namespace) -> int:
    from ..model import builtin_names, load_model

    for name in builtin_names():
        print(f"{name:10} {load_model(name).description}")
    return 0


def _run_draw(args: argparse.Namespace) -> int:
    from ..draw import Pose, draw_face
    from ..formats.raster import write_png
    from ..formats.svg import write_svg
    from ..model import load_model

    _check_size(args.size)
    output = Path(args.output)
    suffix = output.suffix.lower()
    if suffix not in (".svg", ".png"):
        raise UsageError("the output must end in .svg or .png", path=output)
    if args.background is not None and not _is_colour(args.background):
        raise UsageError(f"--background must be a colour like #ffffff, not {args.background!r}")
    model = load_model(args.model)
    check_output_path(output, force=args.force, inputs=[Path(model.source)])
    drawing = draw_face(model, Pose(model.points, turn=args.turn), size=args.size)
    if suffix == ".svg":
        write_svg(drawing, output)
    else:
        write_png(drawing, output, background=args.background)
    return 0


def _is_colour(text: str) -> bool:
    return len(text) == 7 and text[0] == "#" and all(c in "0123456789abcdefABCDEF" for c in text[1:])


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``toonvec`` command; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    verbose = "-v" in argv or "--verbose" in argv
    try:
        args = build_parser().parse_args(argv)
        if not getattr(args, "run", None):
            build_parser().print_help(sys.stderr)
            return UsageError.exit_code
        return args.run(args)
    except ToonvecError as exc:
        if verbose:
            traceback.print_exc()
        print(f"toonvec: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        if verbose:
            traceback.print_exc()
        print("toonvec: interrupted; no partial output was left", file=sys.stderr)
        return Interrupted.exit_code
    except BrokenPipeError:
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
