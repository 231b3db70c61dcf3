"""Decode a video in an ffmpeg process: grey frames on a pipe, with the container's times.

Why a process: the tracker needs grey levels only, and decoding in a process of its own runs on
another core while this one loads the landmark model and tracks (decoding in a thread of this
process would share its interpreter lock with the tracker). ffmpeg hands over the luma plane of
its decoder's own planes (``format=yuv420p,extractplanes=y``: nothing is converted for nearly
every video, another format is converted to 4:2:0 first), and the levels are mapped to grey here
(:func:`to_grey`, exactly ffmpeg's own ``-pix_fmt gray`` at every level: :func:`grey_table`),
which was a quarter of ffmpeg's CPU (0.9 s of a 360-frame 1080p clip's 3.75 s). Whether the plane
is at video range (16-235) or full range (0-255) is what ffmpeg's log says of its output stream,
read before the first frame is handed over. No colour frame is ever made, and a third of the
bytes of BGR cross the pipe. This is imageio-ffmpeg's binary, the one ``formats/ffmpeg.py``
encodes with.

ffmpeg decodes ahead of its reader into a queue of its own (the ``fifo`` muxer), so the frames of
the second or so that toonvec spends loading the landmark model are ready when tracking starts.

Times: ffmpeg's ``showinfo`` filter reports each frame's presentation timestamp and its time base
on stderr, in the order the frames are written. A reader thread turns those lines into
(milliseconds, width, height) per frame, which is what OpenCV's ``CAP_PROP_POS_MSEC`` gives for
the same frame (both subtract the start of the file). Every decoded frame is written once
(``-fps_mode passthrough``), so a variable frame rate keeps its timing.

The process runs in a session of its own, so a Ctrl-C reaches toonvec only, which stops ffmpeg
on its way out (:meth:`GreyDecoder.close`); if toonvec dies outright, ffmpeg's next write fails
on the closed pipe and it ends.
"""

from __future__ import annotations

import io
import os
import queue
import re
import signal
import subprocess
import threading
from collections import deque
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np

#: The pipe's buffer is raised to this (Linux allows it unprivileged), so ffmpeg writes a frame
#: in a few large steps instead of sixteen-odd 64 KB ones.
_PIPE_BYTES = 1 << 20
#: Times and sizes first, then the planes toonvec reads (unchanged when the video holds them).
_FILTERS = "showinfo=checksum=0,format=yuv420p,extractplanes=y"
#: ffmpeg's grey is stepped down this many levels as it is read: OpenCV's BGR frames, greyed, come
#: out about a level below the luma plane (measured on obama2s, the sample clip and blink-smile:
#: mean difference +0.98 to +1.42 levels without the step, +0.03 to +0.42 with it; mean absolute
#: 1.27-1.42 without, 0.51-0.66 with), so tracks stay what OpenCV's frames gave. Done by the same
#: table as the range (0.2 ms a 1080p frame), not by ffmpeg's lut filter, which costs five times as much.
_STEP = 1
#: How far ffmpeg decodes ahead of the reader: its fifo muxer holds up to this many frames (within
#: this many bytes) while toonvec is busy elsewhere, above all loading dlib's predictor (0.65 s, when
#: nothing of toonvec reads the pipe, in which ffmpeg decodes about 130 frames of 1080p on one
#: core): 128 frames of 1080p is 256 MB, held only until the tracker catches up.
_AHEAD_FRAMES = (4, 128)
_AHEAD_BYTES = 256 << 20
_PREFIX = rb"^\[Parsed_showinfo_\d+ @ [^\]]*\] "
_CONFIG = re.compile(_PREFIX + rb"config in time_base: (\d+)/(\d+)")
_FRAME = re.compile(_PREFIX + rb"n:\s*\d+ pts:\s*(-?\d+|NOPTS) .*? s:(\d+)x(\d+) ")
_SHOWINFO = re.compile(_PREFIX)
#: The output's stream in ffmpeg's log, after its ``Output #0`` line: its plane is full range
#: when it says ``gray(pc``.
_OUTPUT = re.compile(rb"^Output #0")
_OUTPUT_VIDEO = re.compile(rb"^\s+Stream #\d+:\d+.*?: Video: rawvideo\b.*?, gray(\(pc\b)?")
#: How long the first frame waits for that line (it comes with the header, before any frame's bytes).
_RANGE_WAIT = 10.0


def ffmpeg_executable() -> str | None:
    """imageio-ffmpeg's binary, or None when it is not installed (OpenCV decodes then)."""
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        return None


def grey_table(full_range: bool) -> np.ndarray:
    """Luma levels to the grey levels ffmpeg's ``-pix_fmt gray`` gives (video range 16-235
    stretched to 0-255, rounded half to even, as measured at every level; full range as it is),
    each stepped down by ``_STEP`` (saturating at 0)."""
    levels = np.arange(256.0)
    if not full_range:
        levels = np.clip(np.round((levels - 16) * 255 / 219), 0, 255)
    return np.clip(levels - _STEP, 0, 255).astype(np.uint8)


def to_grey(luma: np.ndarray, full_range: bool) -> np.ndarray:
    """``grey_table`` applied to ``luma`` in place, as arithmetic: a table lookup cost 0.6-0.8 ms a
    1080p frame on the tracker's core, this 0.4 ms at video range (the same value at every level,
    which the tests check) and 0.04 ms at full range."""
    if full_range:
        return cv2.subtract(luma, _STEP, dst=luma)  # saturating: 0 stays 0
    cv2.addWeighted(luma, 255 / 219, luma, 0, -16 * 255 / 219 - _STEP, dst=luma)  # rounds, saturates at 0
    return cv2.min(luma, 255 - _STEP, dst=luma)


def _fill(stream: io.RawIOBase, view: memoryview) -> bool:
    """Fill ``view`` from the pipe; False when the pipe ends first."""
    got = 0
    while got < len(view):
        count = stream.readinto(view[got:])
        if not count:
            return False
        got += count
    return True


def _threads() -> int:
    """Decoding threads: the cores the tracker, busy beside it, leaves (one on two cores: a second
    thread there only adds the cost of sharing frames between threads)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    return max(1, cores - 1)


class GreyDecoder:
    """One pass of a video's frames as (grey HxW uint8 array, container time in ms or None).

    After the frames run out, :attr:`failure` says why ffmpeg stopped when it did not finish
    cleanly (its exit code or signal and its last line), else it is None. ``max_pixels`` bounds a
    frame's size, checked before its bytes are read; ``frame_pixels`` (the header's frame size, when
    known) sizes the decode-ahead queue.
    """

    def __init__(self, path: str | os.PathLike[str], *, executable: str, max_pixels: int,
                 frame_pixels: int = 0) -> None:
        self.path = os.fspath(path)
        self.max_pixels = max_pixels
        self.failure: str | None = None
        ahead = max(_AHEAD_FRAMES[0], min(_AHEAD_FRAMES[1], _AHEAD_BYTES // max(frame_pixels, 1)))
        command = [executable, "-hide_banner", "-nostdin", "-nostats", "-loglevel", "info",
                   "-threads", str(_threads()), "-i", "file:" + os.fspath(Path(path).absolute()),
                   "-map", "0:v:0", "-an", "-sn", "-dn",
                   "-fps_mode", "passthrough", "-vf", _FILTERS, "-c:v", "rawvideo", "-pix_fmt", "gray",
                   "-f", "fifo", "-fifo_format", "rawvideo", "-queue_size", str(ahead), "pipe:1"]
        self._process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                         stderr=subprocess.PIPE, bufsize=0, start_new_session=True)
        self._stopped = False
        #: The plane's range, as ffmpeg's log says of its output (set once that line is read).
        self.full_range: bool | None = None
        self._range_said = threading.Event()
        try:
            import fcntl

            fcntl.fcntl(self._process.stdout.fileno(), fcntl.F_SETPIPE_SZ, _PIPE_BYTES)  # type: ignore[union-attr, attr-defined]
        except (ImportError, AttributeError, OSError):
            pass  # another system, or a lower limit: the default buffer works, in smaller steps
        self._frames: queue.Queue[tuple[float | None, int, int] | None] = queue.Queue()
        self._last_lines: deque[str] = deque(maxlen=3)
        self._reader = threading.Thread(target=self._read_log, name="toonvec-ffmpeg-log", daemon=True)
        self._reader.start()

    @property
    def pid(self) -> int:
        """The ffmpeg process's id."""
        return self._process.pid

    def _read_log(self) -> None:
        """Turn ffmpeg's stderr into frame records; keep its last other lines for an error message."""
        assert self._process.stderr is not None
        # Buffered: the pipe itself is unbuffered (for the frames' reads), and line by line it
        # would be read a byte per system call.
        stream = io.open(self._process.stderr.fileno(), "rb", closefd=False)
        numerator, denominator = 0, 1
        output = False
        try:
            for line in stream:
                frame = _FRAME.match(line)
                if frame is not None:
                    pts, width, height = frame.groups()
                    ms = None if pts == b"NOPTS" or numerator == 0 else int(pts) * (numerator / denominator) * 1000
                    self._frames.put((ms, int(width), int(height)))
                    continue
                config = _CONFIG.match(line)
                if config is not None:
                    numerator, denominator = int(config[1]), max(int(config[2]), 1)
                elif output and not self._range_said.is_set() and (video := _OUTPUT_VIDEO.match(line)) is not None:
                    self.full_range = video[1] is not None
                    self._range_said.set()
                elif _OUTPUT.match(line):
                    output = True
                elif not _SHOWINFO.match(line) and line.strip():
                    self._last_lines.append(line.decode("utf-8", "replace").strip()[:300])
        except (OSError, ValueError):
            pass  # the pipe was closed under us: close() is ending the run
        finally:
            self._range_said.set()  # or never will be: ffmpeg's log has ended
            self._frames.put(None)

    def __iter__(self) -> Iterator[tuple[np.ndarray, float | None]]:
        stream = self._process.stdout
        assert stream is not None
        full_range: bool | None = None
        while True:
            record = self._frames.get()
            if record is None:
                if stream.read(1):  # frames its log never announced: an ffmpeg whose log reads otherwise
                    self._not_understood()
                break
            ms, width, height = record
            if width * height > self.max_pixels:
                self.failure = f"a frame of {width}x{height} is over {self.max_pixels // 1_000_000} megapixels"
                return
            image = np.empty((height, width), np.uint8)
            if not _fill(stream, memoryview(image).cast("B")):
                break  # ffmpeg stopped mid-frame: its exit says why
            if full_range is None:
                # ffmpeg says its output's range as it writes the header, before the first frame's
                # bytes: the line is at most a moment behind them, unless its log reads otherwise.
                if not self._range_said.wait(_RANGE_WAIT) or self.full_range is None:
                    self._not_understood()
                    break
                full_range = self.full_range
            to_grey(image, full_range)
            yield image, ms
        self._finish()

    def _not_understood(self) -> None:
        """Fail the run as one whose log this toonvec cannot read, and stop ffmpeg."""
        self.failure = "ffmpeg's frame log was not understood (an ffmpeg this toonvec does not know)"
        if self._process.poll() is None:
            self._stopped = True
            self._process.kill()

    def _finish(self) -> None:
        """Wait for ffmpeg's exit and record why it failed, if it did."""
        code = self._process.wait()
        self._reader.join()
        if code == 0 or self._stopped or self.failure is not None:
            return
        if code < 0:
            try:
                how = f"stopped by {signal.Signals(-code).name}"
            except ValueError:
                how = f"stopped by signal {-code}"
        else:
            how = f"exit code {code}"
        said = f": {self._last_lines[-1]}" if self._last_lines else ""
        self.failure = f"the ffmpeg decoder failed ({how}){said}"

    def close(self) -> None:
        """Stop ffmpeg if it still runs and release its pipes; safe to call twice."""
        if self._process.poll() is None:
            self._stopped = True
            self._process.kill()
        self._process.wait()
        self._reader.join()  # ffmpeg's end closed its stderr: the reader is done
        for stream in (self._process.stdout, self._process.stderr):
            if stream is not None:
                stream.close()
