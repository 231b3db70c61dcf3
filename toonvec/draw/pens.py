"""A small pen protocol: the face is drawn once, and the recording replays anywhere.

A recording is plain data, a tuple of :class:`PathOp`, so every backend (SVG,
Lottie, the OpenCV raster) consumes the same thing and the topology of two
frames can be compared operation by operation. :func:`replay` is the only
code that reads the operations; a backend is a pen it feeds.

Convention that every backend relies on: a closed contour's last segment ends
exactly on the contour's first point, and is followed by ``close_path``. The
closing segment is therefore always explicit, whatever the coordinates are.
"""

from __future__ import annotations

from typing import Protocol

from ..contracts import Op, PathOp, Point, Recording
from ..geometry import Affine


class Pen(Protocol):
    """What the face drawer draws into."""

    def move_to(self, p: Point) -> None: ...

    def line_to(self, p: Point) -> None: ...

    def curve_to(self, c1: Point, c2: Point, p: Point) -> None: ...

    def close_path(self) -> None: ...


class RecordingPen:
    """Records pen calls as plain data, each point mapped through ``transform`` first if given
    (what a :class:`TransformPen` in front would do, without a second call per point).

    A frame makes several hundred of these calls, so each is written out: the mapping inline, the
    operation named through the class (an enum member looked up on ``Op`` costs a quarter of a
    microsecond), and the :class:`PathOp` made by :func:`_well_formed`.
    """

    _MOVE, _LINE, _CURVE, _CLOSE = Op.MOVE_TO, Op.LINE_TO, Op.CURVE_TO, Op.CLOSE_PATH

    def __init__(self, transform: Affine | None = None) -> None:
        self._ops: list[PathOp] = []
        self._m = None if transform is None else (transform.a, transform.b, transform.c, transform.d,
                                                  transform.e, transform.f)

    def _pt(self, p: Point) -> Point:
        if self._m is None:  # points kept as given (a -0.0 or an inf too), as floats
            return (float(p[0]), float(p[1]))
        a, b, c, d, e, f = self._m
        x, y = p
        return (float(a * x + c * y + e), float(b * x + d * y + f))

    def move_to(self, p: Point) -> None:
        self._ops.append(_well_formed(self._MOVE, (self._pt(p),)))

    def line_to(self, p: Point) -> None:
        if self._m is None:  # points kept as given (a -0.0 or an inf too), as floats
            self._ops.append(_well_formed(self._LINE, ((float(p[0]), float(p[1])),)))
            return
        a, b, c, d, e, f = self._m
        x, y = p
        self._ops.append(_well_formed(self._LINE, ((float(a * x + c * y + e), float(b * x + d * y + f)),)))

    def curve_to(self, c1: Point, c2: Point, p: Point) -> None:
        if self._m is None:
            self._ops.append(_well_formed(self._CURVE, (self._pt(c1), self._pt(c2), self._pt(p))))
            return
        a, b, c, d, e, f = self._m
        (x1, y1), (x2, y2), (x, y) = c1, c2, p
        self._ops.append(_well_formed(self._CURVE, ((float(a * x1 + c * y1 + e), float(b * x1 + d * y1 + f)),
                                                    (float(a * x2 + c * y2 + e), float(b * x2 + d * y2 + f)),
                                                    (float(a * x + c * y + e), float(b * x + d * y + f)))))

    def close_path(self) -> None:
        self._ops.append(_well_formed(self._CLOSE, ()))

    def recording(self) -> Recording:
        return tuple(self._ops)


#: The setters of a :class:`PathOp`'s two slots (what its frozen constructor sets them with).
_SET_OP, _SET_POINTS = PathOp.op.__set__, PathOp.points.__set__  # type: ignore[attr-defined]


def _well_formed(op: Op, points: tuple[Point, ...]) -> PathOp:
    """The :class:`PathOp` of an operation and its own number of points, as its constructor makes it
    but without the constructor's checks of the two: :class:`RecordingPen`'s methods pass each
    operation its arity by construction, and checking and setting through the frozen dataclass's
    ``__init__`` was most of the cost of a pen call. ``tests/test_draw_speed.py`` holds the two equal."""
    made = object.__new__(PathOp)
    _SET_OP(made, op)
    _SET_POINTS(made, points)
    return made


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
    """Feed a recording into a pen: the one interpreter of pen operations, so backends are pens."""
    for op in recording:
        match op.op:
            case Op.MOVE_TO:
                pen.move_to(op.points[0])
            case Op.LINE_TO:
                pen.line_to(op.points[0])
            case Op.CURVE_TO:
                pen.curve_to(*op.points)
            case Op.CLOSE_PATH:
                pen.close_path()
            case _:
                raise ValueError(f"unknown pen operation {op.op!r}")


def transformed(recording: Recording, transform: Affine) -> Recording:
    """The recording with every point mapped through ``transform``."""
    pen = RecordingPen()
    replay(recording, TransformPen(pen, transform))
    return pen.recording()

