"""Value objects the tracker hands to the rest of toonvec (frozen, so stages cannot edit them).

Conventions: image coordinates are pixels, x right, y down. Point names follow
``design/FACE_MODEL.md`` (left/right are the subject's). Angles are degrees: ``yaw > 0`` when
the nose turns towards the image's right, ``roll > 0`` clockwise on screen, ``pitch > 0`` when
the nose turns down (y down).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from toonvec.clip import ClipInfo

Point = tuple[float, float]


@dataclass(frozen=True, slots=True)
class Observation:
    """What the tracker saw in one frame; a frame without a face has ``found=False`` and no points."""

    index: int
    time: float
    found: bool
    points: Mapping[str, Point]
    landmarks: tuple[Point, ...]
    yaw: float
    pitch: float
    roll: float
    confidence: float
    #: Mean grey level (0..1) inside the face's box: low while a shot fades in from black.
    exposure: float = 0.0

    @classmethod
    def missing(cls, index: int, time: float) -> Observation:
        """A frame with no face: marked as missing, nothing invented."""
        return cls(index, time, False, {}, (), 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class Track:
    """A whole clip's observations, one per decoded frame, and the smoothing that produced them.

    ``clip.frame_count`` is the number of frames actually tracked. ``warnings`` records what a
    user must know about the run (e.g. a clip that broke mid-way and was kept partially).
    """

    clip: ClipInfo
    frames: tuple[Observation, ...]
    smoothing: Mapping[str, float]
    warnings: tuple[str, ...] = field(default=())
