"""The drawer's faster paths, each held to the plain computation it replaced, number for number.

The recording pen makes its operations without the constructor's checks, the Bezier weights and
the taper profiles are made once and kept, both eyes are sampled and clamped together, and a
tapered line makes only the offset points it draws: none of it may change a single bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from poses import eyes_closed_mouth_open

from toonvec.contracts import PathOp, Pose
from toonvec.draw import draw_face
from toonvec.draw.curves import bernstein, cubic_point, flatten_cubic, through_bezier
from toonvec.draw.features import LID_SAMPLES, LidBounds
from toonvec.draw.pens import RecordingPen
from toonvec.draw.strokes import circle_segments, taper_profile, tapered
from toonvec.geometry import Affine
from toonvec.model import load_model


def _poses(model):
    yield Pose(model.points)
    yield Pose(model.points, turn=8, roll=5)
    yield eyes_closed_mouth_open(model, turn=-30, gape=60)


@pytest.mark.parametrize("name", ["male", "female", "child"])
def test_recorded_operations_are_what_the_constructor_makes(name: str) -> None:
    model = load_model(name)
    for pose in _poses(model):
        for shape in draw_face(model, pose, size=300).shapes:
            for op in shape.path:
                assert type(op) is PathOp
                assert op == PathOp(op.op, op.points)  # the constructor's checks pass, and it is equal
                assert all(type(v) is float for p in op.points for v in p)


def test_the_kept_bezier_weights_give_cubic_points_exactly() -> None:
    rng = np.random.default_rng(3)
    for steps in (1, 5, LID_SAMPLES):
        segments = rng.normal(scale=100.0, size=(4, 7, 2))  # p0/c1/c2/p1 of seven segments
        expected = cubic_point(tuple(segments), np.linspace(0.0, 1.0, steps + 1)[1:])
        assert np.array_equal(flatten_cubic(tuple(segments), steps), expected)
        one = tuple(tuple(v) for v in segments[:, 0])
        assert np.array_equal(flatten_cubic(one, steps), cubic_point(one, np.linspace(0.0, 1.0, steps + 1)[1:]))
    with pytest.raises(ValueError):
        bernstein(LID_SAMPLES)[0][0, 0] = 2.0  # kept weights cannot be spoiled by a caller


def test_a_kept_taper_profile_is_the_one_computed() -> None:
    for count, start, end in ((1, 0.0, 0.0), (6, 0.45, 0.45), (11, 0.0, 0.7)):
        shares = [i / count for i in range(count + 1)]
        computed = [max(math.sin(math.pi * s) ** 0.6, start * (1.0 - s) + end * s) for s in shares]
        assert taper_profile(count, start=start, end=end) == tuple(computed)
        assert taper_profile(count, start=start, end=end) is taper_profile(count, start=start, end=end)


def _plain_tapered(segments, width, start, end):
    """The outline as first written: every offset point of both sides made, then drawn."""
    def normal(p0, c1, c2, p1, at):
        a, b = (p0, c1) if at == 0 else (c2, p1)
        dx, dy = b[0] - a[0], b[1] - a[1]
        if math.hypot(dx, dy) < 1e-9:
            dx, dy = p1[0] - p0[0], p1[1] - p0[1]
        length = math.hypot(dx, dy)
        return (0.0, 0.0) if length < 1e-9 else (-dy / length, dx / length)

    def off(p, n, d):
        return (p[0] + n[0] * d, p[1] + n[1] * d)

    half = [0.5 * width * s for s in taper_profile(len(segments), start=start, end=end)]
    left, right = [], []
    for i, (p0, c1, c2, p1) in enumerate(segments):
        n0, n1, h0, h1 = normal(p0, c1, c2, p1, 0), normal(p0, c1, c2, p1, 1), half[i], half[i + 1]
        left.append((off(p0, n0, h0), off(c1, n0, h0), off(c2, n1, h1), off(p1, n1, h1)))
        right.append((off(p1, n1, -h1), off(c2, n1, -h1), off(c1, n0, -h0), off(p0, n0, -h0)))
    pen = RecordingPen()
    pen.move_to(left[0][0])
    for _, c1, c2, p in left:
        pen.curve_to(c1, c2, p)
    pen.line_to(right[-1][0])
    for _, c1, c2, p in reversed(right):
        pen.curve_to(c1, c2, p)
    pen.close_path()
    return pen.recording()


def test_a_tapered_line_is_the_plain_outline() -> None:
    rng = np.random.default_rng(5)
    for count in (1, 2, 5, 11):
        points = [tuple(p) for p in rng.normal(scale=50.0, size=(count + 1, 2)).tolist()]
        segments = through_bezier(points)
        segments[0] = (segments[0][0], segments[0][0], *segments[0][2:])  # a handle on its end point
        pen = RecordingPen()
        tapered(pen, segments, 3.5, start=0.45, end=0.2)
        assert pen.recording() == _plain_tapered(segments, 3.5, 0.45, 0.2)


def _eye(rng):
    outer, inner = rng.normal([100.0, 200.0], 3.0), rng.normal([160.0, 200.0], 3.0)
    upper, lower = rng.normal([130.0, 185.0], 4.0), rng.normal([130.0, 212.0], 4.0)
    top = through_bezier([tuple(outer), tuple(upper), tuple(inner)])
    bottom = through_bezier([tuple(inner), tuple(lower), tuple(outer)])
    discs = [p for r in (9.0, 4.0, 2.5) for seg in circle_segments(tuple(rng.normal([130.0, 198.0], 6.0)), r)
             for p in seg]
    return (top, bottom), discs


def test_eyes_clamped_together_are_each_eye_alone() -> None:
    rng = np.random.default_rng(7)
    for _ in range(20):
        (right, right_discs), (left, left_discs) = _eye(rng), _eye(rng)
        together = LidBounds([right, left]).clamp([right_discs, left_discs])
        alone = [LidBounds([right]).clamp([right_discs])[0], LidBounds([left]).clamp([left_discs])[0]]
        assert together == alone
        # and one eye alone is the plain clamp: sampled lids sorted by x, points pulled between them
        top, bottom = right
        lids = []
        for arc in (top, bottom):
            segs = np.asarray(arc)
            pts = np.vstack([segs[0, 0][None],
                             cubic_point(tuple(segs.transpose(1, 0, 2)),
                                         np.linspace(0.0, 1.0, LID_SAMPLES + 1)[1:]).reshape(-1, 2)])
            order = np.argsort(pts[:, 0], kind="stable")
            lids.append((pts[order, 0], pts[order, 1]))
        xs = np.concatenate([lids[0][0], lids[1][0]])
        p = np.asarray(right_discs)
        x = np.minimum(np.maximum(p[:, 0], float(xs.min())), float(xs.max()))
        y_up, y_down = np.interp(x, *lids[0]), np.interp(x, *lids[1])
        y = np.minimum(np.maximum(p[:, 1], np.minimum(y_up, y_down)), np.maximum(y_up, y_down))
        assert alone[0] == list(zip(x.tolist(), y.tolist()))


def test_the_recording_pen_maps_like_a_transform() -> None:
    t = Affine.rotation(17.0, (3.0, 4.0)).then(Affine.scale(1.7))
    pen, plain = RecordingPen(t), RecordingPen()
    for p in ((1.0, 2.0), (-0.0, 5.5), (7, 8)):
        pen.move_to(p), pen.line_to(p), pen.curve_to(p, p, p)
        q = t.apply(p)
        plain.move_to(q), plain.line_to(q), plain.curve_to(q, q, q)
    pen.close_path(), plain.close_path()
    assert pen.recording() == plain.recording()
