"""Line work a designer draws: circles as cubic arcs, and strokes that taper.

No player has a variable-width stroke, so a tapered line is drawn as the
filled outline between its two offset curves. Each cubic of the centre line
gives one cubic on either side, its end points and handles moved along the
normals at its ends (Tiller and Hanson's offset, exact enough for lines a few
pixels wide), so the outline has as many segments in every frame as the line.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache

from ..contracts import Point
from .curves import Segment
from .pens import Pen

#: Handle length of a quarter circle drawn as one cubic, as a share of the radius
#: (4/3 tan(pi/8): the midpoint of the arc then lies on the circle).
KAPPA = 4.0 / 3.0 * math.tan(math.pi / 8.0)


def circle_segments(centre: Point, radius: float) -> list[Segment]:
    """A circle as four cubic arcs, clockwise on screen from its rightmost point."""
    cx, cy = centre
    k = KAPPA * radius
    right, bottom, left, top = (cx + radius, cy), (cx, cy + radius), (cx - radius, cy), (cx, cy - radius)
    return [
        (right, (cx + radius, cy + k), (cx + k, cy + radius), bottom),
        (bottom, (cx - k, cy + radius), (cx - radius, cy + k), left),
        (left, (cx - radius, cy - k), (cx - k, cy - radius), top),
        (top, (cx + k, cy - radius), (cx + radius, cy - k), right),
    ]


def draw_segments(pen: Pen, segments: Sequence[Segment], *, closed: bool) -> None:
    pen.move_to(segments[0][0])
    curve_to = pen.curve_to
    for _, c1, c2, p in segments:
        curve_to(c1, c2, p)
    if closed:
        pen.close_path()


@cache
def taper_profile(count: int, *, start: float = 0.0, end: float = 0.0) -> tuple[float, ...]:
    """Width shares at the ``count + 1`` joints of a line: thin ends, full in the middle.

    ``start`` and ``end`` are the shares left at the two tips (0 draws a point). Kept once made:
    every frame draws the same few lines (a face's lines have fixed segment counts and tips).
    """
    out = []
    for i in range(count + 1):
        s = i / count
        body = math.sin(math.pi * s) ** 0.6
        tip = start * (1.0 - s) + end * s
        out.append(max(body, tip))
    return tuple(out)


def tapered(pen: Pen, segments: Sequence[Segment], width: float, *, start: float = 0.0, end: float = 0.0) -> None:
    """The filled outline of the line ``segments``, ``width`` wide at its widest.

    Down the left side (each point moved along its end's normal by the half width), straight
    across the tip, back up the right side (moved the other way). Only the points the pen is given
    are made, each as ``point + normal * distance``.
    """
    shares = taper_profile(len(segments), start=start, end=end)
    half = [0.5 * width * s for s in shares]
    normals = [(_normal(p0, c1, c2, p1, 0), _normal(p0, c1, c2, p1, 1)) for p0, c1, c2, p1 in segments]
    curve_to = pen.curve_to
    (x, y), ((nx, ny), _) = segments[0][0], normals[0]
    pen.move_to((x + nx * half[0], y + ny * half[0]))
    for i, ((_, (x1, y1), (x2, y2), (x, y)), ((ax, ay), (bx, by))) in enumerate(zip(segments, normals)):
        h0, h1 = half[i], half[i + 1]
        curve_to((x1 + ax * h0, y1 + ay * h0), (x2 + bx * h1, y2 + by * h1), (x + bx * h1, y + by * h1))
    h = -half[-1]
    pen.line_to((x + bx * h, y + by * h))  # across the tip (no length when it tapers to a point)
    for i in range(len(segments) - 1, -1, -1):
        ((x0, y0), (x1, y1), (x2, y2), _), ((ax, ay), (bx, by)) = segments[i], normals[i]
        h0, h1 = -half[i], -half[i + 1]
        curve_to((x2 + bx * h1, y2 + by * h1), (x1 + ax * h0, y1 + ay * h0), (x0 + ax * h0, y0 + ay * h0))
    pen.close_path()


def _normal(p0: Point, c1: Point, c2: Point, p1: Point, end: int) -> Point:
    """Unit normal (left of the direction of travel) at one end of a cubic."""
    a, b = (p0, c1) if end == 0 else (c2, p1)
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dx, dy)
    if length < 1e-9:  # a handle on its end point: use the chord
        dx, dy = p1[0] - p0[0], p1[1] - p0[1]
        length = math.hypot(dx, dy)
    if length < 1e-9:
        return (0.0, 0.0)
    return (-dy / length, dx / length)
