"""Curve schemes of the seed: smooth arcs through points, and corner cutting.

Both produce a number of vertices that depends only on the number of input
points (and passes), never on the coordinates: animation morphs vertex by
vertex, so the topology must be the same in every frame.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..contracts import Point

Segment = tuple[Point, Point, Point, Point]  # p0, c1, c2, p1 of one cubic Bezier


def through_bezier(points: Sequence[Point], *, closed: bool = False) -> list[Segment]:
    """The seed's ``arc(P1..Pn)``: a uniform Catmull-Rom spline through the points, as cubics.

    Uniform Catmull-Rom is C1 at every interior point (both sides share the
    tangent ``(P[i+1] - P[i-1]) / 2``). Open ends take a phantom point by
    quadratic extrapolation, so a three-point arc bends like a parabola
    instead of pointing straight at its middle point.
    """
    p = np.asarray(points, dtype=float)
    n = len(p)
    if n < 2:
        raise ValueError("an arc needs at least two points")
    if closed:
        ext = np.vstack([p[-1], p, p[0], p[1]])
    else:
        if n == 2:
            before, after = 2 * p[0] - p[1], 2 * p[1] - p[0]
        else:
            before = 3 * p[0] - 3 * p[1] + p[2]
            after = 3 * p[-1] - 3 * p[-2] + p[-3]
        ext = np.vstack([before, p, after])
    count = n if closed else n - 1
    segments: list[Segment] = []
    for i in range(count):
        q0, q1, q2, q3 = ext[i], ext[i + 1], ext[i + 2], ext[i + 3]
        c1 = q1 + (q2 - q0) / 6.0
        c2 = q2 - (q3 - q1) / 6.0
        segments.append((_t(q1), _t(c1), _t(c2), _t(q2)))
    return segments


def corner_cut(points: Sequence[Point], passes: int, *, closed: bool = False) -> list[Point]:
    """Chaikin subdivision: each pass replaces every edge by its 1/4 and 3/4 points.

    Closed polygons double their vertex count per pass and converge to the
    uniform quadratic B-spline of the polygon. Open polylines keep both end
    points (n points become 2n), so an eyebrow keeps its tips.
    """
    p = np.asarray(points, dtype=float)
    if len(p) < 2:
        raise ValueError("corner cutting needs at least two points")
    for _ in range(passes):
        nxt = np.roll(p, -1, axis=0) if closed else p[1:]
        cur = p if closed else p[:-1]
        q = 0.75 * cur + 0.25 * nxt
        r = 0.25 * cur + 0.75 * nxt
        cut = np.empty((2 * len(cur), 2))
        cut[0::2], cut[1::2] = q, r
        p = cut if closed else np.vstack([p[:1], cut, p[-1:]])
    return [_t(v) for v in p]


def cubic_point(seg: Segment, t: np.ndarray | float) -> np.ndarray:
    """Points on a cubic Bezier at parameter(s) t."""
    t = np.asarray(t, dtype=float)[..., None]
    p0, c1, c2, p1 = (np.asarray(v, dtype=float) for v in seg)
    u = 1.0 - t
    return u**3 * p0 + 3 * u * u * t * c1 + 3 * u * t * t * c2 + t**3 * p1


def flatten_cubic(seg: Segment, steps: int) -> np.ndarray:
    """``steps`` points along the cubic, excluding its start (so contours chain without repeats)."""
    return cubic_point(seg, np.linspace(0.0, 1.0, steps + 1)[1:])


def _t(v: np.ndarray) -> Point:
    return (float(v[0]), float(v[1]))
