"""Handing paths and the error stream to C libraries (OpenCV) safely.

OpenCV takes paths as UTF-8 strings: a file name that is not valid UTF-8
(Python keeps its bytes as lone surrogates) crashes it. :func:`native_path`
gives such a path a safe spelling for the call's duration: a symbolic link
with an ASCII name, in a private temporary folder, to the real file or folder.
C libraries also print their own diagnostics (libpng's "libpng error: ...")
straight to file descriptor 2; :func:`quiet_stderr` keeps a call's own lines
off the user's terminal, where toonvec reports the problem in its one line.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

#: Largest picture toonvec decodes: 40 megapixels (8K UHD is 33).
MAX_PIXELS = 40_000_000


def is_native(text: str) -> bool:
    """Whether ``text`` can be handed to a library that wants UTF-8."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


def _ascii_suffix(name: str) -> str:
    suffix = Path(name).suffix
    return suffix if suffix.isascii() and is_native(suffix) else ""


@contextmanager
def native_path(path: str | os.PathLike[str], *, folder_only: bool = False) -> Iterator[str]:
    """``path`` spelled so OpenCV can open it (itself when it already can).

    With ``folder_only`` only the folder is linked and the name kept (for an
    image-sequence pattern, or a file about to be created, whose name is safe).
    """
    text = os.fspath(path)
    if is_native(text):
        yield text
        return
    real = Path(os.path.abspath(text))
    scratch = tempfile.mkdtemp(prefix="toonvec-path-")
    try:
        if folder_only or not is_native(real.parent.as_posix()) and is_native(real.name):
            link = Path(scratch) / "folder"
            os.symlink(real.parent, link)
            yield os.fspath(link / real.name)
        else:
            link = Path(scratch) / f"file{_ascii_suffix(real.name)}"
            os.symlink(real, link)
            yield os.fspath(link)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


@contextmanager
def quiet_stderr() -> Iterator[None]:
    """Silence file descriptor 2 (what C code writes to) for the duration of the block."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def quiet_opencv() -> None:
    """Keep OpenCV's and FFmpeg's own warnings ("Failed to write frame", "moov atom not found") off
    stderr, unless the user asked for them (``OPENCV_LOG_LEVEL``, ``OPENCV_FFMPEG_LOGLEVEL``):
    toonvec checks what they warn about and says it in its one line."""
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
    # A decompression bomb (a small PNG that claims 100 000 x 100 000 pixels) is refused by the
    # decoder before it allocates, instead of after.
    os.environ.setdefault("OPENCV_IO_MAX_IMAGE_PIXELS", str(MAX_PIXELS))
    if "OPENCV_LOG_LEVEL" not in os.environ:
        import cv2

        cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)  # its errors too: ours is the one line
