"""Control-point tracks: an animation read once into numbers, shape by shape.

Lottie and the animated SVG both morph a path vertex by vertex, so both are
written from the same tracks: every shape becomes a track of absolute control
points per frame (vertices, and the incoming and outgoing tangent handles).
Reading them is also where every frame is checked against the first, since a
track only means something when every frame has the same contours.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from itertools import chain, islice

import numpy as np

from ..contracts import Animation, Drawing, Op, PathOp, Point, ProgressCallback, Recording, Shape
from ..draw.drawing import check_topology
from ..draw.pens import Pen, replay
from ..errors import ExportError, TopologyError
from ..forked import cores, forked_each


#: Control points are held as float32: half a float32 step is at most 0.00003 px on a canvas under
#: 1024 px (0.00012 px under 4096), far below any tolerance, and half the memory of float64
#: (924 points, 15 KB a frame, become 7.4 KB: 253 MB less at 36,000 frames; the 20-minute Lottie
#: export peaked at 824 MB instead of 1147). The planner measures its error against these numbers,
#: so the reported error is the true one within that rounding.
DTYPE = np.float32
#: Frames read (and, shared between the cores, drawn) together: a piece's numbers cross a pipe
#: once (3.6 MB at 512 frames of 924 points), and a long clip holds only a few pieces at a time.
PIECE = 512
#: Animations of fewer frames are drawn in this process alone: a fork costs more than their drawing.
SHARED_FRAMES = 64


@dataclass(frozen=True, slots=True)
class ContourLayout:
    """One contour of a path: how many vertices, and whether it closes."""

    size: int
    closed: bool


@dataclass(frozen=True, slots=True)
class ShapeTrack:
    """One shape over the whole animation.

    ``points[f]`` holds frame f's control points (:data:`DTYPE`) in absolute canvas
    coordinates, contour after contour, each contour as its ``size``
    vertices, then their incoming handles, then their outgoing handles. A
    straight segment's handles sit on its vertices (zero tangents).
    """

    shape: Shape
    layout: tuple[ContourLayout, ...]
    points: np.ndarray
    #: ``opacity[f]``: frame f's opacity (``None``: ``shape.opacity`` in every frame).
    opacity: np.ndarray | None = None

    def opacity_steps(self) -> tuple[tuple[int, float], ...]:
        """(first frame, opacity) of every run of frames with one opacity: one pair when it never changes."""
        if self.opacity is None:
            return ((0, float(self.shape.opacity)),)
        values = np.round(self.opacity, 3)
        starts = [0, *(np.flatnonzero(np.diff(values)) + 1).tolist()]
        return tuple((int(f), float(values[f])) for f in starts)


@dataclass(frozen=True, slots=True)
class Tracks:
    """Every shape's track, in painting order (first is the bottom)."""

    width: int
    height: int
    fps: float
    frame_count: int
    title: str
    shapes: tuple[ShapeTrack, ...]
    #: The head's roll per frame (degrees, clockwise) and the point it turns about.
    rotation: np.ndarray
    pivot: tuple[float, float]


class ContourPen:
    """A pen that keeps contours of absolute control points (see :class:`ShapeTrack`).

    A closed contour's last segment ends on its first point (the pen
    convention), so its final vertex is dropped structurally, whatever the
    coordinates, and that segment's handles become the closing segment's: the
    outgoing handle of the last kept vertex and the incoming one of the first.
    """

    def __init__(self) -> None:
        self._layouts: list[ContourLayout] = []
        self._blocks: list[np.ndarray] = []
        self._verts: list[Point] = []
        self._ins: list[Point] = []
        self._outs: list[Point] = []

    def _add(self, p: Point, incoming: Point, outgoing: Point) -> None:
        self._verts.append(p)
        self._ins.append(incoming)
        self._outs.append(outgoing)

    def _finish(self, closed: bool) -> None:
        verts, ins, outs = self._verts, self._ins, self._outs
        if not verts:
            return
        if closed and len(verts) > 1:
            verts.pop()
            outs.pop()
            ins[0] = ins.pop()
        self._layouts.append(ContourLayout(len(verts), closed))
        self._blocks.append(np.array(verts + ins + outs, dtype=float))
        for points in (verts, ins, outs):
            points.clear()

    def move_to(self, p: Point) -> None:
        self._finish(False)
        self._add(p, p, p)

    def line_to(self, p: Point) -> None:
        self._add(p, p, p)

    def curve_to(self, c1: Point, c2: Point, p: Point) -> None:
        self._outs[-1] = c1
        self._add(p, c2, p)

    def close_path(self) -> None:
        self._finish(True)

    def finish(self) -> tuple[tuple[ContourLayout, ...], np.ndarray]:
        """The layout of every contour drawn (an open last one included) and their control points."""
        self._finish(False)
        points = np.vstack(self._blocks) if self._blocks else np.zeros((0, 2))
        return tuple(self._layouts), points


def contour_points(recording: Recording) -> tuple[tuple[ContourLayout, ...], np.ndarray]:
    """A recording as contours of absolute control points (see :class:`ContourPen`)."""
    pen = ContourPen()
    replay(recording, pen)
    return pen.finish()


def split_contours(layout: Sequence[ContourLayout], points: np.ndarray) -> Iterator[tuple[ContourLayout, np.ndarray, np.ndarray, np.ndarray]]:
    """Per contour: (layout, vertices, incoming handles, outgoing handles), all absolute."""
    start = 0
    for c in layout:
        n = c.size
        yield c, points[start : start + n], points[start + n : start + 2 * n], points[start + 2 * n : start + 3 * n]
        start += 3 * n


def draw_contours(layout: Sequence[ContourLayout], points: np.ndarray, pen: Pen) -> None:
    """Control points back into pen calls: ``move_to``, a curve per segment, ``close_path`` if closed.

    Straight segments are curves too, so every frame of a path makes the same calls whatever moved
    (the animated SVG morphs only between path data of one command sequence).
    """
    for contour, v, i, o in split_contours(layout, points):
        pt = [(float(p[0]), float(p[1])) for p in v]
        cin = [(float(p[0]), float(p[1])) for p in i]
        cout = [(float(p[0]), float(p[1])) for p in o]
        pen.move_to(pt[0])
        for k in range(1, contour.size):
            pen.curve_to(cout[k - 1], cin[k], pt[k])
        if contour.closed:
            pen.curve_to(cout[-1], cin[0], pt[0])
            pen.close_path()


def read_tracks(animation: Animation, progress: ProgressCallback | None = None) -> Tracks:
    """Walk the animation once, checking every frame against the first, and keep only numbers.

    Each shape's series is one float32 array (see :data:`DTYPE`), allocated at the first frame for
    the frames promised and filled in place: a long clip's points are held once, compactly, never as
    a list per frame. A frame's control points are gathered straight from its pen operations' points
    by an index made once from the first frame (:func:`gather_index`), as its operations must be the
    first frame's. An animation that can draw any run of its frames (``frame_range``) is drawn in
    pieces shared between the cores (:mod:`toonvec.forked`): drawing was a fifth of an export.
    """
    count = animation.frame_count
    shared = animation.frame_range is not None and count >= SHARED_FRAMES
    processes = cores() if shared else 1
    frames = iter(animation.frame_range(0, 1) if processes > 1 else animation.frames())  # type: ignore[misc]
    first = next(frames, None)
    if first is None:
        raise ExportError("the animation has no frames")
    reading = _Reading(animation, first)
    series = [np.empty((count, b - a, 2), dtype=DTYPE) for a, b in reading.spans]
    alpha = np.empty((count, len(first.shapes)))
    angles = np.empty(count)

    def keep(start: int, piece: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
        points, opacities, rotations = piece
        stop = start + len(points)
        for k, (a, b) in enumerate(reading.spans):
            series[k][start:stop] = points[:, a:b]
        alpha[start:stop], angles[start:stop] = opacities, rotations

    if processes > 1:
        size = min(PIECE, max(16, -(-count // (4 * processes))))  # a few pieces a process, for balance
        starts = range(0, count, size)

        def draw(start: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            stop = min(count, start + size)
            return reading.piece(start, stop, iter(animation.frame_range(start, stop)))  # type: ignore[misc]

        def take(k: int, piece: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
            keep(starts[k], piece)
            if progress is not None:
                progress(len(piece[0]))  # a piece at a time: its frames were drawn elsewhere

        forked_each(draw, starts, processes, take)
    else:
        stream = chain([first], frames)
        for start in range(0, count, PIECE):
            keep(start, reading.piece(start, min(count, start + PIECE), stream, progress))
        if next(stream, None) is not None:
            raise ExportError(f"the animation promised {count} frames but gave more")
    shapes = tuple(
        ShapeTrack(shape, reading.layouts[k], series[k],
                   None if np.all(alpha[:, k] == shape.opacity) else alpha[:, k])
        for k, shape in enumerate(first.shapes)
    )
    pivot = (float(first.pivot[0]), float(first.pivot[1]))
    return Tracks(animation.width, animation.height, animation.fps, count, animation.title, shapes, angles, pivot)


class _Reading:
    """What every frame is checked against and how its numbers are gathered: the first frame's."""

    def __init__(self, animation: Animation, first: Drawing) -> None:
        self.animation = animation
        self.reference, self.signature = first, _signature(first)
        self.layouts, self.gather, bounds = _layouts(first)
        #: How many numbers a frame's operation points are.
        self.size = 2 * sum(len(op.points) for shape in first.shapes for op in shape.path)
        #: Where each shape's control points are among a frame's gathered points.
        self.spans = list(zip([0, *bounds], bounds))

    def piece(self, start: int, stop: int, drawings: Iterator[Drawing],
              progress: ProgressCallback | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frames ``start``..``stop - 1`` from ``drawings`` (checked, each counted by ``progress``):
        their control points (frames, points, 2), opacities (frames, shapes) and roll angles (frames).

        A frame's operation points are kept as drawn (as :data:`DTYPE`), one row of numbers each, and
        the piece's control points gathered from them at once at the end: the same numbers, with one
        numpy call a piece instead of one a frame."""
        count = stop - start
        drawn = np.empty((count, self.size), dtype=DTYPE)
        alpha = np.empty((count, len(self.reference.shapes)))
        angles = np.empty(count)
        done = 0
        for done, drawing in enumerate(islice(drawings, count), start=1):
            index = start + done - 1
            ops = [op for shape in drawing.shapes for op in shape.path]
            self.check(index, drawing, ops)
            drawn[done - 1] = np.fromiter(chain.from_iterable(chain.from_iterable([op.points for op in ops])),
                                          dtype=float)
            alpha[done - 1] = [shape.opacity for shape in drawing.shapes]
            angles[done - 1] = drawing.rotation
            if progress is not None:
                progress(1)
        if done != count:
            raise ExportError(f"the animation promised {self.animation.frame_count} frames but gave {start + done}")
        return drawn.reshape(count, -1, 2)[:, self.gather], alpha, angles

    def check(self, index: int, drawing: Drawing, ops: Sequence[PathOp] | None = None) -> None:
        """Frame ``index`` against the first: the same operations, styles, pivot and canvas
        (``ops``: the drawing's operations, shape after shape, when the caller has them listed)."""
        reference, animation = self.reference, self.animation
        if index > 0:
            if _signature(drawing, ops) != self.signature:
                check_topology(reference, drawing, frame=index)
                raise TopologyError("the pen operations differ from the first frame's", frame=index)
            _check_style(reference, drawing, index)
            if math.dist(drawing.pivot, reference.pivot) > 1e-6:
                raise ExportError("the head's pivot moves; only its angle may animate", frame=index)
        if (drawing.width, drawing.height) != (animation.width, animation.height):
            raise ExportError(
                f"drawing is {drawing.width}x{drawing.height} on a {animation.width}x{animation.height} animation",
                frame=index,
            )


def _layouts(drawing: Drawing) -> tuple[list[tuple[ContourLayout, ...]], np.ndarray, list[int]]:
    """Every shape's layout, where the drawing's control points are among all its operation points
    (shape after shape), and where each shape's control points end in that order."""
    layouts, takes, bounds = [], [], []
    start = end = 0
    for shape in drawing.shapes:
        layout, take = gather_index(shape.path)
        layouts.append(layout)
        takes.append(take + start)
        start += sum(len(op.points) for op in shape.path)
        end += len(take)
        bounds.append(end)
    return layouts, np.concatenate(takes) if takes else np.zeros(0, dtype=np.intp), bounds


def gather_index(recording: Recording) -> tuple[tuple[ContourLayout, ...], np.ndarray]:
    """The layout of :func:`contour_points` of ``recording``, and where each of its control points
    is among the recording's operation points, in order (the same for every recording of the same
    operations): replaying the operations with each point's position in place of its coordinates
    keeps the one definition of the layout, :class:`ContourPen`'s."""
    pen = ContourPen()
    start = 0
    for op in recording:
        numbered = tuple((float(i), float(i)) for i in range(start, start + len(op.points)))
        replay((PathOp(op.op, numbered),), pen)
        start += len(op.points)
    layout, positions = pen.finish()
    return layout, positions[:, 0].astype(np.intp)


def _signature(drawing: Drawing,
               ops: Sequence[PathOp] | None = None) -> tuple[list[tuple[str, str, int]], list[Op]]:
    """What :func:`check_topology` compares, made cheaply (it explains a difference when there is one):
    each shape's part, name and operation count, and all the operations in order (those of ``ops``,
    the drawing's listed already, if given)."""
    listed = [op for s in drawing.shapes for op in s.path] if ops is None else ops
    return [(s.part, s.name, len(s.path)) for s in drawing.shapes], [op.op for op in listed]


def _check_style(reference: Drawing, drawing: Drawing, index: int) -> None:
    """Colours and widths are written once per shape, so they must not change (beyond float noise)."""
    for a, b in zip(reference.shapes, drawing.shapes):
        if (a.fill, a.stroke) != (b.fill, b.stroke) or not math.isclose(a.stroke_width, b.stroke_width, abs_tol=1e-6):
            raise ExportError(f"shape {b.name!r} changes its colour or stroke width; only paths may animate", frame=index)
