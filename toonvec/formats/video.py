"""An MP4 preview: the OpenCV reference raster of every frame, optionally beside the input.

Meant for looking at a result quickly, not for distribution: OpenCV's
``mp4v`` (MPEG-4 Part 2) is the codec every OpenCV build can write. Frames
stream through the writer one at a time into a temporary file that is
renamed into place only when complete.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from ..atomic import atomic_path
from ..contracts import Animation, ExportReport, ProgressCallback
from ..errors import ExportError
from ..native import native_path, quiet_opencv
from .raster import render_bgr

FOURCC = "mp4v"
BACKGROUND = "#ffffff"


def _even(n: int) -> int:
    """MPEG-4 encoders want even frame sizes."""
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
    count = 0
    quiet_opencv()  # a failed write only warns; _check_written says it in one line
    with atomic_path(path, suffix=".mp4") as tmp, native_path(tmp, folder_only=True) as spelled:
        writer = None
        size = (0, 0)
        try:
            for index, drawing in enumerate(animation.frames()):
                frame = render_bgr(drawing, background=BACKGROUND)
                if sources is not None:
                    source = next(sources, None)
                    if source is None:
                        raise ExportError("the input ran out of frames before the animation", path=path, frame=index)
                    frame = _beside(frame, source)
                if writer is None:
                    size = (_even(frame.shape[1]), _even(frame.shape[0]))
                    writer = cv2.VideoWriter(spelled, cv2.VideoWriter_fourcc(*FOURCC), float(animation.fps), size)
                    if not writer.isOpened():
                        raise ExportError(f"OpenCV cannot write {FOURCC} video here", path=path)
                writer.write(_pad(frame, *size))
                count += 1
                if progress is not None:
                    progress(1)
        finally:
            if writer is not None:
                writer.release()
        if count == 0:
            raise ExportError("the animation has no frames", path=path)
        _check_written(spelled, count, path)
        written = tmp.stat().st_size
    return ExportReport(format="mp4", path=str(path), frames=count, duration=count / animation.fps, bytes=written)


def _check_written(spelled: str, count: int, path: str | Path) -> None:
    """OpenCV's writer reports no failure (a full disk only prints a warning), so read the file back:
    it must open and hold every frame, or nothing is put in place."""
    capture = cv2.VideoCapture(spelled)
    try:
        found = int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) if capture.isOpened() else 0
    finally:
        capture.release()
    if found != count:
        raise ExportError(f"the video could not be written whole ({found} of {count} frames readable back; "
                          "is the disk full?)", path=path)
