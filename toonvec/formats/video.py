"""An MP4 preview: the OpenCV reference raster of every frame, optionally beside the input, with the clip's sound.

H.264 (yuv420p, the moov atom first with ``+faststart``) is what every browser's
``<video>`` plays; it is encoded by the ffmpeg binary imageio-ffmpeg ships
(see :mod:`.ffmpeg` for why), fed raw frames one at a time through a pipe, so
memory does not grow with the clip. The clip's sound for the animation's
window is muxed in (see :mod:`.audio`) unless ``audio`` is off; a clip without
sound gives a silent preview. ffmpeg writes a temporary file that is put in
place only if it exited cleanly and the file holds one H.264 stream.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import cv2
import numpy as np

from ..atomic import atomic_path
from ..contracts import Animation, ExportReport, ProgressCallback
from ..errors import ExportError
from . import ffmpeg
from .audio import sound_of
from .raster import render_bgr

BACKGROUND = "#ffffff"
#: x264 quality (lower is better; 18 is visually lossless for flat cartoon colours) and speed.
CRF = "18"
PRESET = "fast"


def _even(n: int) -> int:
    """yuv420p halves the colour planes: H.264 wants even frame sizes."""
    return n + (n % 2)


def _beside(cartoon: np.ndarray, source: object) -> np.ndarray:
    """The input frame scaled to the cartoon's height, on its left."""
    image = np.asarray(source)
    if image.ndim == 2:
        image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    height = cartoon.shape[0]
    width = max(1, round(image.shape[1] * height / image.shape[0]))
    scaled = cv2.resize(image[..., :3], (width, height), interpolation=cv2.INTER_AREA)
    return np.hstack([scaled.astype(np.uint8), cartoon])


def _pad(image: np.ndarray, width: int, height: int) -> np.ndarray:
    out = np.full((height, width, 3), 255, dtype=np.uint8)
    h, w = min(height, image.shape[0]), min(width, image.shape[1])
    out[:h, :w] = image[:h, :w]
    return out


@dataclass(frozen=True, slots=True)
class PreviewOptions:
    """Options of the MP4 preview."""

    #: Show the input frame on the left of the cartoon.
    side_by_side: bool = False
    #: Mux the clip's sound for the same window (a clip without sound gives a silent preview).
    audio: bool = True


def export_mp4(
    animation: Animation,
    path: str | Path,
    options: PreviewOptions = PreviewOptions(),
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write the preview; with ``options.side_by_side`` the input frame is shown on the left."""
    sources: Iterator[object] | None = None
    if options.side_by_side:
        if animation.source_frames is None:
            raise ExportError("this animation carries no input frames to show side by side", path=path)
        sources = animation.source_frames()
    if animation.frame_count < 1:
        raise ExportError("the animation has no frames", path=path)
    sound = sound_of(animation) if options.audio else None
    frames = _frames(animation, sources, path)
    first = next(frames, None)  # its size is the video's
    if first is None:
        raise ExportError("the animation has no frames", path=path)
    height, width = first.shape[:2]
    rate = Fraction(animation.fps).limit_denominator(100_000)
    command = ["-f", "rawvideo", "-pix_fmt", "bgr24", "-video_size", f"{width}x{height}", "-framerate", str(rate),
               "-i", "pipe:0", *(sound.inputs() if sound else []), "-map", "0:v:0",
               *(["-map", "1:a:0", *sound.codec_arguments()] if sound else []),
               "-c:v", "libx264", "-preset", PRESET, "-crf", CRF, "-pix_fmt", "yuv420p"]
    count = 0

    def raw() -> Iterator[bytes]:
        nonlocal count
        for image in itertools.chain((first,), frames):
            yield image.tobytes()
            count += 1
            if progress is not None:
                progress(1)

    with atomic_path(path, suffix=".mp4") as tmp:
        ffmpeg.encode([*command, "-movflags", "+faststart", "-f", "mp4", ffmpeg.url(tmp)], path, raw())
        if count != animation.frame_count:
            raise ExportError(f"the video got {count} of {animation.frame_count} frames", path=path)
        _check_written(tmp, path, with_sound=sound is not None)
        written = tmp.stat().st_size
    return ExportReport(format="mp4", path=str(path), frames=count, duration=count / animation.fps, bytes=written)


def _frames(animation: Animation, sources: Iterator[object] | None, path: str | Path) -> Iterator[np.ndarray]:
    """Each frame's raster (beside its input frame), at an even size, as yuv420p needs."""
    size: tuple[int, int] | None = None
    for index, drawing in enumerate(animation.frames()):
        frame = render_bgr(drawing, background=BACKGROUND)
        if sources is not None:
            source = next(sources, None)
            if source is None:
                raise ExportError("the input ran out of frames before the animation", path=path, frame=index)
            frame = _beside(frame, source)
        if size is None:
            size = (_even(frame.shape[1]), _even(frame.shape[0]))
        yield _pad(frame, *size)


def _check_written(tmp: Path, path: str | Path, *, with_sound: bool) -> None:
    """ffmpeg exited cleanly; the file must also read back as one H.264 stream (and one audio stream)."""
    streams = ffmpeg.probe(tmp)
    audio = 1 if with_sound else 0
    if streams is None or streams.video != ("h264",) or len(streams.audio) != audio:
        raise ExportError("the video could not be written whole (it does not read back as H.264)", path=path)
