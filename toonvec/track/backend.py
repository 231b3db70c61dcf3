"""The seam between toonvec and a landmark backend (dlib today; another can be added later).

A backend follows one face through a stream of frames and reports, per frame, the 68 points
of the iBUG 300-W layout (the layout dlib uses; other landmark sets can be mapped onto it), or
None when the face is not there. Everything after that (named points, pupils, head pose,
smoothing) is shared, so a new backend only has to produce a :class:`FaceFix`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

Box = tuple[float, float, float, float]  # x0, y0, x1, y1 in pixels


@dataclass(frozen=True, slots=True)
class FaceFix:
    """One frame's raw result from a backend: 68 landmarks (float pixels) and how sure it is."""

    landmarks: np.ndarray  # (68, 2), x right, y down
    box: Box
    confidence: float  # 0..1
    detected: bool  # True when a detector box (not a tracked one) framed this frame


class Tracker(Protocol):
    """Follows one face through consecutive frames of one clip.

    A backend may skip its costly search on some frames while no face is in view; it then
    says how many such frames it may have skipped (``history``), and when it finds a face the
    caller hands it those frames, newest first, to follow the face backwards (``track_back``).
    A backend that searches every frame has ``history == 0``.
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
