"""ffmpeg's log, read on a thread of its own, as one record per frame it writes.

Why a module: the decoder (:mod:`toonvec.decoder`) sizes and times every frame it reads from
ffmpeg's pipe by what ``showinfo`` said of that frame (pts and time base, pixel format, sample
aspect, ``s:WxH``, then its ``color_range`` line), never by the header; the plane's range comes
from the output stream's line; everything else is kept, last lines only, for an error message.
"""

from __future__ import annotations

import io
import queue
import re
import threading
from collections import deque
from dataclasses import dataclass, field

from toonvec.letterbox import Geometry, sample_aspect

_PREFIX = rb"^\[Parsed_showinfo_\d+ @ [^\]]*\] "
_CONFIG = re.compile(_PREFIX + rb"config in time_base: (\d+)/(\d+)")
_FRAME = re.compile(_PREFIX + rb"n:\s*\d+ pts:\s*(-?\d+|NOPTS) .*?fmt:(\S+) .*? (?:sar:(\d+/\d+) )?s:(\d+)x(\d+) ")
#: The line showinfo prints after each frame's: its range as the frame says it (``unknown`` when unsaid).
_COLOUR = re.compile(_PREFIX + rb"color_range:(\w+)")
_SHOWINFO = re.compile(_PREFIX)
#: The output's stream in ffmpeg's log, after its ``Output #0`` line: its plane is full range
#: when it says ``gray(pc``.
_OUTPUT = re.compile(rb"^Output #0")
_OUTPUT_VIDEO = re.compile(rb"^\s+Stream #\d+:\d+.*?: Video: rawvideo\b.*?, gray(\(pc\b)?")


@dataclass
class Shown:
    """A frame as the log announced it; ``colour`` (its range line's word) is final once ``settled``."""

    ms: float | None
    geometry: Geometry
    format: str
    colour: str | None = None
    settled: threading.Event = field(default_factory=threading.Event)


class FrameLog:
    """The reader of ffmpeg's stderr (``fd``): :attr:`frames` gets a :class:`Shown` per frame line,
    then None when the log ends; :attr:`full_range` is set (and :attr:`range_said`) once the output
    stream's line is read."""

    def __init__(self, fd: int) -> None:
        self._fd = fd
        self.frames: queue.Queue[Shown | None] = queue.Queue()
        self.full_range: bool | None = None
        self.range_said = threading.Event()
        self.last_lines: deque[str] = deque(maxlen=3)
        self._thread = threading.Thread(target=self._read, name="toonvec-ffmpeg-log", daemon=True)
        self._thread.start()

    def join(self, timeout: float) -> None:
        """Wait (a bounded while) for the log's end."""
        self._thread.join(timeout)

    def is_alive(self) -> bool:
        """Whether the reader still reads (its descriptor must then stay open)."""
        return self._thread.is_alive()

    def _read(self) -> None:
        # Buffered: the pipe itself is unbuffered (for the frames' reads), and line by line it
        # would be read a byte per system call.
        stream = io.open(self._fd, "rb", closefd=False)
        numerator, denominator = 0, 1
        output = False
        shown: Shown | None = None  # the last frame announced, until its range line is read
        try:
            for line in stream:
                frame = _FRAME.match(line)
                if frame is not None:
                    if shown is not None:
                        shown.settled.set()  # no range line: an ffmpeg that prints none
                    pts, form, sar, width, height = frame.groups()
                    ms = None if pts == b"NOPTS" or numerator == 0 else int(pts) * (numerator / denominator) * 1000
                    geometry = Geometry(int(width), int(height), sample_aspect(sar.decode()) if sar else 1.0)
                    shown = Shown(ms, geometry, form.decode("ascii", "replace"))
                    self.frames.put(shown)
                elif (colour := _COLOUR.match(line)) is not None:
                    if shown is not None:
                        shown.colour = colour[1].decode("ascii", "replace")
                        shown.settled.set()
                        shown = None
                elif (config := _CONFIG.match(line)) is not None:
                    numerator, denominator = int(config[1]), max(int(config[2]), 1)
                elif output and not self.range_said.is_set() and (video := _OUTPUT_VIDEO.match(line)) is not None:
                    self.full_range = video[1] is not None
                    self.range_said.set()
                elif _OUTPUT.match(line):
                    output = True
                elif not _SHOWINFO.match(line) and line.strip():
                    self.last_lines.append(line.decode("utf-8", "replace").strip()[:300])
        except (OSError, ValueError):
            pass  # the pipe was closed under us: close() is ending the run
        finally:
            if shown is not None:
                shown.settled.set()
            self.range_said.set()  # or never will be: ffmpeg's log has ended
            self.frames.put(None)
