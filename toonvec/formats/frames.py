"""Frame sequences: one SVG or PNG per output frame, in a folder that appears whole.

Frames are written as they are drawn, so memory does not grow with the
length of the clip, and into a temporary folder renamed into place at the end
(an interrupted export leaves no half-filled folder).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..atomic import atomic_dir, write_durably
from ..contracts import Animation, Drawing, ExportReport, ProgressCallback
from ..errors import ExportError
from .raster import png_bytes
from .svg import drawing_to_svg

#: Frame file names: numbered from 0 in output order.
NAME = "frame_{index:05d}{suffix}"


def frame_name(index: int, suffix: str) -> str:
    return NAME.format(index=index, suffix=suffix)


def _png(drawing: Drawing) -> bytes:
    return png_bytes(drawing)


def _export_frames(
    animation: Animation,
    path: str | Path,
    fmt: str,
    suffix: str,
    encode: Callable[[Drawing], bytes],
    progress: ProgressCallback | None,
) -> ExportReport:
    total = 0
    count = 0
    mark: dict[str, object] = {"format": fmt, "fps": animation.fps}  # written when the folder is complete
    with atomic_dir(path, mark=mark) as folder:
        for index, drawing in enumerate(animation.frames()):
            # The folder appears whole or not at all, so each frame is a plain (synced) write in it.
            total += write_durably(folder / frame_name(index, suffix), encode(drawing))
            count += 1
            if progress is not None:
                progress(1)
        if count == 0:
            raise ExportError("the animation has no frames", path=path)
        mark["frames"] = count
    return ExportReport(format=fmt, path=str(path), frames=count, duration=count / animation.fps, bytes=total)


@dataclass(frozen=True, slots=True)
class FrameOptions:
    """Frame sequences are exact: every frame is written as drawn, so there is nothing to tune."""


def export_svg_frames(
    animation: Animation,
    path: str | Path,
    options: FrameOptions = FrameOptions(),
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """One static SVG per frame."""
    return _export_frames(animation, path, "svg-frames", ".svg", drawing_to_svg, progress)


def export_png_frames(
    animation: Animation,
    path: str | Path,
    options: FrameOptions = FrameOptions(),
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """One transparent PNG per frame, from the OpenCV reference raster."""
    return _export_frames(animation, path, "png-frames", ".png", _png, progress)
