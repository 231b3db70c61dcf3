"""Scale-free measures of a face: openings as a share of the feature's own width.

A ratio of two lengths on the same feature does not change when the head moves
nearer or turns a little, so one threshold holds for every clip and every
person. The eye's is the eye aspect ratio of Soukupová and Čech (2016), with
the lid middles as its one vertical pair.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from ..contracts import Point

#: (upper lid, lower lid, outer corner, inner corner, pupil) of the subject's right and left eye.
EYES = (("3.2", "3.4", "3.8", "3.12", "3.6"), ("3.1", "3.3", "3.7", "3.11", "3.5"))


def dist(a: Point, b: Point) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def eye_ratio(points: Mapping[str, Point], eye: int) -> float:
    """Lid gap over corner-to-corner width of one eye (0 right, 1 left): falls to near 0 in a blink."""
    upper, lower, outer, inner, _ = EYES[eye]
    return dist(points[upper], points[lower]) / max(dist(points[outer], points[inner]), 1e-9)


def eyes_ratio(points: Mapping[str, Point]) -> float:
    """Both eyes' ratios averaged: a blink closes both, a wink or a landmark slip only one."""
    return (eye_ratio(points, 0) + eye_ratio(points, 1)) / 2.0


def mouth_ratio(points: Mapping[str, Point]) -> float:
    """Inner-lip gap over corner-to-corner mouth width: 0 closed, about 0.4 wide open."""
    return dist(points["2.2"], points["2.3"]) / max(dist(points["8.3"], points["8.4"]), 1e-9)
