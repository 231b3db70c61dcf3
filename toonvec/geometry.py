"""Plane geometry, written once: affine maps, similarities, and rotating many points.

Conventions: x right, y down, so a positive angle turns clockwise on screen.
Similarities use the complex-number form of 2-D Procrustes (a point is
``x + iy``; a similarity is ``z -> a z + b`` with ``a = scale * e^{i angle}``),
which fits one in closed form. Imports nothing from toonvec but its contracts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .contracts import Point


@dataclass(frozen=True, slots=True)
class Affine:
    """x' = a*x + c*y + e, y' = b*x + d*y + f (the SVG matrix order)."""

    a: float = 1.0
    b: float = 0.0
    c: float = 0.0
    d: float = 1.0
    e: float = 0.0
    f: float = 0.0

    @staticmethod
    def scale(s: float) -> Affine:
        return Affine(s, 0.0, 0.0, s, 0.0, 0.0)

    @staticmethod
    def rotation(degrees: float, centre: Point = (0.0, 0.0)) -> Affine:
        """Clockwise on screen for positive angles (y points down)."""
        r = math.radians(degrees)
        cos, sin = math.cos(r), math.sin(r)
        cx, cy = centre
        return Affine(cos, sin, -sin, cos, cx - cos * cx + sin * cy, cy - sin * cx - cos * cy)

    def then(self, other: Affine) -> Affine:
        """This transform followed by ``other``."""
        o = other
        return Affine(
            o.a * self.a + o.c * self.b,
            o.b * self.a + o.d * self.b,
            o.a * self.c + o.c * self.d,
            o.b * self.c + o.d * self.d,
            o.a * self.e + o.c * self.f + o.e,
            o.b * self.e + o.d * self.f + o.f,
        )

    def apply(self, p: Point) -> Point:
        x, y = p
        return (self.a * x + self.c * y + self.e, self.b * x + self.d * y + self.f)

    def inverted(self) -> Affine | None:
        """The inverse map, or None for a singular one (a scale of 0)."""
        det = self.a * self.d - self.b * self.c
        if abs(det) < 1e-12:
            return None
        a, b, c, d = self.d / det, -self.b / det, -self.c / det, self.a / det
        return Affine(a, b, c, d, -(a * self.e + c * self.f), -(b * self.e + d * self.f))

    @property
    def mean_scale(self) -> float:
        """Scale factor for stroke widths (geometric mean of the axes)."""
        return math.sqrt(abs(self.a * self.d - self.b * self.c))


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


def as_complex(points: np.ndarray) -> np.ndarray:
    """(n, 2) points as n complex numbers."""
    return points[:, 0] + 1j * points[:, 1]


def similarity_gain(source: np.ndarray, target: np.ndarray) -> complex:
    """The complex gain ``a`` (scale and rotation) that best maps centred ``source`` onto centred ``target``.

    Both are complex arrays, already centred on their means; 1 when the source has no extent.
    """
    denom = float(np.vdot(source, source).real)
    return complex(np.vdot(source, target)) / denom if denom > 0 else 1.0 + 0j


def fit_similarity(source: np.ndarray, target: np.ndarray) -> Similarity:
    """The similarity that maps ``source`` points onto ``target`` points best (least squares)."""
    src_mean, dst_mean = source.mean(axis=0), target.mean(axis=0)
    a = similarity_gain(as_complex(source - src_mean), as_complex(target - dst_mean))
    scale, angle = abs(a), math.degrees(math.atan2(a.imag, a.real))
    shift = complex(dst_mean[0], dst_mean[1]) - a * complex(src_mean[0], src_mean[1])
    return Similarity(scale, angle, shift.real, shift.imag)


def rotate_points(points: np.ndarray, radians: np.ndarray | float, pivot: Point | np.ndarray) -> np.ndarray:
    """``points`` (..., 2) turned by ``radians`` about ``pivot`` (clockwise on screen).

    ``radians`` broadcasts against the points' leading axes (one angle per frame, say).
    """
    r = np.asarray(radians, dtype=float)
    cos, sin = np.cos(r), np.sin(r)
    x, y = points[..., 0] - pivot[0], points[..., 1] - pivot[1]
    return np.stack([cos * x - sin * y + pivot[0], sin * x + cos * y + pivot[1]], axis=-1)
