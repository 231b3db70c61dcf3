"""Rigid motion: a shape that moves as a whole is a few numbers per keyframe, not every vertex.

The nose of a nodding head only translates; a brow mostly turns and shifts; an ear narrows as
the head turns; a pupil translates until a lid covers it. Lottie's group transform (``p' =
position + R(rotation) S(scale) (p - anchor)``) carries that motion with two, one and two
numbers per keyframe, and the path keeps only what the transform does not explain (the
residual, in the shape's own frame), which often never changes. Each property is reduced on
its own, so it keeps only the frames where it moves.

A candidate is not trusted: the planner measures what a player draws of it
(:func:`shown`) and keeps it only when that stays within the tolerance and is smaller than
morphing the path.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .easing import LINEAR_ONLY
from .reduction import (
    CHUNK,
    MAX_PLACES,
    Keys,
    Spans,
    fit_keys,
    hold_repeats,
    interpolate,
    point_errors,
    reduce_keyframes,
    rounded,
    rounding_error,
)

#: Share of a rotation's or a scale's budget its rounding may take: its decimal places are the
#: fewest that keep within it (a brow's angle needs two, a pupil's scale one).
ROUNDING_SHARE = 0.3
#: The kinds of motion tried: translation; with rotation and uniform scale; with a scale per axis.
KINDS = ("translate", "similarity", "stretch")
#: Shares of a shape's budget given to the transform (the residual path gets the rest).
SHARES = (0.1, 0.2, 0.3, 0.5, 0.8)
#: The scale a transform may take, per axis: a shape squashed flatter (a shut lid) keeps the
#: smallest and the residual path does the rest, so the residual is never blown up.
MIN_SCALE, MAX_SCALE = 0.2, 5.0
#: Rough JSON cost of one keyframe and of one number, in bytes (to choose between candidates).
KEYFRAME_BYTES = 40
NUMBER_BYTES = 5
#: Rough gzipped cost of a keyframe repeated byte for byte nearby.
REPEAT_BYTES = 3


@dataclass(frozen=True, slots=True)
class Motion:
    """A group transform over the animation: position (px), rotation (degrees), scale (% per axis)."""

    anchor: tuple[float, float]
    position: Keys
    rotation: Keys | None = None
    scale: Keys | None = None
    #: How it was fitted: the kind (see KINDS) and the share of the budget it was given.
    kind: str = "translate"
    share: float = 0.0

    @property
    def frames(self) -> set[int]:
        """Every frame one of the properties has a keyframe at."""
        keys = [k for k in (self.position, self.rotation, self.scale) if k is not None]
        return set().union(*(k.frames for k in keys))

    def cost(self) -> int:
        """Rough JSON bytes of the transform's keyframes."""
        keys = [k for k in (self.position, self.rotation, self.scale) if k is not None]
        return sum(len(k.frames) * (KEYFRAME_BYTES + NUMBER_BYTES * k.values[0].size) for k in keys)

    def repeat_cost(self) -> int:
        """Rough gzipped bytes of the same keyframes written a second time (a back-reference each)."""
        return len(self.frames) * REPEAT_BYTES


def as_points(series: np.ndarray) -> np.ndarray:
    """A (frames, 1 or 2) series as (frames, 1, 2) points, a lone column paired with zeros, so one
    reduction serves positions, angles and scales."""
    if series.shape[1] == 1:
        series = np.concatenate([series, np.zeros_like(series)], axis=1)
    return series[:, None, :]


def path_cost(keys: Keys) -> int:
    """Rough JSON bytes of a path's keyframes."""
    return len(keys.frames) * (KEYFRAME_BYTES + NUMBER_BYTES * keys.values[0].size)


def shown(motion: Motion | None, path: Keys, count: int, start: int = 0) -> np.ndarray:
    """The points a player draws at frames ``start``..``count``-1: the ``path`` keyframes through
    the transform (scale, then rotation, about the anchor; then the position)."""
    local = interpolate(path.frames, path.values, count, start, path.easing)
    if motion is None:
        return local
    rel = local - np.asarray(motion.anchor)
    if motion.scale is not None:
        rel = rel * (interpolate(motion.scale.frames, motion.scale.values[:, None, :], count, start, motion.scale.easing) / 100.0)
    if motion.rotation is not None:
        angle = np.radians(interpolate(motion.rotation.frames, motion.rotation.values[:, :, None], count, start, motion.rotation.easing))
        cos, sin = np.cos(angle[..., 0]), np.sin(angle[..., 0])
        rel = np.stack([cos * rel[..., 0] - sin * rel[..., 1], sin * rel[..., 0] + cos * rel[..., 1]], axis=-1)
    return rel + interpolate(motion.position.frames, motion.position.values[:, None, :], count, start, motion.position.easing)


def follow(motion: Motion, points: np.ndarray) -> tuple[np.ndarray, float]:
    """``points`` (frames, n, 2) mapped back through ``motion`` as a player shows it, so that
    :func:`shown` of them through it gives them back; and the largest scale it applies (an
    error in them is magnified by it)."""
    count = len(points)
    local = np.empty(points.shape)
    stretch = 1.0
    for c in _chunks(count):
        start, stop = c.start, c.stop
        rel = points[c] - interpolate(motion.position.frames, motion.position.values[:, None, :], stop, start, motion.position.easing)
        if motion.rotation is not None:
            angle = -np.radians(interpolate(motion.rotation.frames, motion.rotation.values[:, :, None], stop, start, motion.rotation.easing))
            cos, sin = np.cos(angle[..., 0]), np.sin(angle[..., 0])
            rel = np.stack([cos * rel[..., 0] - sin * rel[..., 1], sin * rel[..., 0] + cos * rel[..., 1]], axis=-1)
        if motion.scale is not None:
            scale = interpolate(motion.scale.frames, motion.scale.values[:, None, :], stop, start, motion.scale.easing) / 100.0
            rel = rel / scale
            stretch = max(stretch, float(scale.max()))
        local[c] = rel + np.asarray(motion.anchor)
    return local, stretch


def _fit(kind: str, rel: np.ndarray, mean: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Per-frame rotation (radians) and scale (frames, 2) taking the mean shape to each frame of
    ``rel`` (frames, n, 2), the shape's points about their centroid; (None, None) for a translation."""
    if kind == "translate":
        return None, None
    if kind == "similarity":
        zm = mean[:, 0] + 1j * mean[:, 1]
        denom = float(np.vdot(zm, zm).real)
        if denom <= 0:
            return None, None
        gain = ((rel[..., 0] + 1j * rel[..., 1]) * np.conj(zm)[None, :]).sum(axis=1) / denom
        size = np.clip(np.abs(gain), MIN_SCALE, MAX_SCALE)
        return np.angle(gain), np.stack([size, size], axis=-1)
    extent = (mean**2).sum(axis=0)  # per axis
    safe = np.where(extent > 1e-9, extent, 1.0)
    scale = np.where(extent > 1e-9, (rel * mean[None]).sum(axis=1) / safe, 1.0)
    return None, np.clip(scale, MIN_SCALE, MAX_SCALE)


def _chunks(count: int) -> list[slice]:
    return [slice(a, min(count, a + CHUNK)) for a in range(0, count, CHUNK)]


def _local(points: np.ndarray, centre: np.ndarray, kind: str, mean: np.ndarray,
           anchor: tuple[float, float]) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray]:
    """The transform of ``kind`` per frame, and the residual: each frame mapped back through it,
    about ``anchor``. Worked in chunks of frames, so a long clip holds one extra copy of the shape."""
    count = len(points)
    fits = [_fit(kind, points[c] - centre[c, None, :], mean) for c in _chunks(count)]
    if kind != "translate" and fits[0][1] is None:
        return None, None, points
    angle = None if fits[0][0] is None else np.unwrap(np.concatenate([f[0] for f in fits]))
    scale = None if fits[0][1] is None else np.concatenate([f[1] for f in fits])
    local = np.empty_like(points)
    for c in _chunks(count):
        rel = points[c] - centre[c, None, :]
        if angle is not None:
            cos, sin = np.cos(-angle[c])[:, None], np.sin(-angle[c])[:, None]
            rel = np.stack([cos * rel[..., 0] - sin * rel[..., 1], sin * rel[..., 0] + cos * rel[..., 1]], axis=-1)
        if scale is not None:
            rel = rel / scale[c, None, :]
        local[c] = rel + np.asarray(anchor)
    return angle, scale, local


def plan_motion(points: np.ndarray, budget: float, places: int, easings: tuple[int, ...] = LINEAR_ONLY, *,
                limit: float = np.inf, only: tuple[str, float] | None = None, fit: bool = True,
                keep: int | None = None) -> list[tuple[Motion, Keys]]:
    """Candidate (transform, residual keyframes) pairs for one shape: every kind and share (or
    ``only`` one), leaving out those whose transform alone costs ``limit`` or more.

    The transform is the least-squares map of the shape's mean outline (centred) onto each
    frame's; the residual is each frame mapped back through the transform it will be drawn
    with, so the two together give the frame back exactly. The position is the centroid.
    Budgets: the transform's share splits evenly over its properties (an angle error of e
    radians, or a scale error of e, moves a point by at most the shape's radius times e); the
    residual gets the rest, shrunk by the largest scale, since the transform magnifies it. The
    residual's spans and each property's may take ``easings``. ``fit`` fits the keyframes'
    values (:func:`.reduction.fit_keys`); without it they are the samples' own, which is
    quicker and sizes a candidate nearly as well. With ``keep``, every candidate is so sized
    and only the ``keep`` smallest (by :func:`size`, ties by kind and share) are fitted and
    returned, smallest first: a candidate's sizing is given up as soon as it is sure to cost
    more than all of those, and what the sizing measured is reused by the fit.
    """
    fine = places + 1
    count = len(points)
    centre = points.mean(axis=1)  # (frames, 2)
    mean = sum((points[c] - centre[c, None, :]).sum(axis=0) for c in _chunks(count)) / count
    anchor = (round(float(centre[0, 0]), fine) + 0.0, round(float(centre[0, 1]), fine) + 0.0)
    radius = np.abs(mean).max(axis=0) * 1.5 + 1.0  # per axis, with room for frames larger than the mean
    # Each property's series is the same at every share (only its budget changes), the position's at every kind.
    moves = _Series.of(centre, np.ones(2), easings)
    fitting = fit and keep is None
    candidates: list[tuple[Motion, Keys]] = []
    ranked: list[tuple[int, str, float, int]] = []  # (size, kind, share, index in candidates)
    frames: dict[str, _Frame] = {}  # kept for the fit of the candidates kept
    for kind in KINDS if only is None else (only[0],):
        frame = _Frame.of(points, centre, kind, mean, anchor, radius, moves, easings)
        if frame is None:
            continue
        for share in SHARES if only is None else (only[1],):
            motion = frame.motion(share, budget, fine, fitting)
            if motion is None or motion.cost() >= limit:
                continue
            most = _room(ranked, keep, motion.cost(), KEYFRAME_BYTES + NUMBER_BYTES * points[0].size)
            if most is not None and most < 1:
                continue
            residual = frame.residual(share, budget, places, fitting, most)
            if residual is not None:
                candidates.append((motion, residual))
                ranked.append((size(motion, residual), kind, share, len(candidates) - 1))
                ranked.sort()
        if keep is not None:
            frames[kind] = frame
        del frame  # unless kept, a long clip holds one residual at a time
    if keep is None:
        return candidates
    return [frames[kind].candidate(share, budget, places) for _, kind, share, _ in ranked[:keep]]


@dataclass(frozen=True, slots=True)
class _Frame:
    """A shape seen through one kind of transform: the transform's properties (as series) and
    the residual path, each the same at every share (only the budgets change)."""

    kind: str
    anchor: tuple[float, float]
    moves: _Series
    turns: _Series | None
    grows: _Series | None
    local: Spans
    stretch: float

    @staticmethod
    def of(points: np.ndarray, centre: np.ndarray, kind: str, mean: np.ndarray, anchor: tuple[float, float],
           radius: np.ndarray, moves: _Series, easings: tuple[int, ...]) -> _Frame | None:
        """None where ``kind`` cannot map the mean outline (a shape with no extent)."""
        angle, scale, local = _local(points, centre, kind, mean, anchor)
        if local is points:
            return None
        stretch = 1.0 if scale is None else float(scale.max())
        turns = None if angle is None else _Series.of(np.degrees(angle)[:, None], np.radians(1.0) * radius.max() * np.ones(1) * stretch, easings)
        grows = None if scale is None else _Series.of(100.0 * scale, radius / 100.0, easings)
        return _Frame(kind, anchor, moves, turns, grows, Spans.of(local, easings), stretch)

    def motion(self, share: float, budget: float, fine: int, fit: bool) -> Motion | None:
        """The transform given ``share`` of ``budget``; None when its rounding alone would take that."""
        parts = 1 + (self.turns is not None) + (self.grows is not None)
        each = (share * budget - rounding_error(fine)) / parts
        if each <= 0:
            return None
        position = _keys(self.moves, each, fit, fine)
        rotation = None if self.turns is None else _keys(self.turns, each, fit)
        scaled = None if self.grows is None else _keys(self.grows, each, fit)
        return Motion(self.anchor, position, rotation, scaled, self.kind, share)

    def residual(self, share: float, budget: float, places: int, fit: bool, most: int | None = None) -> Keys | None:
        """The residual path's keyframes, given what ``share`` of ``budget`` leaves."""
        return _series_keys(self.local, (1.0 - share) * budget / self.stretch, places, fit, most)

    def candidate(self, share: float, budget: float, places: int) -> tuple[Motion, Keys]:
        """The transform and residual at ``share``, fitted (a share the sizing kept, so one that fits)."""
        motion, residual = self.motion(share, budget, places + 1, True), self.residual(share, budget, places, True)
        assert motion is not None and residual is not None
        return motion, residual


def size(motion: Motion, path: Keys) -> int:
    """Rough JSON bytes of a candidate: its transform's keyframes and its residual path's."""
    return path_cost(path) + motion.cost()


def _room(ranked: Sequence[tuple[int, str, float, int]], keep: int | None, transform: int, each: int) -> int | None:
    """The most residual keyframes (``each`` bytes apiece) a candidate whose transform costs
    ``transform`` may have and still rank among the ``keep`` smallest so far; None: no bound.
    A tie in size may still rank ahead (by kind and share), so it stays."""
    if keep is None or len(ranked) < keep:
        return None
    return (ranked[keep - 1][0] - transform) // each


@dataclass(frozen=True, slots=True)
class _Series:
    """A transform property per frame (frames, d), how many px one unit moves a point per column,
    and the values so weighted as (frames, 1, 2) points, with their spans' errors."""

    values: np.ndarray
    px_per_unit: np.ndarray
    spans: Spans

    @property
    def pseudo(self) -> np.ndarray:
        return self.spans.points

    @staticmethod
    def of(values: np.ndarray, px_per_unit: np.ndarray, easings: tuple[int, ...]) -> _Series:
        weighted = values * px_per_unit
        return _Series(values, px_per_unit, Spans.of(as_points(weighted), easings))


def _keys(series: _Series, budget: float, fit: bool, places: int | None = None) -> Keys:
    """Keyframes of a transform property within ``budget`` px, rounded to ``places`` (by default
    the fewest whose rounding takes at most ROUNDING_SHARE of the budget, which is then left to
    the keys). Without ``fit`` (a candidate only sized), the samples' own values, none held."""
    reach = float(np.sqrt((np.asarray(series.px_per_unit, dtype=float) ** 2).sum()))
    if places is None:
        places = next((p for p in range(MAX_PLACES + 2) if 0.5 * 10.0**-p * reach <= ROUNDING_SHARE * budget), MAX_PLACES + 1)
        budget -= 0.5 * 10.0**-places * reach
    fitted = _series_keys(series.spans, budget, places + 6, fit)
    assert fitted is not None  # no bound on the keyframes
    width = series.values.shape[1]
    keys = Keys(fitted.frames, rounded(fitted.values[:, 0, :width] / series.px_per_unit, places), fitted.easing)
    if not fit:  # what holding repeats saves gzip is not sized: a keyframe costs the same
        return keys
    # Repeated numbers where that stays within the budget and the rounding (as fit_keys does).
    held = hold_repeats(keys, places)
    shown = as_points(held.values * series.px_per_unit)
    within = float(point_errors(series.pseudo, Keys(held.frames, shown, held.easing)).max())
    return held if within <= budget + 0.5 * 10.0**-places * reach else keys


def _series_keys(spans: Spans, budget: float, places: int, fit: bool, most: int | None = None) -> Keys | None:
    """Keyframes of ``spans``' points within ``budget``: fitted values, or (``fit`` off) the
    samples' own, or None when (``fit`` off) they would be more than ``most``."""
    points, easings = spans.points, spans.easings
    if fit:
        return fit_keys(points, budget, places, easings, spans)
    reduced = reduce_keyframes(points, budget, easings, spans, most)
    if reduced is None:
        return None
    frames, curves = reduced
    return Keys(frames, rounded(points[list(frames)], places), curves if any(curves) else ())
