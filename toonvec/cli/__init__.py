"""The command line: parse arguments, build a job, run it, report errors in one line.

Every failure a user can cause is a :class:`~toonvec.errors.ToonvecError`;
it becomes one line on stderr and that class's exit code. A traceback is
shown only with ``--verbose``. The library names options as Python does
(``neutral_frame``); this layer shows them as flags (``--neutral-frame``).
"""

from __future__ import annotations

import argparse
import atexit
import os
import signal
import sys
import threading
import traceback
from collections.abc import Sequence
from typing import Any, NoReturn

from .. import __version__
from ..errors import (
    ClipError,
    ExportError,
    Interrupted,
    ModelError,
    NoFaceError,
    OptionError,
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
    lines.append("  129  SIGHUP, 143 SIGTERM: stopped by that signal; nothing partial was left behind")
    return "\n".join(lines)


def flag(option: str) -> str:
    """The command-line spelling of a library option name."""
    return "--" + option.replace("_", "-")


#: The flags every subcommand takes, and what each means: one grammar for the whole command line.
SHARED_FLAGS = (
    ("-q", "--quiet", "print nothing on stderr but an error (no progress bar, warnings or summary)"),
    ("-v", "--verbose", "show a traceback with an error"),
    ("-f", "--force", "replace outputs that exist (never an input)"),
)


def shared_flags() -> argparse.ArgumentParser:
    """The parent parser of :data:`SHARED_FLAGS`, given to the command and to every subcommand, so
    ``toonvec -q draw`` and ``toonvec draw -q`` mean the same. Their default is left out
    (SUPPRESS): a subcommand's default would otherwise overwrite a flag given before it."""
    common = _Parser(add_help=False)
    for short, long, text in SHARED_FLAGS:
        common.add_argument(short, long, action="store_true", default=argparse.SUPPRESS, help=text)
    return common


def _shared_defaults(args: argparse.Namespace) -> argparse.Namespace:
    for _, long, _ in SHARED_FLAGS:
        name = long[2:]
        if not hasattr(args, name):
            setattr(args, name, False)
    return args


def _verbose_in(argv: Sequence[str]) -> bool:
    """Whether ``argv`` asks for tracebacks, read before (or without) parsing it: ``-v``,
    ``--verbose`` or ``-v`` among grouped short flags (``-qv``), up to a ``--``."""
    letters = {short[1] for short, _, _ in SHARED_FLAGS}
    for word in argv:
        if word == "--":
            return False
        if word == "--verbose" or (word.startswith("-") and not word.startswith("--") and len(word) > 1
                                   and "v" in word[1:] and set(word[1:]) <= letters):
            return True
    return False


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The whole command line; with ``command``, only that subcommand's arguments are built (the
    others are listed): export's format list imports every format, which ``track`` never needs."""
    from .draw import add_draw_arguments, run_draw, run_models
    from .export import add_export_arguments, run_export
    from .model import add_model_arguments, run_model
    from .track import add_track_arguments, run_track

    common = shared_flags()
    parser = _Parser(
        prog="toonvec",
        description="Turn a video of a talking face into a vector cartoon animation.",
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
        parents=[common],
    )
    parser.add_argument("--version", action="version", version=f"toonvec {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    table = (
        ("models", "list the built-in face models", None, None, run_models),
        ("draw", "draw a model's neutral face (frontal or turned) as SVG or PNG",
         "Draw a face model's neutral pose. OUT's extension picks the format: .svg or .png.",
         add_draw_arguments, run_draw),
        ("track", "track the face in a clip and write a track file (points, head pose, confidence per frame)",
         "Track a talking face: named feature points, head pose and confidence per frame.",
         add_track_arguments, run_track),
        ("export", "turn a clip (or a track file) into a cartoon animation: lottie, svg, tgs, frames, mp4, html",
         "Track the face in a clip, drive a face model with it, and write the animation. The format comes "
         "from --format, else from OUT's extension (.json lottie, .lottie dotLottie with colour themes, .svg "
         "animated SVG, .tgs Telegram sticker, "
         ".mp4 preview with the clip's sound, .html web page, .m4a the sound alone, a folder for frame sequences), "
         "else lottie.",
         add_export_arguments, run_export),
        ("model", "build a personal face model from one photo (toonvec model PHOTO -o me.json)",
         "Build a face model from one frontal, neutral photo: the face's proportions, hair outline, ears "
         "and colours; usable wherever a model is (--model me.json).",
         add_model_arguments, run_model),
    )
    for name, summary, description, add_arguments, run in table:
        sub = commands.add_parser(name, help=summary, description=description, parents=[common])
        if add_arguments is not None and command in (None, name):
            add_arguments(sub)
        sub.set_defaults(run=run)
    return parser


def _command_in(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` runs: its first word that is no option (None if there is none)."""
    return next((word for word in argv if not word.startswith("-")), None)


def printable(text: str) -> str:
    """``text`` safe for one terminal line: control characters, escapes and undecodable bytes
    (file names, a file's own strings) shown as Python escapes, never acted on."""
    out = []
    for ch in text:
        code = ord(ch)
        if ch == "\\":
            out.append("\\\\")
        elif 0xDC80 <= code <= 0xDCFF:  # a byte of a file name that is not UTF-8
            out.append(f"\\x{code - 0xDC00:02x}")
        elif ch.isprintable() or ch == " ":
            out.append(ch)
        else:
            out.append(ch.encode("unicode_escape").decode("ascii"))
    return "".join(out)


def size_text(n: int) -> str:
    """A byte count as people read it: 812 B, 52.2 KB, 3.1 MB."""
    return f"{n} B" if n < 1024 else f"{n / 1024:.1f} KB" if n < 1024 * 1024 else f"{n / 1024 / 1024:.1f} MB"


#: Longest line toonvec prints; a file's own text (a track's warnings) can be any size.
MAX_LINE = 1000


def say(kind: str, text: str) -> None:
    """One line on stderr, escaped and bounded."""
    line = printable(text)
    if len(line) > MAX_LINE:
        line = line[:MAX_LINE] + f"... ({len(line) - MAX_LINE} more characters)"
    print(f"toonvec: {kind}{line}", file=sys.stderr)


class _Signals:
    """SIGINT, SIGTERM and SIGHUP all interrupt a run the same way, once.

    The first signal raises KeyboardInterrupt where the program is, so every
    ``finally`` removes its temporary files; later ones are ignored (SIG_IGN,
    which Python's own shutdown does not undo), so a second Ctrl-C cannot cut
    that clean-up or the exit short.
    """

    NAMES = ("SIGINT", "SIGTERM", "SIGHUP")

    def __init__(self) -> None:
        self.received: int | None = None
        self._previous: dict[int, Any] = {}

    @classmethod
    def numbers(cls) -> tuple[int, ...]:
        """The numbers of those of :attr:`NAMES` this system has."""
        return tuple(getattr(signal, name) for name in cls.NAMES if hasattr(signal, name))

    def __enter__(self) -> _Signals:
        for number in self.numbers():
            if threading.current_thread() is not threading.main_thread():
                break
            if signal.getsignal(number) is signal.SIG_IGN:
                continue  # ignored by whoever started us (nohup): keep it that way
            self._previous[number] = signal.signal(number, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        if self.received is not None:
            return  # keep ignoring: a late second signal must not kill the exit either
        for number, handler in self._previous.items():
            signal.signal(number, handler)

    def _handle(self, number: int, frame: object) -> None:
        if self.received is None:
            self.received = number
            for other in self._previous:  # ignored in the kernel: it holds through the interpreter's exit
                signal.signal(other, signal.SIG_IGN)
            raise KeyboardInterrupt

    @property
    def exit_code(self) -> int:
        """130 for Ctrl-C, and 128 + the signal's number for the others (the shell's convention)."""
        return Interrupted.exit_code if self.received in (None, signal.SIGINT) else 128 + self.received


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``toonvec`` command; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    verbose = _verbose_in(argv)
    with _Signals() as signals:
        try:
            args = _shared_defaults(build_parser(_command_in(argv)).parse_args(argv))
            verbose = args.verbose
            if not getattr(args, "run", None):
                build_parser().print_help(sys.stderr)
                return UsageError.exit_code
            return int(args.run(args))
        except BaseException as exc:
            # Once a signal was received, whatever ends the run is that interruption: the
            # KeyboardInterrupt itself, or what a library made of it where it landed (numpy's
            # import turns it into an ImportError, a decoder's read into a ClipError).
            if signals.received is not None or isinstance(exc, KeyboardInterrupt):
                if verbose:
                    traceback.print_exc()
                say("", "interrupted; no partial output was left")
                return signals.exit_code
            if isinstance(exc, BrokenPipeError):
                return 1
            if not isinstance(exc, ToonvecError):
                raise
            if verbose:
                traceback.print_exc()
            if isinstance(exc, OptionError):
                exc.option = flag(exc.option)
            say("error: ", str(exc))
            return exc.exit_code


def entry() -> NoReturn:
    """The ``toonvec`` command and ``python -m toonvec``: :func:`main`, then the process's end, after
    the interpreter's exit handlers but without its teardown.

    Why: everything the run wrote is closed and in place when :func:`main` returns, and freeing
    its objects one by one (the model's arrays, a clip's track and drawings) took 0.1-0.4 s the
    user waited for. And a run stopped by a signal ends with its documented code (130 Ctrl-C, 143
    SIGTERM, 129 SIGHUP): CPython (3.8 on) kills itself by SIGINT in that teardown once a
    KeyboardInterrupt has left code that exec compiled from a string (the methods of a dataclass,
    made as its module is imported), caught or not, so a Ctrl-C landing in an import ended the
    process by SIGINT instead.
    """
    code = main()
    if sys.getprofile() is not None or sys.gettrace() is not None or any(
            t.is_alive() and not t.daemon for t in threading.enumerate() if t is not threading.main_thread()):
        # A profiler or tracer writes its report after this returns; a thread still working (a
        # library's pool) ends as the interpreter lets it, and a signal then stops it at once.
        for number in _Signals.numbers():
            if signal.getsignal(number) is not signal.SIG_IGN:
                signal.signal(number, signal.SIG_DFL)
        sys.exit(code)
    for number in _Signals.numbers():  # the run is over: a signal now changes nothing it did
        signal.signal(number, signal.SIG_IGN)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            code = code or 1  # output that could not be written (a closed pipe) is a failed run
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    entry()
