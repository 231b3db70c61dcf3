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
    """Follows one face through consecutive frames of one clip."""

    def observe(self, image: np.ndarray) -> FaceFix | None:
        """The followed face in this BGR uint8 frame, or None when it is not visible."""
        ...

    def reset(self) -> None:
        """Forget the face followed so far, before a new clip."""
        ...
