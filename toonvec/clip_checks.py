"""What a clip's path must be before anything reads it: a regular file, checked without blocking.

Why: ``open()`` of a FIFO with no writer, or of some devices, waits for ever, in a C call no
signal handler interrupts; a file is opened with ``O_NONBLOCK`` and judged by its descriptor, so
nothing swapped in after a look at its name can block either.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from toonvec.errors import ClipError


def check_path(path: Path) -> None:
    """Refuse what is plainly not a clip before OpenCV prints its own puzzled messages. Opened
    without blocking and checked on the descriptor: a FIFO swapped in after a look would block."""
    if not path.exists():
        raise ClipError("no such file", path=path)
    if path.is_dir():
        raise ClipError("is a directory, not a clip (for an image sequence give a pattern such as dir/%04d.png)", path=path)
    try:
        handle = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except PermissionError as exc:
        raise ClipError("permission denied", path=path) from exc
    except OSError as exc:
        raise ClipError(f"cannot be read ({exc.strerror or exc})", path=path) from exc
    try:
        if not stat.S_ISREG(os.fstat(handle).st_mode):
            raise ClipError("is not a regular file", path=path)
        first = os.read(handle, 1)
    except OSError as exc:
        raise ClipError(f"cannot be read ({exc.strerror or exc})", path=path) from exc
    finally:
        os.close(handle)
    if not first:
        raise ClipError("is empty (0 bytes)", path=path)


def no_stream(pattern: str, number: int, frame: int) -> None:
    """An image sequence's file ``number``, if it exists, must be a regular file (a FIFO's open blocks)."""
    try:
        mode = os.stat(pattern % number).st_mode
    except OSError:
        return  # no such file: the sequence ends there
    if not stat.S_ISREG(mode):
        raise ClipError(f"the sequence's file {Path(pattern % number).name} is not a regular file", path=pattern,
                        frame=frame)


def check_sequence(pattern: str, start: int) -> None:
    """Every file of an image sequence, from number ``start`` to the first missing one, is a
    regular file: OpenCV opens them as it opens the sequence, where a FIFO would block it."""
    frame = 0
    while os.path.lexists(pattern % (start + frame)):
        no_stream(pattern, start + frame, frame)
        frame += 1
