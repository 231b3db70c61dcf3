"""Line work a designer draws: circles as cubic arcs, and strokes that taper.

No player has a variable-width stroke, so a tapered line is drawn as the
filled outline between its two offset curves. Each cubic of the centre line
gives one cubic on either side, its end points and handles moved along the
normals at its ends (Tiller and Hanson's offset, exact enough for lines a few
pixels wide), so the outline has as many segments in every frame as the line.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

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


def clamped(segments: Sequence[Segment], clamp: Callable[[Sequence[Point]], list[Point]]) -> list[Segment]:
    """Every end point and handle passed through ``clamp`` (a curve stays in the hull of its points).

    ``clamp`` takes all the points at once (one vectorised call instead of one per point).
    """
    flat = clamp([p for seg in segments for p in seg])
    return [tuple(flat[i : i + 4]) for i in range(0, len(flat), 4)]  # type: ignore[misc]


def draw_segments(pen: Pen, segments: Sequence[Segment], *, closed: bool) -> None:
    pen.move_to(segments[0][0])
    for _, c1, c2, p in segments:
        pen.curve_to(c1, c2, p)
    if closed:
        pen.close_path()


def taper_profile(count: int, *, start: float = 0.0, end: float = 0.0) -> list[float]:
    """Width shares at the ``count + 1`` joints of a line: thin ends, full in the middle.

    ``start`` and ``end`` are the shares left at the two tips (0 draws a point).
    """
    out = []
    for i in range(count + 1):
        s = i / count
        body = math.sin(math.pi * s) ** 0.6
        tip = start * (1.0 - s) + end * s
        out.append(max(body, tip))
    return out


def tapered(pen: Pen, segments: Sequence[Segment], width: float, *, start: float = 0.0, end: float = 0.0) -> None:
    """The filled outline of the line ``segments``, ``width`` wide at its widest."""
    shares = taper_profile(len(segments), start=start, end=end)
    half = [0.5 * width * s for s in shares]
    left: list[Segment] = []
    right: list[Segment] = []
    for i, (p0, c1, c2, p1) in enumerate(segments):
        n0, n1 = _normal(p0, c1, c2, p1, 0), _normal(p0, c1, c2, p1, 1)
        h0, h1 = half[i], half[i + 1]
        left.append((_off(p0, n0, h0), _off(c1, n0, h0), _off(c2, n1, h1), _off(p1, n1, h1)))
        right.append((_off(p1, n1, -h1), _off(c2, n1, -h1), _off(c1, n0, -h0), _off(p0, n0, -h0)))
    pen.move_to(left[0][0])
    for _, c1, c2, p in left:
        pen.curve_to(c1, c2, p)
    pen.line_to(right[-1][0])  # across the tip (no length when it tapers to a point)
    for _, c1, c2, p in reversed(right):
        pen.curve_to(c1, c2, p)
    pen.close_path()


def _normal(p0: Point, c1: Point, c2: Point, p1: Point, end: int) -> Point:
    """Unit normal (left of the direction of travel) at one end of a cubic."""
    a, b = (p0, c1) if end == 0 else (c2, p1)
    dx, dy = b[0] - a[0], b[1] - a[1]
    if math.hypot(dx, dy) < 1e-9:  # a handle on its end point: use the chord
        dx, dy = p1[0] - p0[0], p1[1] - p0[1]
    length = math.hypot(dx, dy)
    if length < 1e-9:
        return (0.0, 0.0)
    return (-dy / length, dx / length)


def _off(p: Point, normal: Point, distance: float) -> Point:
    return (p[0] + normal[0] * distance, p[1] + normal[1] * distance)
