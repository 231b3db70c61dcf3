"""The seam between toonvec and a landmark backend (dlib today; another can be added later).

A backend follows one face through a stream of frames and reports, per frame, a
:class:`FaceFix` in the face model's terms, or None when the face is not there. Its own
landmark layout stays inside it: what leaves it is named points, eye contours and the
points that move with the skull, so everything after it (pupils, smoothing, the track
file) is shared and a new backend only has to fill a :class:`FaceFix`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from toonvec.contracts import Point

Box = tuple[float, float, float, float]  # x0, y0, x1, y1 in pixels


@dataclass(frozen=True, slots=True)
class FaceFix:
    """One frame's face as a backend sees it, in float pixels (x right, y down).

    * ``points``: the face model's image points by name, every one of
      :data:`toonvec.tracker.names.BACKEND_NAMES` (the pupils are found later, in the eyes).
    * ``left_eye``, ``right_eye`` (the subject's): each eye's contour, an (n, 2) polygon
      with n even, starting at one corner, along the upper lid to the other corner at
      n / 2, and back along the lower lid. The pupil finder searches inside it; the
      distance between the contours' centres is the face's unit of length.
    * ``rigid``: (k, 2) points that move with the skull and not with expressions (brows,
      eyes, nose), so the smoother can tell head motion from expression.
    * ``yaw``, ``pitch``, ``roll``: head angles in degrees (see ``Observation``); the
      backend knows its own geometry best.
    * ``confidence`` (0..1) and ``box``, the face's box.
    * ``landmarks``: the backend's own (m, 2) points, opaque to everything else; the
      track file keeps them as a raw record.
    * ``detected``: a detector (not the tracker's prediction) framed this frame.
    """

    points: Mapping[str, Point]
    left_eye: np.ndarray
    right_eye: np.ndarray
    rigid: np.ndarray
    yaw: float
    pitch: float
    roll: float
    confidence: float
    box: Box
    landmarks: np.ndarray
    detected: bool = False


class Tracker(Protocol):
    """Follows one face through consecutive frames of one clip.

    A backend may skip its costly search on some frames while no face is in view; it then
    says how many such frames it may have skipped (``history``), and when it finds a face the
    caller hands it those frames, newest first, to follow the face backwards (``track_back``).
    A backend that searches every frame has ``history == 0``.

    A backend that reads grey levels only may say so with a class attribute ``grey = True``
    (optional, not part of the protocol's checked members): ``track_clip`` then hands it HxW grey
    frames, which a video decodes to in another process, without colour conversion. Without it,
    frames are BGR.
    """

    @property
    def history(self) -> int:
        """How many face-less frames before a newly found face ``track_back`` may be given."""
        ...

    def observe(self, image: np.ndarray) -> FaceFix | None:
        """The followed face in this BGR uint8 frame, or None when it is not visible."""
        ...

    def track_back(self, images: list[np.ndarray]) -> list[FaceFix]:
        """Fixes for the leading ``images`` (newest first, before the last observed frame) that
        still show the face just found; stops at the first that does not."""
        ...

    def reset(self) -> None:
        """Forget the face followed so far, before a new clip."""
        ...
