"""Head motion is not expression: measure every displacement in a head-fixed frame.

Each frame, a similarity transform (rotation, uniform scale, translation) is
fitted by least squares (Umeyama's closed form) from the frame's stable points
(eye corners, nose bottom) onto the neutral frame's. Mapping the whole frame
through it removes moving, rolling and scaling of the head, so a head that
walks towards the camera does not read as a mouth that opens.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..contracts import Point
from ..geometry import Similarity, fit_similarity

#: Points that move with the skull and not with expressions.
STABLE_POINTS = ("3.7", "3.8", "3.11", "3.12", "9.15", "9.4", "9.5")


def stable_array(points: Mapping[str, Point]) -> np.ndarray:
    return np.array([points[name] for name in STABLE_POINTS], dtype=float)


def to_head_frame(points: Mapping[str, Point], neutral_stable: np.ndarray) -> tuple[dict[str, Point], Similarity]:
    """The frame's points mapped onto the neutral head, and the transform that did it."""
    fit = fit_similarity(stable_array(points), neutral_stable)
    return {name: fit.apply(p) for name, p in points.items()}, fit
