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

#: How many frames short of the announced count a clip may end before it counts as broken.
#: Containers without an exact frame index (mkv, webm, avi without index) estimate the count
#: from duration * fps, which can be off by a frame or two.
_COUNT_SLACK_FRAMES = 2
_COUNT_SLACK_FRACTION = 0.01

#: Frame rate given to image sequences, which carry none.
SEQUENCE_FPS = 30.0

#: Still-image formats that may hold an animation; those go through VideoCapture.
_ANIMATED_SUFFIXES = frozenset({".gif", ".webp", ".apng"})




def _check_path(path: Path) -> None:
    """Refuse what is plainly not a clip before OpenCV prints its own puzzled messages."""
    if not path.exists():
        raise ClipError("no such file", path=path)
    if path.is_dir():
        raise ClipError("is a directory, not a clip (for an image sequence give a pattern such as dir/%04d.png)", path=path)
    if not path.is_file():
        raise ClipError("is not a regular file", path=path)
    try:
        with path.open("rb") as handle:
            first = handle.read(1)
    except PermissionError as exc:
        raise ClipError("permission denied", path=path) from exc
    except OSError as exc:
        raise ClipError(f"cannot be read ({exc.strerror or exc})", path=path) from exc
    if not first:
        raise ClipError("is empty (0 bytes)", path=path)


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
                 resources: ExitStack | None = None, grey: bool = False, decoder: GreyDecoder | None = None) -> None:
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

    def __enter__(self) -> Clip:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def close(self) -> None:
        """Release the decoder; safe to call twice."""
        if self._capture is not None:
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
        while last is None or index <= last:
            try:
                ok, image = capture.read()
            except cv2.error as exc:  # OpenCV raises on some corrupt streams
                self._broken(index, f"decoding failed ({exc})")
                return
            if not ok or image is None:
                break
            container_ms = None if self._sequence else capture.get(cv2.CAP_PROP_POS_MSEC)
            time = self._time_of(index, container_ms, time)
            yield Frame(index, time, self._convert(image))
            index += 1
        self._check_count(index)

    def _decoded(self, decoder: GreyDecoder) -> Iterator[Frame]:
        """The frames of the ffmpeg process; its failure is a break like OpenCV's."""
        index, time = 0, None
        for image, container_ms in decoder:
            time = self._time_of(index, container_ms, time)
            yield Frame(index, time, image)
            index += 1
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

    def _broken(self, index: int, message: str) -> None:
        """Raise for a mid-clip break, or record and warn when partial results were asked for."""
        error = ClipError(message, path=self.path, frame=index)
        if not self.partial:
            raise error
        self.error = error
        warnings.warn(f"{error}; keeping the {index} frames decoded before the break", stacklevel=3)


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
        _check_path(first_path)
    else:
        _check_path(Path(text))
        still = _open_still(Path(text), grey)
        if still is not None:
            return still
    resources = ExitStack()
    executable = ffmpeg_executable() if grey and not sequence else None
    spelled = resources.enter_context(native_path(text, folder_only=sequence))
    try:
        capture = cv2.VideoCapture(spelled, cv2.CAP_IMAGES if sequence else cv2.CAP_ANY)
    except cv2.error as exc:
        resources.close()
        raise ClipError(f"OpenCV cannot open it ({exc})", path=text) from exc
    if not capture.isOpened():
        capture.release()
        resources.close()
        raise ClipError("is not a video or image OpenCV can read (unknown format, or truncated/corrupt)", path=text)
    image = None
    if executable is not None:  # the header suffices: ffmpeg decodes every frame (and bounds each one's size)
        width, height = (max(int(capture.get(p)), 0) for p in (cv2.CAP_PROP_FRAME_WIDTH, cv2.CAP_PROP_FRAME_HEIGHT))
    else:
        try:
            ok, image = capture.read()
        except cv2.error:
            ok, image = False, None
        if not ok or image is None:
            capture.release()
            resources.close()
            raise ClipError("no frame could be decoded (empty, truncated or corrupt clip)", path=text, frame=0)
        image = _as_bgr(image)
        height, width = image.shape[:2]
    if width * height > MAX_PIXELS:
        capture.release()
        resources.close()
        raise ClipError(f"frames are {width}x{height}; toonvec reads at most {MAX_PIXELS // 1_000_000} megapixels",
                        path=text)
    rate = capture.get(cv2.CAP_PROP_FPS)
    rate = float(rate) if math.isfinite(rate) and 0 < rate < 10_000 else 0.0
    count = capture.get(cv2.CAP_PROP_FRAME_COUNT)
    count = int(count) if math.isfinite(count) and 0 < count < 2**40 else 0
    if sequence:
        if fps is not None and not (math.isfinite(fps) and fps > 0):
            capture.release()
            resources.close()
            raise ClipError(f"the frame rate must be a positive number, not {fps}", path=text)
        rate = float(fps) if fps is not None else SEQUENCE_FPS
    info = ClipInfo(path=text, width=width, height=height, fps=rate, frame_count=count)
    if executable is not None:  # OpenCV said what the clip is; ffmpeg decodes it
        capture.release()
        try:
            decoder = resources.enter_context(closing(GreyDecoder(text, executable=executable, max_pixels=MAX_PIXELS,
                                                                  frame_pixels=width * height)))
        except OSError as exc:
            resources.close()
            raise ClipError(f"the ffmpeg decoder cannot be run ({exc.strerror or exc})", path=text) from None
        return Clip(text, info, partial=partial, capture=None, first=None, first_time=None, resources=resources,
                    grey=True, decoder=decoder)
    return Clip(text, info, partial=partial, capture=capture, first=_as_grey(image) if grey else image,
                first_time=None if sequence else capture.get(cv2.CAP_PROP_POS_MSEC), sequence=sequence,
                resources=resources, grey=grey)
