"""Read frames (index, time, image) from a clip, with errors that name the file and frame.

A clip is anything OpenCV's ``VideoCapture`` reads (mp4, mov, avi, mkv, webm, a printf-style
image sequence such as ``frames/%04d.png``) or a single still image, which is a one-frame clip.

Choices worth knowing:

* Frame times come from the container (``CAP_PROP_POS_MSEC`` after each read), so clips with a
  variable frame rate keep their timing. Where the container gives no usable time (image
  sequences, some raw streams) the time is ``index / fps``. Image sequences have no frame rate
  of their own: they play at :data:`SEQUENCE_FPS` unless ``open_clip(..., fps=...)`` says otherwise.
* ``ClipInfo.frame_count`` is what the container says before decoding; it may be an estimate
  (0 when unknown). A still image reports ``fps = 0.0``: it has no frame rate.
* A clip that stops decoding well before the frame count its container announced is broken
  (truncated or corrupt). That is a :class:`ClipError` naming the file and the frame. With
  ``partial=True`` the frames decoded before the break are kept, and the error is recorded on
  :attr:`Clip.error` and reported with :func:`warnings.warn`, never silently.
* FFmpeg's own log lines are silenced (``OPENCV_FFMPEG_LOGLEVEL``, unless the user set it), so
  the command line can report a bad clip in one line.
* ``open_clip(..., grey=True)`` gives grey HxW frames, for a tracker that needs no colour. A
  video is then decoded by an ffmpeg process (:mod:`toonvec.decoder`), on another core and
  without colour conversion; OpenCV still reads its header (size, rate, frame count), so what
  it refuses is refused the same way. Image sequences and stills are read by OpenCV, then greyed.
* No read waits without end: OpenCV's calls run on a helper thread of the clip's and ffmpeg's pipe
  is read in steps (:mod:`toonvec.waits`), so a signal lands at once and a clip whose frames stop
  coming (a playlist naming a pipe nobody writes to) fails after the stall bound
  (``TOONVEC_STALL_SECONDS``, 30 s) naming the last frame read. A FIFO or device is refused without
  opening it for long (and an image sequence's file that is one, when its turn comes).
* A picture that changes size or shape part-way is fitted into the first frame's geometry by the
  ffmpeg decoder (:mod:`toonvec.letterbox`); :attr:`Clip.warnings` says at which frame.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Iterator
from contextlib import ExitStack, closing
from pathlib import Path
from types import TracebackType

import cv2
import numpy as np

from toonvec.clip_checks import check_path, check_sequence, no_stream
from toonvec.contracts import ClipInfo, Frame
from toonvec.decoder import GreyDecoder, ffmpeg_executable
from toonvec.errors import ClipError
from toonvec.native import (
    MAX_PIXELS,
    is_native,
    native_path,
    quiet_opencv,
    quiet_stderr,
)
from toonvec.waits import Helper, Stalled, stall_seconds

#: How many frames short of the announced count a clip may end before it counts as broken.
#: Containers without an exact frame index (mkv, webm, avi without index) estimate the count
#: from duration * fps, which can be off by a frame or two.
_COUNT_SLACK_FRAMES = 2
_COUNT_SLACK_FRACTION = 0.01

#: Frame rate given to image sequences, which carry none.
SEQUENCE_FPS = 30.0

#: Still-image formats that may hold an animation; those go through VideoCapture.
_ANIMATED_SUFFIXES = frozenset({".gif", ".webp", ".apng"})




def is_sequence_pattern(text: str) -> bool:
    """``frames/%04d.png`` style patterns name image sequences, not one file."""
    if "%" not in text:
        return False
    try:
        text % 0
    except (TypeError, ValueError):
        return False
    return True


def _as_grey(image: np.ndarray) -> np.ndarray:
    """A grey HxW uint8 frame from whatever OpenCV decoded (weights as ``COLOR_BGR2GRAY``)."""
    image = _as_bgr(image)
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


def _as_bgr(image: np.ndarray) -> np.ndarray:
    """Frames are always BGR uint8 with 3 channels, whatever the source stored."""
    if image.dtype != np.uint8:
        # 16-bit or float sources: scale to 8 bits rather than wrap around.
        info_max = float(np.iinfo(image.dtype).max) if np.issubdtype(image.dtype, np.integer) else 1.0
        image = np.clip(image.astype(np.float32) * (255.0 / info_max), 0, 255).astype(np.uint8)
    if image.ndim == 2:
        return cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    if image.shape[2] == 1:
        return cv2.cvtColor(image[:, :, 0], cv2.COLOR_GRAY2BGR)
    if image.shape[2] == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2BGR)
    return image


class Clip:
    """An open clip: ``.info`` plus a single pass of streaming :class:`Frame` objects.

    Use as a context manager (or call :meth:`close`) so the decoder is released. Iterating
    decodes one frame at a time; a second iteration is refused rather than silently empty.
    """

    def __init__(self, path: str, info: ClipInfo, *, partial: bool, capture: cv2.VideoCapture | None,
                 first: np.ndarray | None, first_time: float | None, sequence: bool = False,
                 resources: ExitStack | None = None, grey: bool = False, decoder: GreyDecoder | None = None,
                 helper: Helper | None = None, stall: float = 0.0, start: int = 0) -> None:
        self.path = path
        self.info = info
        self.partial = partial
        #: The break that ended a partial read early (None when the clip decoded to its end).
        self.error: ClipError | None = None
        self._capture = capture
        self._first: np.ndarray | None = first
        self._first_time = first_time
        self._started = False
        self._sequence = sequence
        self._resources = resources  # e.g. the safe link OpenCV reads a non-UTF-8 path through
        self._convert = _as_grey if grey else _as_bgr
        self._decoder = decoder  # an ffmpeg process giving grey frames, in place of ``capture``
        self._helper = helper  # the thread that makes ``capture``'s calls, each within ``stall`` s
        self._stall = stall
        self._start = start  # an image sequence's first file number
        self._halted = False
        self._changes = decoder.changes if decoder is not None else []

    def __enter__(self) -> Clip:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    @property
    def warnings(self) -> tuple[str, ...]:
        """What a run says of the clip: where its picture changed, and the break a partial read kept."""
        said = []
        if self._changes:
            change, size = self._changes[0], f"{self.info.width}x{self.info.height}"
            more = f" (it changes {len(self._changes)} times, the last at frame {self._changes[-1].frame})" \
                if len(self._changes) > 1 else ""
            said.append(str(ClipError(
                f"the picture changes from {change.before} to {change.after}{more}; frames of another size are "
                f"scaled into the first frame's {size}, letterboxed where their shape differs",
                path=self.path, frame=change.frame)))
        if self.error is not None:
            said.append(str(self.error))
        return tuple(said)

    def interrupt(self) -> None:
        """End the iteration from another thread (its reader is gone): the decoder stops at once."""
        self._halted = True
        if self._decoder is not None:
            self._decoder.interrupt()

    def close(self) -> None:
        """Release the decoder; safe to call twice."""
        if self._helper is not None:
            # after the call in progress, if one is stuck: OpenCV's capture is never released under a read
            self._helper.close(self._capture.release if self._capture is not None else None)
            self._helper = None
        elif self._capture is not None:
            self._capture.release()
        self._capture = None
        if self._decoder is not None:
            self._decoder.close()
            self._decoder = None
        if self._resources is not None:
            self._resources.close()
            self._resources = None
        self._first = None

    def __iter__(self) -> Iterator[Frame]:
        if self._started:
            raise ClipError("a clip can be iterated only once; open it again", path=self.path)
        self._started = True
        return self._frames()

    def _time_of(self, index: int, container_ms: float | None, previous: float | None) -> float:
        """Container time when it is usable (finite, non-decreasing), else index / fps."""
        if container_ms is not None and math.isfinite(container_ms) and container_ms >= 0:
            seconds = container_ms / 1000.0
            if previous is None or seconds > previous or (index == 0 and seconds == 0):
                return seconds
        if self.info.fps > 0:
            fallback = index / self.info.fps
            if previous is None or fallback > previous:
                return fallback
        return 0.0 if previous is None else previous + 1e-6

    def _frames(self) -> Iterator[Frame]:
        if self._decoder is not None:
            yield from self._decoded(self._decoder)
            return
        first = self._first
        self._first = None
        if first is None:
            raise ClipError("the clip is closed", path=self.path)
        time = self._time_of(0, self._first_time, None)
        yield Frame(0, time, first)
        del first
        capture = self._capture
        if capture is None:
            return
        index = 1
        # A sequence reader warns on stderr when it runs past the last file: stop at the count.
        last = self.info.frame_count - 1 if self._sequence and self.info.frame_count > 0 else None
        while (last is None or index <= last) and not self._halted:
            if self._sequence:
                no_stream(self.path, self._start + index, index)
            try:
                ok, image = self._call(capture.read)
            except cv2.error as exc:  # OpenCV raises on some corrupt streams
                self._broken(index, f"decoding failed ({exc})")
                return
            except Stalled as exc:
                self._broken(index, _stalled(exc.seconds, index), frame=index - 1)
                return
            if not ok or image is None:
                break
            container_ms = None if self._sequence else capture.get(cv2.CAP_PROP_POS_MSEC)
            time = self._time_of(index, container_ms, time)
            yield Frame(index, time, self._convert(image))
            index += 1
        self._check_count(index)

    def _call(self, function):  # type: ignore[no-untyped-def]
        """``function()`` through the helper thread within the stall bound (directly without one)."""
        return function() if self._helper is None else self._helper.call(function, self._stall)

    def _decoded(self, decoder: GreyDecoder) -> Iterator[Frame]:
        """The frames of the ffmpeg process; its failure is a break like OpenCV's."""
        index, time = 0, None
        for image, container_ms in decoder:
            time = self._time_of(index, container_ms, time)
            yield Frame(index, time, image)
            index += 1
        if self._halted:
            return
        if decoder.stalled is not None:
            if index == 0:
                raise ClipError(_stalled(decoder.stalled, 0), path=self.path, frame=0)
            self._broken(index, _stalled(decoder.stalled, index), frame=index - 1)
            return
        if index == 0:
            why = f": {decoder.failure}" if decoder.failure else ""
            raise ClipError(f"no frame could be decoded (empty, truncated or corrupt clip){why}", path=self.path,
                            frame=0)
        if decoder.failure is not None:
            self._broken(index, f"decoding failed after {index} frames ({decoder.failure})")
            return
        self._check_count(index)

    def _check_count(self, decoded: int) -> None:
        """A clip that ends well before the frame count its container announced is broken."""
        expected = self.info.frame_count
        slack = max(_COUNT_SLACK_FRAMES, int(expected * _COUNT_SLACK_FRACTION))
        if expected > 0 and decoded < expected - slack:
            self._broken(decoded, f"decoding stopped after {decoded} of {expected} frames (truncated or corrupt clip)")

    def _broken(self, index: int, message: str, frame: int | None = None) -> None:
        """Raise for a mid-clip break, or record and warn when partial results were asked for."""
        error = ClipError(message, path=self.path, frame=index if frame is None else frame)
        if not self.partial:
            raise error
        self.error = error
        warnings.warn(f"{error}; keeping the {index} frames decoded before the break", stacklevel=3)


def _stalled(seconds: float, decoded: int) -> str:
    """A stall's message: the frame it names is the last one read (or the first, never read)."""
    if decoded == 0:
        return f"decoding stalled: no frame came in {seconds:g} s (a stream that stopped, such as a pipe nobody writes to)"
    return f"decoding stalled after this frame, the last one read: no frame came for {seconds:g} s"


def _open_still(path: Path, grey: bool) -> Clip | None:
    """A single image is a one-frame clip; None when OpenCV has no image reader for it."""
    with native_path(path) as spelled:
        if path.suffix.lower() in _ANIMATED_SUFFIXES or not cv2.haveImageReader(spelled):
            return None
    try:
        data = np.fromfile(path, dtype=np.uint8)
    except OSError as exc:
        raise ClipError(f"cannot be read ({exc.strerror or exc})", path=path) from None
    with quiet_stderr():  # libpng and libjpeg print their own complaint; ours is the one line
        try:
            image = cv2.imdecode(data, cv2.IMREAD_COLOR)
        except cv2.error:  # OpenCV raises, rather than returns None, for a picture over the pixel bound
            image = None
    if image is None:
        raise ClipError(f"looks like an image but cannot be decoded (corrupt, truncated, or over "
                        f"{MAX_PIXELS // 1_000_000} megapixels)", path=path)
    image = _as_bgr(image)
    height, width = image.shape[:2]
    info = ClipInfo(path=str(path), width=width, height=height, fps=0.0, frame_count=1)
    return Clip(str(path), info, partial=False, capture=None, first=_as_grey(image) if grey else image,
                first_time=0.0)


def open_clip(path: str | os.PathLike[str], *, partial: bool = False, fps: float | None = None,
              grey: bool = False) -> Clip:
    """Open a video, an image sequence pattern or a still image for streaming frames.

    ``fps`` sets the frame rate of an image sequence (default :data:`SEQUENCE_FPS`); it is
    ignored for videos, whose container knows its own. ``grey`` gives HxW grey frames instead
    of BGR ones (a video's from an ffmpeg process, see the module's docstring).

    Raises :class:`ClipError` (naming the file) for a missing path, a directory, an unreadable
    or empty file, a file that is not a video, or one whose first frame cannot be decoded.
    """
    quiet_opencv()  # before the first decode: its own warnings off stderr, a pixel bound on images
    text = os.fspath(path)
    sequence = is_sequence_pattern(text)
    if sequence and not is_native(Path(text).name):
        raise ClipError("an image-sequence pattern whose file names are not UTF-8 cannot be read; rename the "
                        "files (or give the folder another name)", path=text)
    if sequence:
        first_path = Path(text % 0)
        if not first_path.exists():
            first_path = Path(text % 1)
        check_path(first_path)
        check_sequence(text, int(first_path.name != Path(text % 0).name))
    else:
        check_path(Path(text))
        still = _open_still(Path(text), grey)
        if still is not None:
            return still
    stall = stall_seconds()
    resources = ExitStack()
    helper = Helper()  # OpenCV's calls, each waited for within the stall bound (a signal lands meanwhile)
    capture: cv2.VideoCapture | None = None

    def refused(message: str, frame: int | None = None) -> ClipError:
        helper.close(capture.release if capture is not None else None)
        resources.close()
        return ClipError(message, path=text, frame=frame)

    executable = ffmpeg_executable() if grey and not sequence else None
    spelled = resources.enter_context(native_path(text, folder_only=sequence))
    try:
        capture = helper.call(lambda: cv2.VideoCapture(spelled, cv2.CAP_IMAGES if sequence else cv2.CAP_ANY), stall)
        opened = helper.call(capture.isOpened, stall)
    except cv2.error as exc:
        raise refused(f"OpenCV cannot open it ({exc})") from exc
    except Stalled:
        raise refused(f"opening it stalled: OpenCV gave no answer for {stall:g} s (a stream that stopped, such as a "
                      "playlist naming a pipe nobody writes to)") from None
    if not opened:
        raise refused("is not a video or image OpenCV can read (unknown format, or truncated/corrupt)")
    image = None
    if executable is not None:  # the header suffices: ffmpeg decodes every frame (and bounds each one's size)
        width, height = (max(int(capture.get(p)), 0) for p in (cv2.CAP_PROP_FRAME_WIDTH, cv2.CAP_PROP_FRAME_HEIGHT))
    else:
        try:
            ok, image = helper.call(capture.read, stall)
        except cv2.error:
            ok, image = False, None
        except Stalled:
            raise refused(_stalled(stall, 0), frame=0) from None
        if not ok or image is None:
            raise refused("no frame could be decoded (empty, truncated or corrupt clip)", frame=0)
        image = _as_bgr(image)
        height, width = image.shape[:2]
    if width * height > MAX_PIXELS:
        raise refused(f"frames are {width}x{height}; toonvec reads at most {MAX_PIXELS // 1_000_000} megapixels")
    rate = capture.get(cv2.CAP_PROP_FPS)
    rate = float(rate) if math.isfinite(rate) and 0 < rate < 10_000 else 0.0
    count = capture.get(cv2.CAP_PROP_FRAME_COUNT)
    count = int(count) if math.isfinite(count) and 0 < count < 2**40 else 0
    if sequence:
        if fps is not None and not (math.isfinite(fps) and fps > 0):
            raise refused(f"the frame rate must be a positive number, not {fps}")
        rate = float(fps) if fps is not None else SEQUENCE_FPS
    info = ClipInfo(path=text, width=width, height=height, fps=rate, frame_count=count)
    if executable is not None:  # OpenCV said what the clip is; ffmpeg decodes it
        helper.close(capture.release)
        try:
            decoder = resources.enter_context(closing(GreyDecoder(text, executable=executable, max_pixels=MAX_PIXELS,
                                                                  frame_pixels=width * height, stall=stall)))
        except OSError as exc:
            resources.close()
            raise ClipError(f"the ffmpeg decoder cannot be run ({exc.strerror or exc})", path=text) from None
        return Clip(text, info, partial=partial, capture=None, first=None, first_time=None, resources=resources,
                    grey=True, decoder=decoder)
    return Clip(text, info, partial=partial, capture=capture, first=_as_grey(image) if grey else image,
                first_time=None if sequence else capture.get(cv2.CAP_PROP_POS_MSEC), sequence=sequence,
                resources=resources, grey=grey, helper=helper, stall=stall,
                start=int(first_path.name != Path(text % 0).name) if sequence else 0)
