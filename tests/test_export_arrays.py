"""The export side's arrays: poses held as numbers, control points gathered by index, float32 tracks.

Each faster path is checked against the plain one it replaced: the pens (``contour_points``), the
nearest-in-time rule written with ``bisect``, the poses as the transformer gave them.
"""

from __future__ import annotations

import bisect

import numpy as np
import pytest

from synthetic import pose_at, talking_animation
from toonvec.contracts import Op, PathOp, Pose
from toonvec.draw import draw_face
from toonvec.formats.tracks import DTYPE, contour_points, gather_index, read_tracks
from toonvec.model import load_model
from toonvec.transform import TimedPose
from toonvec.transform.series import pose_series


def _op(kind: Op, *points: tuple[float, float]) -> PathOp:
    return PathOp(kind, tuple(points))


RECORDINGS = {
    "closed polygon": (_op(Op.MOVE_TO, (0, 0)), _op(Op.LINE_TO, (5, 0)), _op(Op.LINE_TO, (5, 5)),
                       _op(Op.LINE_TO, (0, 0)), _op(Op.CLOSE_PATH)),
    "open curve then closed curves": (
        _op(Op.MOVE_TO, (1, 1)), _op(Op.CURVE_TO, (2, 0), (3, 0), (4, 1)),
        _op(Op.MOVE_TO, (9, 9)), _op(Op.CURVE_TO, (10, 8), (11, 8), (12, 9)), _op(Op.CURVE_TO, (12, 12), (9, 12), (9, 9)),
        _op(Op.CLOSE_PATH)),
    "a lone point and a closed single vertex": (_op(Op.MOVE_TO, (3, 3)), _op(Op.MOVE_TO, (7, 7)), _op(Op.CLOSE_PATH)),
    "empty": (),
}


@pytest.mark.parametrize("name", RECORDINGS)
def test_gathering_by_index_is_the_contour_pen(name: str) -> None:
    recording = RECORDINGS[name]
    layout, take = gather_index(recording)
    expected_layout, expected = contour_points(recording)
    flat = np.array([p for op in recording for p in op.points], dtype=float).reshape(-1, 2)
    assert layout == expected_layout
    assert np.array_equal(flat[take], expected)


def test_tracks_are_the_drawings_in_float32() -> None:
    anim = talking_animation(12)
    tracks = read_tracks(anim)
    for index, drawing in enumerate(anim.frames()):
        for track, shape in zip(tracks.shapes, drawing.shapes):
            layout, exact = contour_points(shape.path)
            assert track.layout == layout and track.points.dtype == DTYPE
            assert np.array_equal(track.points[index], exact.astype(DTYPE))
            # half a float32 step: within 3e-5 px on this 512 px canvas
            assert np.abs(track.points[index] - exact).max() <= 2.0 ** -24 * max(1.0, np.abs(exact).max())
    assert tracks.rotation.tolist() == [d.rotation for d in anim.frames()]


def test_poses_come_back_as_the_transformer_gave_them() -> None:
    model = load_model("female")
    poses = [pose_at(model, 59.0 * k / 9) for k in range(10)]
    timed = [TimedPose(k, k / 30.0, p, True) for k, p in enumerate(poses)]
    series = pose_series(iter(timed), tuple(model.points), len(timed))
    for k, pose in enumerate(poses):
        again = series.pose(k)
        assert dict(again.points) == {n: (float(x), float(y)) for n, (x, y) in pose.points.items()}
        assert (again.turn, again.roll) == (pose.turn, pose.roll)
        assert draw_face(model, again, size=300) == draw_face(model, pose, size=300)
    with pytest.raises(ValueError, match="announced"):
        pose_series(iter(timed), tuple(model.points), len(timed) + 1)
    with pytest.raises(ValueError, match="announced"):
        pose_series(iter(timed), tuple(model.points), len(timed) - 1)


def test_the_nearest_pose_is_the_bisect_rule() -> None:
    rng = np.random.default_rng(5)
    steps = rng.uniform(0.01, 0.08, 40)
    steps[10] = 0.05  # a query halfway between poses 9 and 10 below
    times = np.cumsum(steps)
    model = load_model("male")
    timed = [TimedPose(k, float(t), Pose(model.points), True) for k, t in enumerate(times)]
    series = pose_series(timed, tuple(model.points), len(timed))
    queries = np.concatenate([rng.uniform(times[0] - 1, times[-1] + 1, 500), [times[9] + 0.025], times[:5]])
    listed = times.tolist()

    def nearest(t: float) -> int:  # the rule as the pipeline wrote it before
        i = bisect.bisect_left(listed, t)
        if i > 0 and (i == len(listed) or t - listed[i - 1] <= listed[i] - t):
            i -= 1
        return i

    assert series.nearest(queries).tolist() == [nearest(float(t)) for t in queries]
