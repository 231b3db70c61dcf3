"""The face drawer: seed Algorithms 2.3 (frontal face) and 2.4 (oblique face).

This is the only face-aware drawing code. It takes a model and a pose (the
72 control points, the head turn ``t`` and roll) and returns a
:class:`Drawing` whose path operations depend on nothing but the model, so
every frame of an animation morphs into the next vertex by vertex.

Readings of the seed (FACE_MODEL.md fixes its typos):

* ``arc(P1..Pn)`` is a Catmull-Rom curve through the points, as cubics;
  eyebrows and (optionally) the hair use Chaikin corner cutting instead.
* Ears are painted before the face contour, so the contour hides where the
  ear joins the cheek; otherwise the order is the seed's: hair, face, ears,
  nose, eyebrows, eyes, mouth.
* The ear point A uses the model's neutral mid-eye point, so gaze does not
  move the ears; under a turn A moves with its ear's weight.
* Eyebrow points: F = (x4.4a, y4.4a + H''eyebrow/1.3), G = (x4.4, y4.4 + H'eyebrow/1.3).
* Iris and pupil are polygons whose vertices are clamped between the two lid
  curves, so they stay inside the eye and vanish when it closes.
* Teeth (models whose style has ``teeth``): the upper row, under the upper
  inner lip, shown as the mouth opens (``teeth_depth``); a flat shape while it
  is nearly closed, so every frame has the same operations.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ..contracts import Drawing, Point, Pose, Shape
from ..geometry import Affine
from ..model.facemodel import HAIR_POINTS, FaceModel, PartStyle
from .curves import corner_cut, flatten_cubic, through_bezier
from .pens import Pen, RecordingPen, TransformPen

#: Chaikin passes for eyebrows: fixed, so the vertex count never varies.
BROW_PASSES = 2
#: Vertices of the iris and pupil polygons.
ROUND_VERTICES = 16
#: Samples per lid curve segment when clamping the iris inside the eye.
LID_SAMPLES = 24
#: Teeth show once the lips are this share of the mouth width apart, at most ``TEETH_MAX`` deep.
TEETH_FROM = 0.08
TEETH_MAX = 0.14




def neutral_pose(model: FaceModel, *, turn: float = 0.0) -> Pose:
    """The model as authored: what the neutral frame of a clip maps to."""
    return Pose(model.points, turn=turn)


def draw_face(model: FaceModel, pose: Pose | None = None, *, size: int | None = None) -> Drawing:
    """Draw ``pose`` of ``model`` on a canvas ``size`` pixels wide (default: the model's)."""
    pose = pose or neutral_pose(model)
    missing = [name for name in model.points if name not in pose.points]
    if missing:
        raise ValueError(f"pose lacks model points {missing[:5]}")
    scale = 1.0 if size is None else size / model.width
    width, height = round(model.width * scale), round(model.height * scale)
    limit = model.parameters.max_turn
    turn = max(-limit, min(limit, pose.turn))
    pts = _oblique(model, pose.points, turn)
    mid_x, mid_y = model.mid_eye
    chin_y = model.points["2.1"][1]
    to_canvas = Affine.scale(scale)
    pivot = to_canvas.apply((mid_x, (mid_y + chin_y) / 2.0))
    painter = _Painter(model.style, to_canvas)
    _hair(painter, model, pts)
    _ears(painter, model, pts, turn)
    _face(painter, pts)
    _nose(painter, pts, mid_y)
    _eyebrows(painter, model, pts)
    _eyes(painter, model, pts)
    _mouth(painter, pts)
    return Drawing(width, height, tuple(painter.shapes), title=model.name, rotation=pose.roll, pivot=pivot)


def _oblique(model: FaceModel, points: Mapping[str, Point], turn: float) -> dict[str, Point]:
    """Algorithm 2.4: each point moves by ``-weight * t`` in x."""
    w = model.oblique_weights
    return {name: (x - w.get(name, 0.5) * turn, y) for name, (x, y) in points.items()}


@dataclass
class _Painter:
    """Collects shapes, drawing each through the model-to-canvas transform."""

    style: Mapping[str, PartStyle]
    to_canvas: Affine
    shapes: list[Shape] = field(default_factory=list)

    def add(
        self,
        part: str,
        name: str,
        style_key: str,
        build: Callable[[Pen], None],
        *,
        fill: bool = True,
        stroke: bool = True,
    ) -> None:
        rec = RecordingPen()
        build(TransformPen(rec, self.to_canvas))
        s = self.style[style_key]
        self.shapes.append(
            Shape(
                part=part,
                name=name,
                path=rec.recording(),
                fill=s.fill if fill else None,
                stroke=s.stroke if stroke else None,
                stroke_width=s.width * self.to_canvas.mean_scale,
            )
        )


def _arcs(pen: Pen, arcs: Sequence[Sequence[Point]], *, closed: bool) -> None:
    """Chain arcs that share end points into one contour of cubics."""
    pen.move_to(arcs[0][0])
    for arc in arcs:
        for _, c1, c2, p in through_bezier(arc):
            pen.curve_to(c1, c2, p)
    if closed:
        pen.close_path()


def _polyline(pen: Pen, points: Sequence[Point], *, closed: bool) -> None:
    """A polygon or polyline; a closed one ends with an explicit segment back to its start."""
    pen.move_to(points[0])
    for p in points[1:]:
        pen.line_to(p)
    if closed:
        pen.line_to(points[0])
        pen.close_path()


def _hair(painter: _Painter, model: FaceModel, pts: Mapping[str, Point]) -> None:
    outline = [pts[name] for name in HAIR_POINTS]
    passes = model.parameters.hair_smoothing
    if passes:
        outline = corner_cut(outline, passes, closed=True)
    painter.add("hair", "hair-outline", "hair", partial(_polyline, points=outline, closed=True))


def _ears(painter: _Painter, model: FaceModel, pts: Mapping[str, Point], turn: float) -> None:
    mid_x = model.mid_eye[0]
    w_ear = model.parameters.ear_offset
    weights = model.oblique_weights
    for part, top, lobe, side in (("right-ear", "10.2", "10.8", -1.0), ("left-ear", "10.1", "10.7", 1.0)):
        a = (mid_x + side * w_ear - weights.get(top, 0.5) * turn, (4 * pts[top][1] + pts[lobe][1]) / 5.0)
        arc = (a, pts[top], pts[lobe])

        def build(pen: Pen, arc: tuple[Point, ...] = arc) -> None:
            _arcs(pen, [arc], closed=False)
            pen.line_to(arc[0])
            pen.close_path()

        painter.add(part, f"{part}-outline", "skin", build)


def _face(painter: _Painter, pts: Mapping[str, Point]) -> None:
    arcs = [
        [pts[n] for n in ("11.3", "10.9", "2.13")],
        [pts[n] for n in ("2.13", "2.1", "2.14")],
        [pts[n] for n in ("2.14", "10.10", "11.2")],
        [pts[n] for n in ("11.2", "11.2a", "11.1", "11.3a", "11.3")],
    ]
    painter.add("face", "face-contour", "skin", partial(_arcs, arcs=arcs, closed=True))


def _nose(painter: _Painter, pts: Mapping[str, Point], mid_y: float) -> None:
    p = pts
    c = ((p["9.13"][0] + p["9.14"][0]) / 2.0, (p["9.14"][1] + mid_y) / 2.0)
    (x4, y4), (x5, y5) = p["9.4"], p["9.5"]
    rise = y4 - p["9.14"][1]
    d = (x4 + (x5 - x4) / 6.0, y4 + (y5 - y4) / 6.0 - rise / 3.0)
    e = (x5 + (x4 - x5) / 6.0, y5 + (y4 - y5) / 6.0 - rise / 4.0)
    for name, arc in (
        ("nose-bridge", (p["9.6"], c, p["9.14"])),
        ("nose-right-wing", (p["9.14"], p["9.2"], p["9.4"])),
        ("nose-left-wing", (p["9.13"], p["9.1"], p["9.5"])),
        ("nose-bottom", (d, p["9.15"], e)),
    ):
        painter.add("nose", name, "nose", partial(_arcs, arcs=[arc], closed=False), fill=False)


def _eyebrows(painter: _Painter, model: FaceModel, pts: Mapping[str, Point]) -> None:
    h_mid, h_outer = model.parameters.brow_height, model.parameters.brow_height_outer
    for part, (inner, middle, outer_mid, outer) in (
        ("right-eyebrow", ("4.2", "4.4", "4.4a", "4.6")),
        ("left-eyebrow", ("4.1", "4.3", "4.3a", "4.5")),
    ):
        f = (pts[outer_mid][0], pts[outer_mid][1] + h_outer / 1.3)
        g = (pts[middle][0], pts[middle][1] + h_mid / 1.3)
        top = corner_cut([pts[inner], pts[middle], pts[outer_mid], pts[outer]], BROW_PASSES)
        bottom = corner_cut([pts[outer], f, g, pts[inner]], BROW_PASSES)
        outline = top + bottom[1:-1]
        painter.add(part, f"{part}-outline", "brow", partial(_polyline, points=outline, closed=True))


def _eyes(painter: _Painter, model: FaceModel, pts: Mapping[str, Point]) -> None:
    iris_r, pupil_r = model.parameters.iris_radius, model.parameters.pupil_radius
    for part, (outer, upper, inner, lower, pupil) in (
        ("right-eye", ("3.8", "3.2", "3.12", "3.4", "3.6")),
        ("left-eye", ("3.7", "3.1", "3.11", "3.3", "3.5")),
    ):
        top = [pts[outer], pts[upper], pts[inner]]
        bottom = [pts[inner], pts[lower], pts[outer]]
        lids = _LidBounds(top, bottom)
        iris = lids.clamp_circle(pts[pupil], iris_r)
        dark = lids.clamp_circle(pts[pupil], pupil_r)
        outline = partial(_arcs, arcs=[top, bottom], closed=True)
        painter.add(part, f"{part}-white", "eye", outline, stroke=False)
        painter.add(part, f"{part}-iris", "iris", partial(_polyline, points=iris, closed=True), stroke=False)
        painter.add(part, f"{part}-pupil", "pupil", partial(_polyline, points=dark, closed=True), stroke=False)
        painter.add(part, f"{part}-outline", "eye", outline, fill=False)


class _LidBounds:
    """The eye opening as two functions of x: the upper and the lower lid."""

    def __init__(self, top: Sequence[Point], bottom: Sequence[Point]) -> None:
        self._upper = self._sampled(top)
        self._lower = self._sampled(bottom)
        xs = np.concatenate([self._upper[0], self._lower[0]])
        self._x_range = (float(xs.min()), float(xs.max()))

    @staticmethod
    def _sampled(arc: Sequence[Point]) -> tuple[np.ndarray, np.ndarray]:
        segs = through_bezier(arc)
        pts = np.vstack([np.asarray(arc[0])[None]] + [flatten_cubic(s, LID_SAMPLES) for s in segs])
        order = np.argsort(pts[:, 0], kind="stable")
        return pts[order, 0], pts[order, 1]

    def clamp_circle(self, centre: Point, radius: float) -> list[Point]:
        """Vertices of a circle, each pulled inside the lids."""
        lo, hi = self._x_range
        out: list[Point] = []
        for k in range(ROUND_VERTICES):
            angle = 2.0 * math.pi * k / ROUND_VERTICES
            x = min(max(centre[0] + radius * math.cos(angle), lo), hi)
            y_up = float(np.interp(x, *self._upper))
            y_down = float(np.interp(x, *self._lower))
            top, bottom = min(y_up, y_down), max(y_up, y_down)
            y = min(max(centre[1] + radius * math.sin(angle), top), bottom)
            out.append((x, y))
        return out


def teeth_depth(pts: Mapping[str, Point]) -> float:
    """How far the upper teeth show below the upper inner lip: none until the lips are
    ``TEETH_FROM`` of the mouth width apart, then half the further opening, at most
    ``TEETH_MAX`` of the width (a cartoon's upper row; the lower teeth stay behind the lip)."""
    width = max(pts["8.3"][0] - pts["8.4"][0], 1e-9)
    gap = pts["2.3"][1] - pts["2.2"][1]
    return min(max(0.5 * (gap - TEETH_FROM * width), 0.0), TEETH_MAX * width)


def _mouth(painter: _Painter, pts: Mapping[str, Point]) -> None:
    p = pts
    outer_upper = [[p["8.4"], p["8.9"], p["8.1"]], [p["8.1"], p["8.10"], p["8.3"]]]
    inner_upper = [p["8.3"], p["2.2"], p["8.4"]]
    inner_lower = [p["8.4"], p["2.3"], p["8.3"]]
    outer_lower = [p["8.3"], p["8.2"], p["8.4"]]
    painter.add("mouth", "mouth-inside", "mouth", partial(_arcs, arcs=[inner_upper, inner_lower], closed=True), stroke=False)
    if "teeth" in painter.style:  # always drawn, flat while the mouth is nearly closed: topology stays constant
        edge = (p["2.2"][0], p["2.2"][1] + teeth_depth(p))
        painter.add("mouth", "teeth", "teeth", partial(_arcs, arcs=[inner_upper, [p["8.4"], edge, p["8.3"]]],
                                                         closed=True), stroke=False)
    painter.add("mouth", "lower-lip", "lips", partial(_arcs, arcs=[inner_lower, outer_lower], closed=True))
    painter.add("mouth", "upper-lip", "lips", partial(_arcs, arcs=[*outer_upper, inner_upper], closed=True))
