"""Head motion is not expression: measure every displacement in a head-fixed frame.

Each frame, a similarity transform (rotation, uniform scale, translation) is
fitted by least squares (Umeyama's closed form) from the frame's stable points
(eye corners, nose bottom) onto the neutral frame's. Mapping the whole frame
through it removes moving, rolling and scaling of the head, so a head that
walks towards the camera does not read as a mouth that opens.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ..contracts import Point
from ..geometry import Similarity, fit_similarity
from ..tracker.packed import NamedPoints

#: Points that move with the skull and not with expressions.
STABLE_POINTS = ("3.7", "3.8", "3.11", "3.12", "9.15", "9.4", "9.5")


def stable_array(points: Mapping[str, Point]) -> np.ndarray:
    return np.array([points[name] for name in STABLE_POINTS], dtype=float)


def to_head_frame(points: Mapping[str, Point], neutral_stable: np.ndarray) -> tuple[dict[str, Point], Similarity]:
    """The frame's points mapped onto the neutral head, and the transform that did it."""
    fit = fit_similarity(stable_array(points), neutral_stable)
    return mapped(points, fit), fit


def mapped(points: Mapping[str, Point], fit: Similarity) -> dict[str, Point]:
    """Every point through ``fit``, all at once: the operations of :meth:`Similarity.apply` in its
    order, on arrays, so each point is the same double it maps one point to (a frame's points
    are packed, :mod:`toonvec.tracker.packed`, and read as one array)."""
    names = list(points.keys())
    if not names:
        return {}
    if isinstance(points, NamedPoints):
        table = points.table()
    else:
        table = np.array([points[name] for name in names], dtype=np.float64)
    r = math.radians(fit.angle)
    c, s = math.cos(r) * fit.scale, math.sin(r) * fit.scale
    x, y = table[:, 0], table[:, 1]
    xs, ys = c * x - s * y + fit.tx, s * x + c * y + fit.ty
    return dict(zip(names, zip(xs.tolist(), ys.tolist())))
