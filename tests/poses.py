"""Poses for drawing tests, built straight from a model's points."""

from __future__ import annotations

from toonvec.draw import Pose
from toonvec.model import FaceModel


def eyes_closed_mouth_open(model: FaceModel, *, turn: float = 0.0, gape: float = 40.0) -> Pose:
    """Both lids on the pupils' line, the jaw dropped by ``gape`` model units."""
    p = dict(model.points)
    for upper, lower, pupil in (("3.1", "3.3", "3.5"), ("3.2", "3.4", "3.6")):
        y = p[pupil][1]
        p[upper] = (p[upper][0], y)
        p[lower] = (p[lower][0], y)
    for name, share in (("2.2", -0.1), ("2.3", 0.9), ("8.2", 1.0)):
        p[name] = (p[name][0], p[name][1] + share * gape)
    for corner in ("8.3", "8.4"):
        p[corner] = (p[corner][0], p[corner][1] + 0.35 * gape)
    return Pose(p, turn=turn)
