"""Curve schemes of the seed: smooth arcs through points, and corner cutting.

Both produce a number of vertices that depends only on the number of input
points (and passes), never on the coordinates: animation morphs vertex by
vertex, so the topology must be the same in every frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache

import numpy as np

from ..contracts import Point

Segment = tuple[Point, Point, Point, Point]  # p0, c1, c2, p1 of one cubic Bezier


def through_bezier(points: Sequence[Point], *, closed: bool = False) -> list[Segment]:
    """The seed's ``arc(P1..Pn)``: a uniform Catmull-Rom spline through the points, as cubics.

    Uniform Catmull-Rom is C1 at every interior point (both sides share the
    tangent ``(P[i+1] - P[i-1]) / 2``). Open ends take a phantom point by
    quadratic extrapolation, so a three-point arc bends like a parabola
    instead of pointing straight at its middle point. Plain float arithmetic:
    the arcs are a handful of points each, where numpy's per-call cost is most
    of the work (every frame draws a few hundred of them).
    """
    p = [(float(x), float(y)) for x, y in points]
    n = len(p)
    if n < 2:
        raise ValueError("an arc needs at least two points")
    if closed:
        ext = [p[-1], *p, p[0], p[1]]
    else:
        (x0, y0), (x1, y1) = p[0], p[1]
        (xa, ya), (xb, yb) = p[-1], p[-2]
        if n == 2:
            before, after = (2 * x0 - x1, 2 * y0 - y1), (2 * x1 - x0, 2 * y1 - y0)
        else:
            (x2, y2), (xc, yc) = p[2], p[-3]
            before = (3 * x0 - 3 * x1 + x2, 3 * y0 - 3 * y1 + y2)
            after = (3 * xa - 3 * xb + xc, 3 * ya - 3 * yb + yc)
        ext = [before, *p, after]
    return [((bx, by), (bx + (cx - ax) / 6.0, by + (cy - ay) / 6.0), (cx - (dx - bx) / 6.0, cy - (dy - by) / 6.0),
             (cx, cy)) for (ax, ay), (bx, by), (cx, cy), (dx, dy) in zip(ext, ext[1:], ext[2:], ext[3:])]


def corner_cut(points: Sequence[Point], passes: int, *, closed: bool = False) -> list[Point]:
    """Chaikin subdivision: each pass replaces every edge by its 1/4 and 3/4 points.

    Closed polygons double their vertex count per pass and converge to the
    uniform quadratic B-spline of the polygon. Open polylines keep both end
    points (n points become 2n), so an eyebrow keeps its tips.
    """
    p = [(float(x), float(y)) for x, y in points]
    if len(p) < 2:
        raise ValueError("corner cutting needs at least two points")
    for _ in range(passes):
        edges = zip(p, p[1:] + p[:1]) if closed else zip(p, p[1:])
        cut = [v for (ax, ay), (bx, by) in edges
               for v in ((0.75 * ax + 0.25 * bx, 0.75 * ay + 0.25 * by), (0.25 * ax + 0.75 * bx, 0.25 * ay + 0.75 * by))]
        p = cut if closed else [p[0], *cut, p[-1]]
    return p


def cubic_point(seg: Segment, t: np.ndarray | float) -> np.ndarray:
    """Points on a cubic Bezier at parameter(s) t; given many segments (each of ``seg``'s four points
    an (S, 2) array), the points of each: (S, len(t), 2)."""
    t = np.asarray(t, dtype=float)[..., None]
    p0, c1, c2, p1 = (np.asarray(v, dtype=float) for v in seg)
    if p0.ndim > 1:
        p0, c1, c2, p1 = (v[:, None, :] for v in (p0, c1, c2, p1))
    u = 1.0 - t
    return u**3 * p0 + 3 * u * u * t * c1 + 3 * u * t * t * c2 + t**3 * p1


def flatten_cubic(seg: Segment, steps: int) -> np.ndarray:
    """``steps`` points along the cubic, excluding its start (so contours chain without repeats).

    :func:`cubic_point`'s sum, term for term, with its Bernstein weights made once per ``steps``
    (:func:`bernstein`): the same numbers, without remaking ``linspace`` and the powers at every call.
    """
    b0, b1, b2, b3 = bernstein(steps)
    p0, c1, c2, p1 = (np.asarray(v, dtype=float) for v in seg)
    if p0.ndim > 1:
        p0, c1, c2, p1 = (v[:, None, :] for v in (p0, c1, c2, p1))
    return b0 * p0 + b1 * c1 + b2 * c2 + b3 * p1


@cache
def bernstein(steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The four cubic weights (each (steps, 1), read-only) at ``steps`` parameters past 0, up to 1,
    computed as :func:`cubic_point` computes them (so its products come out the same)."""
    t = np.linspace(0.0, 1.0, steps + 1)[1:][..., None]
    u = 1.0 - t
    weights = (u**3, 3 * u * u * t, 3 * u * t * t, t**3)
    for w in weights:
        w.flags.writeable = False
    return weights
