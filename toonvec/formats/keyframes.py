"""Control-point tracks of an animation, and the one keyframe reduction.

Lottie and the animated SVG both morph a path vertex by vertex and
interpolate linearly between keyframes, so both are written from the same
plan: every shape becomes a track of absolute control points per frame
(vertices, and the incoming and outgoing tangent handles), and a keyframe is
dropped when interpolating its kept neighbours reproduces every one of those
points within the tolerance. A cubic Bezier is a convex combination of its
control points, so the same bound holds for every point of the drawn curve.

Numbers are rounded to the fewest decimal places whose rounding error is at
most half the tolerance; the reduction gets the rest. The error reported is
measured afterwards, from the rounded numbers, against the exact drawings.

The head's roll (``Drawing.rotation`` about ``Drawing.pivot``) is one more
track, a single angle per frame: a quarter of the budget goes to it (an angle
error moves a point by at most the angle times its distance from the pivot),
the rest to the paths, and the error is measured on the rotated points.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ..contracts import (
    DEFAULT_TOLERANCE,
    Animation,
    Drawing,
    ExportReport,
    Op,
    ProgressCallback,
    Recording,
    Shape,
)
from ..draw.drawing import check_topology
from ..errors import ExportError, TopologyError
from ..geometry import rotate_points

#: Most decimal places written, whatever the tolerance.
MAX_PLACES = 4
#: Smallest tolerance accepted, in pixels (below it rounding alone would use it up).
MIN_TOLERANCE = 0.001


@dataclass(frozen=True, slots=True)
class KeyframeOptions:
    """Options of the keyframed formats (Lottie, animated SVG): the error keyframe reduction may leave."""

    #: Largest distance, in canvas pixels, between any control point shown and the exact drawing.
    tolerance: float = DEFAULT_TOLERANCE


@dataclass(frozen=True, slots=True)
class ContourLayout:
    """One contour of a path: how many vertices, and whether it closes."""

    size: int
    closed: bool


@dataclass(frozen=True, slots=True)
class ShapeTrack:
    """One shape over the whole animation.

    ``points[f]`` holds frame f's control points in absolute canvas
    coordinates, contour after contour, each contour as its ``size``
    vertices, then their incoming handles, then their outgoing handles. A
    straight segment's handles sit on its vertices (zero tangents).
    """

    shape: Shape
    layout: tuple[ContourLayout, ...]
    points: np.ndarray


@dataclass(frozen=True, slots=True)
class Tracks:
    """Every shape's track, in painting order (first is the bottom)."""

    width: int
    height: int
    fps: float
    frame_count: int
    title: str
    shapes: tuple[ShapeTrack, ...]
    #: The head's roll per frame (degrees, clockwise) and the point it turns about.
    rotation: np.ndarray
    pivot: tuple[float, float]


@dataclass(frozen=True, slots=True)
class Keys:
    """Kept keyframes: frame numbers and the rounded values at them (the head's roll: degrees)."""

    frames: tuple[int, ...]
    values: np.ndarray

    @property
    def static(self) -> bool:
        return len(self.frames) == 1


@dataclass(frozen=True, slots=True)
class ShapeKeys(Keys):
    """The keyframes kept for one shape: ``values`` are its rounded control points."""

    track: ShapeTrack


@dataclass(frozen=True, slots=True)
class KeyframePlan:
    """What an animated exporter writes, and how close it stays to the drawings."""

    tracks: Tracks
    tolerance: float
    places: int
    shapes: tuple[ShapeKeys, ...]
    max_error: float
    rotation: Keys

    @property
    def kept(self) -> int:
        return sum(len(s.frames) for s in self.shapes)

    @property
    def total(self) -> int:
        return len(self.shapes) * self.tracks.frame_count


def contour_points(recording: Recording) -> tuple[tuple[ContourLayout, ...], np.ndarray]:
    """A recording as contours of absolute control points (see :class:`ShapeTrack`).

    A closed contour's last segment ends on its first point (the pen
    convention), so its final vertex is dropped structurally, whatever the
    coordinates, and that segment's handles become the closing segment's: the
    outgoing handle of the last kept vertex and the incoming one of the first.
    """
    layouts: list[ContourLayout] = []
    blocks: list[np.ndarray] = []
    verts: list[tuple[float, float]] = []
    ins: list[tuple[float, float]] = []
    outs: list[tuple[float, float]] = []

    def finish(closed: bool) -> None:
        if not verts:
            return
        if closed and len(verts) > 1:
            verts.pop()
            outs.pop()
            ins[0] = ins.pop()
        layouts.append(ContourLayout(len(verts), closed))
        blocks.append(np.array(verts + ins + outs, dtype=float))
        for points in (verts, ins, outs):
            points.clear()

    def add(p, incoming, outgoing) -> None:
        verts.append(p)
        ins.append(incoming)
        outs.append(outgoing)

    for op in recording:
        if op.op == Op.MOVE_TO:
            finish(False)
            add(op.points[0], op.points[0], op.points[0])
        elif op.op == Op.LINE_TO:
            add(op.points[0], op.points[0], op.points[0])
        elif op.op == Op.CURVE_TO:
            c1, c2, p = op.points
            outs[-1] = c1
            add(p, c2, p)
        elif op.op == Op.CLOSE_PATH:
            finish(True)
        else:
            raise ExportError(f"unknown pen operation {op.op!r}")
    finish(False)
    points = np.vstack(blocks) if blocks else np.zeros((0, 2))
    return tuple(layouts), points


def split_contours(layout: Sequence[ContourLayout], points: np.ndarray) -> Iterator[tuple[ContourLayout, np.ndarray, np.ndarray, np.ndarray]]:
    """Per contour: (layout, vertices, incoming handles, outgoing handles), all absolute."""
    start = 0
    for c in layout:
        n = c.size
        yield c, points[start : start + n], points[start + n : start + 2 * n], points[start + 2 * n : start + 3 * n]
        start += 3 * n


def read_tracks(animation: Animation, progress: ProgressCallback | None = None) -> Tracks:
    """Walk the animation once, checking every frame against the first, and keep only numbers."""
    reference: Drawing | None = None
    layouts: list[tuple[ContourLayout, ...]] = []
    per_frame: list[list[np.ndarray]] = []
    angles: list[float] = []
    for index, drawing in enumerate(animation.frames()):
        if reference is None:
            reference = drawing
        else:
            check_topology(reference, drawing, frame=index)
            _check_style(reference, drawing, index)
            if math.dist(drawing.pivot, reference.pivot) > 1e-6:
                raise ExportError("the head's pivot moves; only its angle may animate", frame=index)
        angles.append(float(drawing.rotation))
        if (drawing.width, drawing.height) != (animation.width, animation.height):
            raise ExportError(
                f"drawing is {drawing.width}x{drawing.height} on a {animation.width}x{animation.height} animation",
                frame=index,
            )
        row = []
        for k, shape in enumerate(drawing.shapes):
            layout, pts = contour_points(shape.path)
            if index == 0:
                layouts.append(layout)
            elif layout != layouts[k]:
                raise TopologyError(f"shape {shape.name!r} opens or closes contours differently from the first frame", frame=index)
            row.append(pts)
        per_frame.append(row)
        if progress is not None:
            progress(1)
    if reference is None:
        raise ExportError("the animation has no frames")
    if len(per_frame) != animation.frame_count:
        raise ExportError(f"the animation promised {animation.frame_count} frames but gave {len(per_frame)}")
    shapes = tuple(
        ShapeTrack(shape, layouts[k], np.stack([row[k] for row in per_frame]))
        for k, shape in enumerate(reference.shapes)
    )
    pivot = (float(reference.pivot[0]), float(reference.pivot[1]))
    return Tracks(
        animation.width, animation.height, animation.fps, len(per_frame), animation.title, shapes, np.array(angles), pivot
    )


def _check_style(reference: Drawing, drawing: Drawing, index: int) -> None:
    """Colours and widths are written once per shape, so they must not change (beyond float noise)."""
    for a, b in zip(reference.shapes, drawing.shapes):
        if (a.fill, a.stroke) != (b.fill, b.stroke) or not math.isclose(a.stroke_width, b.stroke_width, abs_tol=1e-6):
            raise ExportError(f"shape {b.name!r} changes its colour or stroke width; only paths may animate", frame=index)


def rounding_error(places: int) -> float:
    """Largest distance a point moves when both coordinates are rounded to ``places``."""
    return math.sqrt(2.0) * 0.5 * 10.0**-places


def places_for(tolerance: float) -> int:
    """Fewest decimal places whose rounding uses at most half the tolerance."""
    for places in range(MAX_PLACES + 1):
        if rounding_error(places) <= tolerance / 2:
            return places
    return MAX_PLACES


def reduce_keyframes(points: np.ndarray, budget: float) -> tuple[int, ...]:
    """Frames to keep so that linear interpolation stays within ``budget`` of ``points``.

    ``points`` is (frames, n, 2). One keyframe (frame 0) when every frame is
    within the budget of the first: the path is static. Otherwise the first
    and last frames are kept, and from each kept frame the next is pushed as
    far as it will go (galloping, then bisecting). Every accepted span is
    checked on every frame inside it, so the bound holds even where the
    search misses a longer span.
    """
    count = len(points)
    if count == 1 or _deviation(points - points[0]) <= budget:
        return (0,)
    kept = [0]
    a = 0
    while a < count - 1:
        good, step = a + 1, 1
        bad = None
        while True:
            b = min(a + 2 * step, count - 1)
            if _span_fits(points, a, b, budget):
                good = b
                if b == count - 1:
                    break
                step *= 2
            else:
                bad = b
                break
        if bad is not None:
            while bad - good > 1:
                mid = (good + bad) // 2
                if _span_fits(points, a, mid, budget):
                    good = mid
                else:
                    bad = mid
        kept.append(good)
        a = good
    return tuple(kept)


def _span_fits(points: np.ndarray, a: int, b: int, budget: float) -> bool:
    if b - a < 2:
        return True
    t = (np.arange(a + 1, b) - a) / (b - a)
    lerp = points[a] + t[:, None, None] * (points[b] - points[a])
    return _deviation(lerp - points[a + 1 : b]) <= budget


def _deviation(diff: np.ndarray) -> float:
    if diff.size == 0:
        return 0.0
    return float(np.sqrt((diff**2).sum(axis=-1)).max())


def interpolate(frames: Sequence[int], values: np.ndarray, count: int) -> np.ndarray:
    """What a linear player shows at every frame 0..count-1, from keyframes ``frames``."""
    if len(frames) == 1:
        return np.broadcast_to(values[0], (count, *values.shape[1:]))
    keys = np.asarray(frames)
    f = np.arange(count)
    j = np.clip(np.searchsorted(keys, f, side="right") - 1, 0, len(keys) - 2)
    t = np.clip((f - keys[j]) / (keys[j + 1] - keys[j]), 0.0, 1.0)[:, None, None]
    return values[j] * (1.0 - t) + values[j + 1] * t


#: Decimal places of the roll angle: 1/2000 degree moves a point 512 px away by 0.005 px.
ANGLE_PLACES = 3
#: Share of the error budget given to the roll.
ROTATION_SHARE = 0.05


def _plan_rotation(tracks: Tracks, budget: float) -> Keys:
    """Keyframes of the roll, so that no point moves more than ``budget`` px from where it should be."""
    if not np.any(tracks.rotation):
        return Keys((0,), np.zeros(1))
    radius = max((float(np.abs(s.points - tracks.pivot).max()) for s in tracks.shapes), default=1.0) * math.sqrt(2.0)
    # An angle error of e radians moves a point at distance d from the pivot by at most d * e.
    arc = np.radians(tracks.rotation)[:, None, None] * radius
    frames = reduce_keyframes(np.concatenate([arc, np.zeros_like(arc)], axis=-1), budget)
    return Keys(frames, np.round(tracks.rotation[list(frames)], ANGLE_PLACES) + 0.0)


def plan_keyframes(tracks: Tracks, tolerance: float = DEFAULT_TOLERANCE) -> KeyframePlan:
    """Choose keyframes and rounding for every shape and the roll; measure the error actually left."""
    if not tolerance >= MIN_TOLERANCE:
        raise ExportError(f"the tolerance must be at least {MIN_TOLERANCE} px, not {tolerance}")
    places = places_for(tolerance)
    budget = tolerance - rounding_error(places)
    rolled = bool(np.any(tracks.rotation))
    rotation = _plan_rotation(tracks, ROTATION_SHARE * budget)
    path_budget = budget * (1.0 - ROTATION_SHARE) if rolled else budget
    shown_angle = interpolate(rotation.frames, rotation.values[:, None, None], tracks.frame_count)[:, 0, 0]
    keys: list[ShapeKeys] = []
    worst = 0.0
    for track in tracks.shapes:
        frames = reduce_keyframes(track.points, path_budget)
        values = np.round(track.points[list(frames)], places) + 0.0
        shown = interpolate(frames, values, tracks.frame_count)
        if rolled:
            error = rotate_points(shown, radians(shown_angle), tracks.pivot) - rotate_points(track.points, radians(tracks.rotation), tracks.pivot)
        else:
            error = shown - track.points
        worst = max(worst, _deviation(error))
        keys.append(ShapeKeys(frames=frames, values=values, track=track))
    return KeyframePlan(tracks, tolerance, places, tuple(keys), worst, rotation)


def plan_report(format: str, path: str | os.PathLike[str], plan: KeyframePlan, size: int, gzipped: int) -> ExportReport:
    """The report of a vector export of ``size`` bytes written from ``plan``."""
    tracks = plan.tracks
    return ExportReport(
        format=format,
        path=os.fspath(path),
        frames=tracks.frame_count,
        duration=tracks.frame_count / tracks.fps,
        bytes=size,
        gzipped_bytes=gzipped,
        keyframes_kept=plan.kept,
        keyframes_total=plan.total,
        max_error=plan.max_error,
        tolerance=plan.tolerance,
    )


def radians(degrees: np.ndarray) -> np.ndarray:
    """Per-frame angles in degrees as radians, shaped to broadcast over a frame's points."""
    return np.radians(np.asarray(degrees, dtype=float))[:, None]
