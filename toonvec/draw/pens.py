"""A small pen protocol: the face is drawn once, and the recording replays anywhere.

A recording is plain data, a tuple of :class:`PathOp`, so every backend (SVG,
Lottie, the OpenCV raster) consumes the same thing and the topology of two
frames can be compared operation by operation.

Convention that every backend relies on: a closed contour's last segment ends
exactly on the contour's first point, and is followed by ``close_path``. The
closing segment is therefore always explicit, whatever the coordinates are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from ..contracts import Op, PathOp, Point, Recording

class Pen(Protocol):
    """What the face drawer draws into."""

    def move_to(self, p: Point) -> None: ...

    def line_to(self, p: Point) -> None: ...

    def curve_to(self, c1: Point, c2: Point, p: Point) -> None: ...

    def close_path(self) -> None: ...


class RecordingPen:
    """Records pen calls as plain data."""

    def __init__(self) -> None:
        self._ops: list[PathOp] = []

    def move_to(self, p: Point) -> None:
        self._ops.append(PathOp(Op.MOVE_TO, (_pt(p),)))

    def line_to(self, p: Point) -> None:
        self._ops.append(PathOp(Op.LINE_TO, (_pt(p),)))

    def curve_to(self, c1: Point, c2: Point, p: Point) -> None:
        self._ops.append(PathOp(Op.CURVE_TO, (_pt(c1), _pt(c2), _pt(p))))

    def close_path(self) -> None:
        self._ops.append(PathOp(Op.CLOSE_PATH))

    def recording(self) -> Recording:
        return tuple(self._ops)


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
    def scale(s: float) -> "Affine":
        return Affine(s, 0.0, 0.0, s, 0.0, 0.0)

    @staticmethod
    def rotation(degrees: float, centre: Point = (0.0, 0.0)) -> "Affine":
        """Clockwise on screen for positive angles (y points down)."""
        r = math.radians(degrees)
        cos, sin = math.cos(r), math.sin(r)
        cx, cy = centre
        return Affine(cos, sin, -sin, cos, cx - cos * cx + sin * cy, cy - sin * cx - cos * cy)

    def then(self, other: "Affine") -> "Affine":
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

    @property
    def mean_scale(self) -> float:
        """Scale factor for stroke widths (geometric mean of the axes)."""
        return math.sqrt(abs(self.a * self.d - self.b * self.c))


class TransformPen:
    """Maps every point through an affine before passing it on: the one place coordinates change."""

    def __init__(self, out: Pen, transform: Affine) -> None:
        self._out = out
        self._t = transform

    def move_to(self, p: Point) -> None:
        self._out.move_to(self._t.apply(p))

    def line_to(self, p: Point) -> None:
        self._out.line_to(self._t.apply(p))

    def curve_to(self, c1: Point, c2: Point, p: Point) -> None:
        t = self._t.apply
        self._out.curve_to(t(c1), t(c2), t(p))

    def close_path(self) -> None:
        self._out.close_path()


def replay(recording: Recording, pen: Pen) -> None:
    """Feed a recording into another pen."""
    for op in recording:
        if op.op == Op.MOVE_TO:
            pen.move_to(op.points[0])
        elif op.op == Op.LINE_TO:
            pen.line_to(op.points[0])
        elif op.op == Op.CURVE_TO:
            pen.curve_to(*op.points)
        elif op.op == Op.CLOSE_PATH:
            pen.close_path()
        else:
            raise ValueError(f"unknown pen operation {op.op!r}")


def _pt(p: Point) -> Point:
    return (float(p[0]), float(p[1]))
