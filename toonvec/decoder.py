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

A picture that changes size, pixel shape or format part-way (clips joined from pieces) is written
by ffmpeg as it is decoded (``-noautoscale``: ffmpeg would otherwise stretch it to the first
frame's size while its log still gave the new one, and the reader, sizing frames by the log, fell
out of step with the pipe and waited forever). Each frame's bytes are read by the size its
``showinfo`` line gives, then fitted into the first frame's geometry here (:mod:`toonvec.letterbox`);
:attr:`GreyDecoder.changes` says where the picture changed. A frame's range is the output
stream's, unless its own ``color_range`` differs from the first frame's.

No wait is unbounded: every read of the pipe and of the frame log waits in steps of
:data:`toonvec.waits.STEP`, so :meth:`GreyDecoder.interrupt` (from another thread) ends the
iteration at once, and a decoder that gives no frame for the stall bound is stopped and said to
have stalled (:attr:`GreyDecoder.stalled`).

The process runs in a session of its own, so a Ctrl-C reaches toonvec only, which stops ffmpeg
on its way out (:meth:`GreyDecoder.close`); if toonvec dies outright, ffmpeg's next write fails
on the closed pipe and it ends.
"""

from __future__ import annotations

import io
import os
import queue
import select
import signal
import subprocess
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from toonvec.framelog import FrameLog, Shown
from toonvec.letterbox import fit
from toonvec.waits import DEFAULT_STALL_SECONDS, STEP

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
#: this many bytes) while toonvec is busy elsewhere, above all loading dlib's predictor (0.65 s).
#: 32 frames of 1080p is 64 MB. The tracker is slower than ffmpeg, so a longer queue only fills and
#: stays full: at 128 frames (256 MB) a long clip's decoder grew to 357-385 MB, the command's peak
#: (issue #26); at 32 the whole command peaks at 231 MB for 300 frames and 239 MB for 3,000
#: (benchmarks/bench_memory.py), and 300 frames of 1080p track as fast (3.3-5.1 s either way,
#: alternate runs on a loaded machine).
_AHEAD_FRAMES = (4, 32)
_AHEAD_BYTES = 64 << 20
#: How long the first frame waits for that line (it comes with the header, before any frame's bytes),
#: and a frame for its own range line (showinfo prints it before the frame goes on to the pipe).
_RANGE_WAIT = 10.0
#: How a change of range is named.
_RANGES = {"pc": " at full range", "tv": " at video range"}
#: How long ffmpeg may take to exit once its log has ended (or it was killed).
_EXIT_WAIT = 5.0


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


def _threads() -> int:
    """Decoding threads: the cores the tracker, busy beside it, leaves (one on two cores: a second
    thread there only adds the cost of sharing frames between threads)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    return max(1, cores - 1)


class _Stalled(Exception):
    """No frame came within the stall bound."""


class _Halted(Exception):
    """:meth:`GreyDecoder.interrupt` was called: the reader is gone."""


@dataclass(frozen=True)
class Change:
    """The picture changed between frame ``frame - 1`` and ``frame``, from ``before`` to ``after``."""

    frame: int
    before: str
    after: str


class GreyDecoder:
    """One pass of a video's frames as (grey HxW uint8 array, container time in ms or None).

    After the frames run out, :attr:`failure` says why ffmpeg stopped when it did not finish
    cleanly (its exit code or signal and its last line), else it is None; :attr:`stalled` is the
    bound in seconds when the reason is that no frame came for that long. ``max_pixels`` bounds a
    frame's size, checked before its bytes are read; ``frame_pixels`` (the header's frame size, when
    known) sizes the decode-ahead queue; ``stall`` is how long a frame may take to come. Every frame
    has the first one's size (later ones fitted into it); :attr:`changes` lists where the picture changed.
    """

    def __init__(self, path: str | os.PathLike[str], *, executable: str, max_pixels: int,
                 frame_pixels: int = 0, stall: float = DEFAULT_STALL_SECONDS) -> None:
        self.path = os.fspath(path)
        self.max_pixels = max_pixels
        self.stall = stall
        self.failure: str | None = None
        self.stalled: float | None = None
        self.changes: list[Change] = []
        self._said = ""  # the last frame's geometry and format, as a change names them
        ahead = max(_AHEAD_FRAMES[0], min(_AHEAD_FRAMES[1], _AHEAD_BYTES // max(frame_pixels, 1)))
        command = [executable, "-hide_banner", "-nostdin", "-nostats", "-loglevel", "info",
                   "-threads", str(_threads()), "-i", "file:" + os.fspath(Path(path).absolute()),
                   "-map", "0:v:0", "-an", "-sn", "-dn", "-noautoscale",
                   "-fps_mode", "passthrough", "-vf", _FILTERS, "-c:v", "rawvideo", "-pix_fmt", "gray",
                   "-f", "fifo", "-fifo_format", "rawvideo", "-queue_size", str(ahead), "pipe:1"]
        self._process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                         stderr=subprocess.PIPE, bufsize=0, start_new_session=True)
        self._stopped = False
        self._halted = threading.Event()
        try:
            import fcntl

            fcntl.fcntl(self._process.stdout.fileno(), fcntl.F_SETPIPE_SZ, _PIPE_BYTES)  # type: ignore[union-attr, attr-defined]
        except (ImportError, AttributeError, OSError):
            pass  # another system, or a lower limit: the default buffer works, in smaller steps
        self._poll = select.poll()
        self._poll.register(self._process.stdout.fileno(), select.POLLIN)  # type: ignore[union-attr]
        self._log = FrameLog(self._process.stderr.fileno())  # type: ignore[union-attr]

    @property
    def pid(self) -> int:
        """The ffmpeg process's id."""
        return self._process.pid

    def _wait(self, event: threading.Event, deadline: float) -> bool:
        """Wait for ``event`` until ``deadline`` in short steps; False when it is not set by then."""
        while not event.wait(min(STEP, max(deadline - time.monotonic(), 0.0))):
            if self._halted.is_set():
                raise _Halted
            if time.monotonic() >= deadline:
                return False
        return True

    def _record(self, deadline: float) -> Shown | None:
        """The next frame's record (None when the log has ended); :class:`_Stalled` after ``deadline``."""
        while True:
            if self._halted.is_set():
                raise _Halted
            try:
                return self._log.frames.get(timeout=min(STEP, max(deadline - time.monotonic(), 0.001)))
            except queue.Empty:
                if time.monotonic() >= deadline:
                    raise _Stalled from None

    def _readable(self, deadline: float) -> None:
        """Return once the pipe has bytes (or has ended); :class:`_Stalled` after ``deadline``."""
        while not self._poll.poll(int(min(STEP, max(deadline - time.monotonic(), 0.0)) * 1000) + 1):
            if self._halted.is_set():
                raise _Halted
            if time.monotonic() >= deadline:
                raise _Stalled

    def _fill(self, stream: io.RawIOBase, view: memoryview, deadline: float) -> bool:
        """Fill ``view`` from the pipe; False when the pipe ends first."""
        got = 0
        while got < len(view):
            self._readable(deadline)
            count = stream.readinto(view[got:])
            if not count:
                return False
            got += count
        return True

    def __iter__(self) -> Iterator[tuple[np.ndarray, float | None]]:
        stream = self._process.stdout
        assert stream is not None
        first: Shown | None = None
        index = 0
        try:
            while True:
                deadline = time.monotonic() + self.stall
                shown = self._record(deadline)
                if shown is None:
                    self._readable(deadline)
                    if stream.read(1):  # frames its log never announced: an ffmpeg whose log reads otherwise
                        self._not_understood()
                    break
                width, height = shown.geometry.width, shown.geometry.height
                if width * height > self.max_pixels:
                    self.failure = f"a frame of {width}x{height} is over {self.max_pixels // 1_000_000} megapixels"
                    return
                image = np.empty((height, width), np.uint8)
                if not self._fill(stream, memoryview(image).cast("B"), deadline):
                    break  # ffmpeg stopped mid-frame: its exit says why
                # ffmpeg says its output's range as it writes the header, before the first frame's
                # bytes: the line is at most a moment behind them, unless its log reads otherwise.
                if first is None and (not self._wait(self._log.range_said, time.monotonic() + _RANGE_WAIT)
                                      or self._log.full_range is None):
                    self._not_understood()
                    break
                if not shown.settled.is_set():
                    self._wait(shown.settled, time.monotonic() + _RANGE_WAIT)
                first = first or shown
                to_grey(image, self._full_range(shown, first))
                yield self._fitted(image, index, shown, first), shown.ms
                index += 1
        except _Stalled:
            self.stalled = self.stall
            self.failure = f"no frame came for {self.stall:g} s"
            self._stop()
        except _Halted:
            return
        self._finish()

    def _full_range(self, shown: Shown, first: Shown) -> bool:
        """A frame is at the output's range unless its own range line says another than the first frame's."""
        assert self._log.full_range is not None
        if shown.colour == first.colour or shown.colour not in ("pc", "tv"):
            return self._log.full_range
        return shown.colour == "pc"

    def _fitted(self, image: np.ndarray, index: int, shown: Shown, first: Shown) -> np.ndarray:
        """``image`` in the first frame's geometry; a change from the frame before is noted."""
        said = f"{shown.geometry}, {shown.format}{_RANGES.get(shown.colour or '', '')}"
        if index > 0 and said != self._said:
            self.changes.append(Change(index, self._said, said))
        self._said = said
        if shown.geometry == first.geometry:
            return image
        return fit(image, shown.geometry, first.geometry)

    def interrupt(self) -> None:
        """End the iteration (in whichever thread it runs) and stop ffmpeg; for a reader that is gone."""
        self._halted.set()
        self._stop()

    def _stop(self) -> None:
        """Kill ffmpeg if it still runs, as this toonvec's choice (no failure of its own)."""
        if self._process.poll() is None:
            self._stopped = True
            self._process.kill()

    def _not_understood(self) -> None:
        """Fail the run as one whose log this toonvec cannot read, and stop ffmpeg."""
        self.failure = "ffmpeg's frame log was not understood (an ffmpeg this toonvec does not know)"
        self._stop()

    def _finish(self) -> None:
        """Wait (a bounded while) for ffmpeg's exit and record why it failed, if it did."""
        code = self._exit()
        if code is None:
            self._stop()
            code = self._exit()
            self.failure = self.failure or f"ffmpeg did not exit within {_EXIT_WAIT:g} s of its last frame"
        self._log.join(_EXIT_WAIT)
        if code == 0 or self._stopped or self.failure is not None:
            return
        if code < 0:
            try:
                how = f"stopped by {signal.Signals(-code).name}"
            except ValueError:
                how = f"stopped by signal {-code}"
        else:
            how = f"exit code {code}"
        said = f": {self._log.last_lines[-1]}" if self._log.last_lines else ""
        self.failure = f"the ffmpeg decoder failed ({how}){said}"

    def _exit(self) -> int | None:
        """ffmpeg's exit status, waited for a bounded while (None if it has not exited by then)."""
        try:
            return self._process.wait(_EXIT_WAIT)
        except subprocess.TimeoutExpired:
            return None

    def close(self) -> None:
        """Stop ffmpeg if it still runs and release its pipes; safe to call twice."""
        self._stop()
        self._exit()  # killed: at once, unless the kernel holds it in a read
        self._log.join(_EXIT_WAIT)  # ffmpeg's end closed its stderr: the reader is done
        for stream in (self._process.stdout, self._process.stderr):
            if stream is not None and not (stream is self._process.stderr and self._log.is_alive()):
                stream.close()
