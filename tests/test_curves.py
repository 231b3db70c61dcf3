"""Curve schemes: arcs pass through their points smoothly; corner cutting converges."""

from __future__ import annotations

import math

import numpy as np
import pytest

from toonvec.draw.curves import corner_cut, cubic_point, through_bezier


def _random_points(rng: np.random.Generator, n: int) -> list[tuple[float, float]]:
    # Points along a wobbly path, so segments have distinct lengths and turns.
    xs = np.cumsum(rng.uniform(10, 40, n))
    ys = rng.uniform(-30, 30, n)
    return [(float(x), float(y)) for x, y in zip(xs, ys)]


@pytest.mark.parametrize(("n", "closed"), [(2, False), (3, False), (5, False), (9, False), (3, True), (4, True), (9, True)])
def test_arcs_pass_through_every_point(n: int, closed: bool) -> None:
    pts = _random_points(np.random.default_rng(n), n)
    segs = through_bezier(pts, closed=closed)
    assert len(segs) == (n if closed else n - 1)
    starts = [s[0] for s in segs]
    assert np.allclose(starts, pts if closed else pts[:-1])
    ends = [s[3] for s in segs]
    expected_ends = pts[1:] + (pts[:1] if closed else [])
    assert np.allclose(ends, expected_ends)


@pytest.mark.parametrize("closed", [False, True])
def test_arcs_are_c1_at_interior_points(closed: bool) -> None:
    pts = _random_points(np.random.default_rng(7), 6)
    segs = through_bezier(pts, closed=closed)
    pairs = list(zip(segs, segs[1:] + (segs[:1] if closed else [])))
    for left, right in pairs:
        d_in = 3 * (np.asarray(left[3]) - np.asarray(left[2]))  # derivative at the end of the left segment
        d_out = 3 * (np.asarray(right[1]) - np.asarray(right[0]))  # derivative at the start of the right one
        assert np.allclose(d_in, d_out, atol=1e-9)
        assert np.linalg.norm(d_in) > 0


def test_arc_vertex_count_depends_only_on_point_count() -> None:
    rng = np.random.default_rng(3)
    counts = {len(through_bezier(_random_points(rng, 5))) for _ in range(20)}
    degenerate = through_bezier([(1.0, 1.0)] * 5)  # all points equal: still four segments
    assert counts == {4} and len(degenerate) == 4


def test_three_point_arc_bends_like_a_parabola() -> None:
    # Through (-1,0), (0,1), (1,0): the curve stays close to the parabola y = 1 - x^2.
    segs = through_bezier([(-1.0, 0.0), (0.0, 1.0), (1.0, 0.0)])
    for seg in segs:
        for p in cubic_point(seg, np.linspace(0, 1, 11)):
            assert abs(p[1] - (1 - p[0] ** 2)) < 0.06


def _quadratic_bspline(poly: np.ndarray, samples: int = 200) -> np.ndarray:
    """The closed uniform quadratic B-spline of a polygon, densely sampled."""
    out = []
    n = len(poly)
    for i in range(n):
        p0, p1, p2 = poly[i - 1], poly[i], poly[(i + 1) % n]
        for t in np.linspace(0, 1, samples, endpoint=False):
            out.append(0.5 * (1 - t) ** 2 * p0 + (0.5 + t - t * t) * p1 + 0.5 * t * t * p2)
    return np.asarray(out)


def _densify(poly: np.ndarray, per_edge: int = 8) -> np.ndarray:
    """Points along every edge of a closed polygon, so distances are to edges, not vertices."""
    nxt = np.roll(poly, -1, axis=0)
    t = np.linspace(0, 1, per_edge, endpoint=False)[None, :, None]
    return (poly[:, None, :] * (1 - t) + nxt[:, None, :] * t).reshape(-1, 2)


def _hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def test_corner_cutting_converges_to_the_quadratic_bspline() -> None:
    poly = np.array([(0, 0), (100, 10), (120, 80), (40, 120), (-20, 60)], dtype=float)
    spline = _quadratic_bspline(poly)
    distances = [_hausdorff(_densify(np.asarray(corner_cut(poly, k, closed=True))), spline) for k in range(1, 6)]
    assert all(b < a for a, b in zip(distances, distances[1:])), distances
    assert distances[-1] < 0.5  # within half a unit after five passes


def test_corner_cutting_counts_are_fixed_and_ends_kept() -> None:
    rng = np.random.default_rng(11)
    for _ in range(10):
        pts = _random_points(rng, 4)
        for passes in range(4):
            cut = corner_cut(pts, passes)
            assert len(cut) == 4 * 2**passes
            assert cut[0] == pts[0] and cut[-1] == pts[-1]
            assert len(corner_cut(pts, passes, closed=True)) == 4 * 2**passes
    assert math.isclose(corner_cut([(0, 0), (4, 0)], 1)[1][0], 1.0)
