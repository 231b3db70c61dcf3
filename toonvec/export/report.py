"""What every exporter hands back: the numbers a user (and the CLI) reports."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .keyframes import KeyframePlan

#: Called with the number of frames just processed (e.g. ``Progress.update``).
ProgressCallback = Callable[[int], None]


@dataclass(frozen=True, slots=True)
class ExportReport:
    """The outcome of one export.

    ``bytes`` is the size on disk (the sum over files for frame sequences);
    ``gzipped_bytes`` the gzip size, for formats that are served or stored
    compressed (Lottie, SVG, TGS). ``keyframes_kept`` / ``keyframes_total``
    count path keyframes written against one per path per frame, and
    ``max_error`` is the largest distance in pixels, over every frame, between
    any vertex or tangent control point the player will show and the exact
    drawing: a bound on how far the drawn curve moved. Raster formats leave
    the vector fields ``None``. ``tolerance`` is the one finally used (TGS
    may raise it to fit the size limit).
    """

    format: str
    path: str
    frames: int
    duration: float
    bytes: int
    gzipped_bytes: int | None = None
    keyframes_kept: int | None = None
    keyframes_total: int | None = None
    max_error: float | None = None
    tolerance: float | None = None

    @classmethod
    def of_plan(cls, format: str, path: str | Path, plan: KeyframePlan, size: int, gzipped: int) -> ExportReport:
        """The report of a vector export of ``size`` bytes written from ``plan``."""
        tracks = plan.tracks
        return cls(
            format=format,
            path=str(path),
            frames=tracks.frame_count,
            duration=tracks.frame_count / tracks.fps,
            bytes=size,
            gzipped_bytes=gzipped,
            keyframes_kept=plan.kept,
            keyframes_total=plan.total,
            max_error=plan.max_error,
            tolerance=plan.tolerance,
        )
