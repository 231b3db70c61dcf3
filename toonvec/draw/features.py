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

from collections.abc import Mapping, Sequence
from functools import partial

import numpy as np

from ..contracts import Point
from ..model.facemodel import FaceModel
from .curves import corner_cut, flatten_cubic, through_bezier
from .painter import Painter
from .pens import Pen
from .strokes import circle_segments, clamped, draw_segments, tapered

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
    for arc in chain:
        for _, c1, c2, p in through_bezier(arc):
            pen.curve_to(c1, c2, p)
    if closed:
        pen.close_path()


def polyline(pen: Pen, points: Sequence[Point], *, closed: bool) -> None:
    """A polygon or polyline; a closed one ends with an explicit segment back to its start."""
    pen.move_to(points[0])
    for p in points[1:]:
        pen.line_to(p)
    if closed:
        pen.line_to(points[0])
        pen.close_path()


def line(painter: Painter, part: str, name: str, style_key: str, points: Sequence[Point], *,
         start: float = 0.0, end: float = 0.0, weight: float = TAPER_WEIGHT) -> None:
    """A tapered line through ``points``."""
    width = painter.width(style_key) * weight
    painter.add_line(part, name, style_key,
                     partial(tapered, segments=through_bezier(points), width=width, start=start, end=end))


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
    iris_r, pupil_r = model.parameters.iris_radius, model.parameters.pupil_radius
    for part, (outer, upper, inner, lower, pupil) in (
        ("right-eye", ("3.8", "3.2", "3.12", "3.4", "3.6")),
        ("left-eye", ("3.7", "3.1", "3.11", "3.3", "3.5")),
    ):
        top = [pts[outer], pts[upper], pts[inner]]
        bottom = [pts[inner], pts[lower], pts[outer]]
        lids = LidBounds(top, bottom)
        (px, py), (gx, gy) = pts[pupil], GLINT_OFFSET
        outline = partial(arcs, chain=[top, bottom], closed=True)
        painter.add(part, f"{part}-white", "eye", outline, stroke=False)
        for name, style_key, centre, radius in (
            ("iris", "iris", (px, py), iris_r),
            ("pupil", "pupil", (px, py), pupil_r),
            ("catchlight", "catchlight", (px + gx * iris_r, py + gy * iris_r), GLINT_RADIUS * iris_r),
        ):
            if painter.has(style_key):
                disc = clamped(circle_segments(centre, radius), lids.clamp)
                painter.add(part, f"{part}-{name}", style_key, partial(draw_segments, segments=disc, closed=True),
                            stroke=False)
        painter.add(part, f"{part}-outline", "eye", outline, fill=False)
        line(painter, part, f"{part}-lid", "eye", top, start=TIP, end=TIP, weight=LID_WEIGHT)


class LidBounds:
    """The eye opening as two functions of x: the upper and the lower lid."""

    def __init__(self, top: Sequence[Point], bottom: Sequence[Point]) -> None:
        self._upper = self._sampled(top)
        self._lower = self._sampled(bottom)
        xs = np.concatenate([self._upper[0], self._lower[0]])
        self._x_range = (float(xs.min()), float(xs.max()))

    @staticmethod
    def _sampled(arc: Sequence[Point]) -> tuple[np.ndarray, np.ndarray]:
        segs = np.asarray(through_bezier(arc))  # (segment, p0/c1/c2/p1, xy): every segment sampled at once
        pts = np.vstack([segs[0, 0][None], flatten_cubic(tuple(segs.transpose(1, 0, 2)), LID_SAMPLES).reshape(-1, 2)])
        order = np.argsort(pts[:, 0], kind="stable")
        return pts[order, 0], pts[order, 1]

    def clamp(self, points: Sequence[Point]) -> list[Point]:
        """``points`` pulled inside the lids."""
        lo, hi = self._x_range
        p = np.asarray(points, dtype=float)
        x = np.minimum(np.maximum(p[:, 0], lo), hi)
        y_up = np.interp(x, *self._upper)
        y_down = np.interp(x, *self._lower)
        y = np.minimum(np.maximum(p[:, 1], np.minimum(y_up, y_down)), np.maximum(y_up, y_down))
        return list(zip(x.tolist(), y.tolist()))


def teeth_depth(pts: Mapping[str, Point]) -> float:
    """How far the upper teeth show below the upper inner lip: none until the lips are
    ``TEETH_FROM`` of the mouth width apart, then half the further opening, at most
    ``TEETH_MAX`` of the width (a cartoon's upper row; the lower teeth stay behind the lip)."""
    width = max(pts["8.3"][0] - pts["8.4"][0], 1e-9)
    gap = pts["2.3"][1] - pts["2.2"][1]
    return min(max(0.5 * (gap - TEETH_FROM * width), 0.0), TEETH_MAX * width)


def mouth(painter: Painter, pts: Mapping[str, Point]) -> None:
    p = pts
    outer_upper = [[p["8.4"], p["8.9"], p["8.1"]], [p["8.1"], p["8.10"], p["8.3"]]]
    inner_upper = [p["8.3"], p["2.2"], p["8.4"]]
    inner_lower = [p["8.4"], p["2.3"], p["8.3"]]
    outer_lower = [p["8.3"], p["8.2"], p["8.4"]]
    painter.add("mouth", "mouth-inside", "mouth", partial(arcs, chain=[inner_upper, inner_lower], closed=True),
                stroke=False)
    if painter.has("teeth"):  # always drawn, flat while the mouth is nearly closed: topology stays constant
        edge = (p["2.2"][0], p["2.2"][1] + teeth_depth(p))
        painter.add("mouth", "teeth", "teeth", partial(arcs, chain=[inner_upper, [p["8.4"], edge, p["8.3"]]],
                                                        closed=True), stroke=False)
    painter.add("mouth", "lower-lip", "lips", partial(arcs, chain=[inner_lower, outer_lower], closed=True))
    painter.add("mouth", "upper-lip", "lips", partial(arcs, chain=[*outer_upper, inner_upper], closed=True))
