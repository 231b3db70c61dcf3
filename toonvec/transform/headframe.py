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
from dataclasses import dataclass

import numpy as np

Point = tuple[float, float]

#: Points that move with the skull and not with expressions.
STABLE_POINTS = ("3.7", "3.8", "3.11", "3.12", "9.15", "9.4", "9.5")


@dataclass(frozen=True, slots=True)
class Similarity:
    """p' = scale * R(angle) p + (tx, ty); ``angle`` in degrees, clockwise on screen."""

    scale: float
    angle: float
    tx: float
    ty: float

    def apply(self, p: Point) -> Point:
        r = math.radians(self.angle)
        c, s = math.cos(r) * self.scale, math.sin(r) * self.scale
        x, y = p
        return (c * x - s * y + self.tx, s * x + c * y + self.ty)


def fit_similarity(source: np.ndarray, target: np.ndarray) -> Similarity:
    """The similarity that maps ``source`` points onto ``target`` points best (least squares)."""
    src_mean, dst_mean = source.mean(axis=0), target.mean(axis=0)
    src, dst = source - src_mean, target - dst_mean
    # Complex-number form of 2-D Procrustes: z_dst ~ a * z_src with a = scale * e^{i angle}.
    zs = src[:, 0] + 1j * src[:, 1]
    zd = dst[:, 0] + 1j * dst[:, 1]
    denom = float(np.vdot(zs, zs).real)
    a = complex(np.vdot(zs, zd)) / denom if denom > 0 else 1.0 + 0j
    scale, angle = abs(a), math.degrees(math.atan2(a.imag, a.real))
    shift = complex(dst_mean[0], dst_mean[1]) - a * complex(src_mean[0], src_mean[1])
    return Similarity(scale, angle, shift.real, shift.imag)


def stable_array(points: Mapping[str, Point]) -> np.ndarray:
    return np.array([points[name] for name in STABLE_POINTS], dtype=float)


def to_head_frame(points: Mapping[str, Point], neutral_stable: np.ndarray) -> tuple[dict[str, Point], Similarity]:
    """The frame's points mapped onto the neutral head, and the transform that did it."""
    fit = fit_similarity(stable_array(points), neutral_stable)
    return {name: fit.apply(p) for name, p in points.items()}, fit
