"""The inner features of Algorithm 2.3: nose, eyebrows, eyes and mouth.

* ``arc(P1..Pn)`` is a Catmull-Rom curve through the points, as cubics; eyebrows
  use Chaikin corner cutting instead.
* Lines taper (the nose, the upper lid): drawn as filled outlines. The nose's
  bridge and its right wing are one curve through 9.14, so the join is smooth.
* Eyebrow points: F = (x4.4a, y4.4a + H''eyebrow/1.3), G = (x4.4, y4.4 + H'eyebrow/1.3).
* Iris, pupil and catch-light are circles of four cubic arcs whose end points and
  handles are clamped between the two lid curves, so they stay inside the eye and
  vanish when it closes.
* Teeth (models whose style has ``teeth``): the upper row, under the upper inner
  lip, shown as the mouth opens (``teeth_depth``); a flat shape while it is nearly
  closed, so every frame has the same operations.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from functools import partial

import numpy as np

from ..contracts import Point
from ..model.facemodel import FaceModel
from .curves import Segment, corner_cut, flatten_cubic, through_bezier
from .painter import Painter
from .pens import Pen
from .strokes import circle_segments, draw_segments, tapered

#: Chaikin passes for eyebrows: fixed, so the vertex count never varies.
BROW_PASSES = 2
#: Samples per lid curve segment when clamping the iris inside the eye.
LID_SAMPLES = 24
#: Teeth show once the lips are this share of the mouth width apart, at most ``TEETH_MAX`` deep.
TEETH_FROM = 0.08
TEETH_MAX = 0.14
#: Widest point of a tapered line, as a multiple of its style's stroke width.
TAPER_WEIGHT = 1.5
#: Width left at the tips of a tapered line (share of its widest): blunt, like a brush's, never a
#: sub-pixel point that renderers would anti-alias each their own way.
TIP = 0.45
#: The upper lid's line, heavier than the eye's outline.
LID_WEIGHT = 2.4
#: The catch-light: radius and offset (up and towards the image's left) as shares of the iris radius.
GLINT_RADIUS = 0.3
GLINT_OFFSET = (-0.38, -0.42)


def arcs(pen: Pen, chain: Sequence[Sequence[Point]], *, closed: bool) -> None:
    """Chain arcs that share end points into one contour of cubics."""
    pen.move_to(chain[0][0])
    curve_to = pen.curve_to
    for arc in chain:
        for _, c1, c2, p in through_bezier(arc):
            curve_to(c1, c2, p)
    if closed:
        pen.close_path()


def polyline(pen: Pen, points: Sequence[Point], *, closed: bool) -> None:
    """A polygon or polyline; a closed one ends with an explicit segment back to its start."""
    pen.move_to(points[0])
    line_to = pen.line_to
    for p in points[1:]:
        line_to(p)
    if closed:
        pen.line_to(points[0])
        pen.close_path()


def line(painter: Painter, part: str, name: str, style_key: str, points: Sequence[Point], *,
         start: float = 0.0, end: float = 0.0, weight: float = TAPER_WEIGHT) -> None:
    """A tapered line through ``points``."""
    stroke(painter, part, name, style_key, through_bezier(points), start=start, end=end, weight=weight)


def stroke(painter: Painter, part: str, name: str, style_key: str, segments: Sequence[Segment], *,
           start: float = 0.0, end: float = 0.0, weight: float = TAPER_WEIGHT) -> None:
    """A tapered line along ``segments`` (an arc the caller has already made for another shape)."""
    width = painter.width(style_key) * weight
    painter.add_line(part, name, style_key, partial(tapered, segments=segments, width=width, start=start, end=end))


def nose(painter: Painter, pts: Mapping[str, Point], mid_y: float) -> None:
    p = pts
    c = ((p["9.13"][0] + p["9.14"][0]) / 2.0, (p["9.14"][1] + mid_y) / 2.0)
    (x4, y4), (x5, y5) = p["9.4"], p["9.5"]
    rise = y4 - p["9.14"][1]
    d = (x4 + (x5 - x4) / 6.0, y4 + (y5 - y4) / 6.0 - rise / 3.0)
    e = (x5 + (x4 - x5) / 6.0, y5 + (y4 - y5) / 6.0 - rise / 4.0)
    line(painter, "nose", "nose-bridge", "nose", (p["9.6"], c, p["9.14"], p["9.2"], p["9.4"]), start=TIP, end=TIP)
    line(painter, "nose", "nose-left-wing", "nose", (p["9.13"], p["9.1"], p["9.5"]), start=TIP, end=TIP)
    line(painter, "nose", "nose-bottom", "nose", (d, p["9.15"], e), start=TIP, end=TIP)


def eyebrows(painter: Painter, model: FaceModel, pts: Mapping[str, Point]) -> None:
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
        painter.add(part, f"{part}-outline", "brow", partial(polyline, points=outline, closed=True))


def eyes(painter: Painter, model: FaceModel, pts: Mapping[str, Point]) -> None:
    """Each eye's white, discs, outline and lid. A lid's arc is made once for the shapes that follow it
    (the white and the outline are one contour through both lids, as ``arcs`` would chain them), and
    both eyes' discs are clamped inside their lids together (:class:`LidBounds`)."""
    iris_r, pupil_r = model.parameters.iris_radius, model.parameters.pupil_radius
    sides = []
    for part, (outer, upper, inner, lower, pupil) in (
        ("right-eye", ("3.8", "3.2", "3.12", "3.4", "3.6")),
        ("left-eye", ("3.7", "3.1", "3.11", "3.3", "3.5")),
    ):
        top = through_bezier([pts[outer], pts[upper], pts[inner]])
        bottom = through_bezier([pts[inner], pts[lower], pts[outer]])
        (px, py), (gx, gy) = pts[pupil], GLINT_OFFSET
        discs = [(name, style_key, circle_segments(centre, radius)) for name, style_key, centre, radius in (
            ("iris", "iris", (px, py), iris_r),
            ("pupil", "pupil", (px, py), pupil_r),
            ("catchlight", "catchlight", (px + gx * iris_r, py + gy * iris_r), GLINT_RADIUS * iris_r),
        ) if painter.has(style_key)]
        sides.append((part, top, bottom, discs))
    # Every end point and handle of a disc pulled inside the lids (a curve stays in the hull of its
    # points); a style without discs has none to pull.
    corners = [[p for _, _, circle in discs for seg in circle for p in seg] for *_, discs in sides]
    inside = LidBounds([(top, bottom) for _, top, bottom, _ in sides]).clamp(corners) if corners[0] else corners
    for (part, top, bottom, discs), points in zip(sides, inside):
        outline = partial(draw_segments, segments=top + bottom, closed=True)
        painter.add(part, f"{part}-white", "eye", outline, stroke=False)
        start = 0
        for name, style_key, circle in discs:
            disc = [tuple(points[i : i + 4]) for i in range(start, start + 4 * len(circle), 4)]
            start += 4 * len(circle)
            painter.add(part, f"{part}-{name}", style_key, partial(draw_segments, segments=disc, closed=True),
                        stroke=False)
        painter.add(part, f"{part}-outline", "eye", outline, fill=False)
        stroke(painter, part, f"{part}-lid", "eye", top, start=TIP, end=TIP, weight=LID_WEIGHT)


class LidBounds:
    """Eye openings, each as two functions of x: its upper and its lower lid (each given as its arc's
    cubics, every lid with as many).

    The eyes are sampled and clamped together, as numpy's per-call cost is most of the work; every
    number is still computed point by point from its own eye's lids, as for one eye alone.
    """

    def __init__(self, eyes: Sequence[tuple[Sequence[Segment], Sequence[Segment]]]) -> None:
        lids = [lid for eye in eyes for lid in eye]
        if len({len(lid) for lid in lids}) != 1:
            raise ValueError("every lid must have as many segments")
        # (lid, segment, p0/c1/c2/p1, xy), read as a stream of numbers (numpy reads nested tuples slowly)
        segs = np.fromiter(itertools.chain.from_iterable(itertools.chain.from_iterable(
            itertools.chain.from_iterable(lids))), dtype=float)
        segs = segs.reshape(len(lids), len(lids[0]), 4, 2)
        samples = flatten_cubic(tuple(segs.reshape(-1, 4, 2).transpose(1, 0, 2)), LID_SAMPLES)
        # Each lid's start, then its samples segment after segment, ordered by x.
        pts = np.concatenate([segs[:, 0, :1], samples.reshape(len(lids), -1, 2)], axis=1)
        rows, order = np.arange(len(lids))[:, None], np.argsort(pts[..., 0], axis=1, kind="stable")
        self._x, self._y = pts[rows, order, 0], pts[rows, order, 1]
        both = self._x.reshape(len(eyes), -1)  # an eye's upper lid's x, then its lower lid's
        self._lo = np.array([float(row.min()) for row in both])
        self._hi = np.array([float(row.max()) for row in both])

    def clamp(self, points: Sequence[Sequence[Point]]) -> list[list[Point]]:
        """Each eye's ``points`` pulled inside its lids (as many points for every eye)."""
        p = np.fromiter(itertools.chain.from_iterable(itertools.chain.from_iterable(points)), dtype=float)
        p = p.reshape(len(points), -1, 2)  # (eye, point, xy)
        x = np.minimum(np.maximum(p[..., 0], self._lo[:, None]), self._hi[:, None])
        y_up, y_down = np.empty_like(x), np.empty_like(x)
        for eye, row in enumerate(x):  # one eye's points against one lid at a time, as np.interp takes them
            y_up[eye] = np.interp(row, self._x[2 * eye], self._y[2 * eye])
            y_down[eye] = np.interp(row, self._x[2 * eye + 1], self._y[2 * eye + 1])
        y = np.minimum(np.maximum(p[..., 1], np.minimum(y_up, y_down)), np.maximum(y_up, y_down))
        return [list(zip(xs, ys)) for xs, ys in zip(x.tolist(), y.tolist())]


def teeth_depth(pts: Mapping[str, Point]) -> float:
    """How far the upper teeth show below the upper inner lip: none until the lips are
    ``TEETH_FROM`` of the mouth width apart, then half the further opening, at most
    ``TEETH_MAX`` of the width (a cartoon's upper row; the lower teeth stay behind the lip)."""
    width = max(pts["8.3"][0] - pts["8.4"][0], 1e-9)
    gap = pts["2.3"][1] - pts["2.2"][1]
    return min(max(0.5 * (gap - TEETH_FROM * width), 0.0), TEETH_MAX * width)


def mouth(painter: Painter, pts: Mapping[str, Point]) -> None:
    """Inside, teeth and lips; each lip line's arc is made once for the shapes that share it."""
    p = pts
    outer_upper = through_bezier([p["8.4"], p["8.9"], p["8.1"]]) + through_bezier([p["8.1"], p["8.10"], p["8.3"]])
    inner_upper = through_bezier([p["8.3"], p["2.2"], p["8.4"]])
    inner_lower = through_bezier([p["8.4"], p["2.3"], p["8.3"]])
    outer_lower = through_bezier([p["8.3"], p["8.2"], p["8.4"]])
    painter.add("mouth", "mouth-inside", "mouth", partial(draw_segments, segments=inner_upper + inner_lower,
                                                          closed=True), stroke=False)
    if painter.has("teeth"):  # always drawn, flat while the mouth is nearly closed: topology stays constant
        edge = (p["2.2"][0], p["2.2"][1] + teeth_depth(p))
        painter.add("mouth", "teeth", "teeth", partial(draw_segments, segments=inner_upper + through_bezier(
            [p["8.4"], edge, p["8.3"]]), closed=True), stroke=False)
    painter.add("mouth", "lower-lip", "lips", partial(draw_segments, segments=inner_lower + outer_lower, closed=True))
    painter.add("mouth", "upper-lip", "lips", partial(draw_segments, segments=outer_upper + inner_upper, closed=True))
