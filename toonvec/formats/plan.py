"""The keyframe plan shared by Lottie and the animated SVG: what to keep, how to round, how far off.

Both formats are written from the same plan (same kept frames, same rounded
numbers), so they show the same geometry. Numbers are rounded to the fewest
decimal places whose rounding error is at most half the tolerance; the
reduction gets the rest. The error reported is measured afterwards, from the
rounded numbers, against the exact drawings.

The head's roll (``Drawing.rotation`` about ``Drawing.pivot``) is one more
track, a single angle per frame: a share of the budget goes to it (an angle
error moves a point by at most the angle times its distance from the pivot),
the rest to the paths, and the error is measured on the rotated points.

With ``motion`` (Lottie and TGS) a shape may also move as a whole through its
group transform (:mod:`.motion`), or through an earlier shape's of its part (a
pupil follows its iris: the same transform keyframes, written again, cost gzip
a few bytes); each such candidate is measured like the rest and kept only when
it stays within the tolerance and is smaller than morphing the path. With
``easing`` (Lottie and TGS) a span may follow a timing curve (:mod:`.easing`).
The animated SVG morphs paths, linearly (``motion=False``, ``easing=False``).
"""

from __future__ import annotations

import gzip
import itertools
import math
import os
import zlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..atomic import atomic_path, write_bytes_atomic
from ..contracts import DEFAULT_TOLERANCE, Animation, ExportReport, ProgressCallback
from ..errors import ExportError
from ..forked import cores, forked_map
from ..geometry import rotate_points
from .easing import ALL, LINEAR_ONLY
from .motion import Motion, as_points, follow, path_cost, plan_motion, shown
from .reduction import (
    CHUNK,
    Keys,
    deviation,
    fit_keys,
    interpolate,
    places_for,
    rounded,
    rounding_error,
)
from .tracks import ShapeTrack, Tracks, read_tracks

#: Smallest tolerance accepted, in pixels (below it rounding alone would use it up).
MIN_TOLERANCE = 0.001
#: Decimal places of the roll angle: 1/2000 degree moves a point 512 px away by 0.005 px. More
#: (up to MAX_ANGLE_PLACES) only where that rounding would take the roll past its budget.
ANGLE_PLACES = 3
MAX_ANGLE_PLACES = 8
#: Decimal places of the pivot the roll turns about, as the formats write it: a pivot off by d
#: moves a point turned by a by 2 sin(a/2) d (at 3 places, 0.0014 px under a 150 degree roll,
#: more than a 0.001 px tolerance); at 6, at most 1.5e-6 px, which the budget leaves room for.
PIVOT_PLACES = 6
#: Share of the error budget given to the roll.
ROTATION_SHARE = 0.05
#: A clip longer than twice this many frames chooses each shape's kind of motion on its first
#: frames (1.5 s at 30 fps), then plans only that one over the whole clip: trying every kind took
#: 4.5 s of a 360-frame export (planning without motion: 0.16 s) and minutes at 36,000 frames.
#: Choosing on 90 frames instead took two thirds of that clip's planning (3.4 of 5.2 s CPU) for
#: 0.5 % more gzipped bytes than on 45 (89,600 against 89,151 B); on 30 the choice drifts.
SAMPLE = 45
#: Motion candidates fitted in full for a shape, of those that size smallest with plain samples.
FINALISTS = 2
#: Characters of text gathered before each write of a streamed export.
WRITE_CHUNK = 1 << 20
#: gzip's 10-byte header and 8-byte trailer around the deflate stream.
GZIP_FRAME = 18


@dataclass(frozen=True, slots=True)
class KeyframeOptions:
    """Options of the keyframed formats (Lottie, animated SVG): the error keyframe reduction may leave."""

    #: Largest distance, in canvas pixels, between any control point shown and the exact drawing.
    tolerance: float = DEFAULT_TOLERANCE


@dataclass(frozen=True, slots=True)
class ShapeKeys(Keys):
    """The keyframes kept for one shape: ``values`` are its rounded control points (in the
    shape's own frame when ``motion`` moves it, else on the canvas)."""

    track: ShapeTrack = field(kw_only=True)
    motion: Motion | None = field(default=None, kw_only=True)

    @property
    def kept(self) -> int:
        """Frames at which the path or its transform has a keyframe."""
        return len(set(self.frames) | (self.motion.frames if self.motion is not None else set()))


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
        return sum(s.kept for s in self.shapes)

    @property
    def total(self) -> int:
        return len(self.shapes) * self.tracks.frame_count


def _plan_rotation(tracks: Tracks, budget: float) -> Keys:
    """Keyframes of the roll, so that no point moves more than ``budget`` px from where it should be."""
    if not np.any(tracks.rotation):
        return Keys((0,), np.zeros(1))
    radius = max((float(np.abs(s.points - tracks.pivot).max()) for s in tracks.shapes), default=1.0) * math.sqrt(2.0)
    # An angle error of e radians moves a point at distance d from the pivot by at most d * e.
    arc = as_points(np.radians(tracks.rotation)[:, None] * radius)
    # The angle's rounding moves a point too (0.0005 degrees is 0.002 px at 220 px from the pivot,
    # twice a 0.001 px tolerance): the roll is measured as written, and where it misses the budget
    # it is fitted again with that rounding taken off, at more places.
    for places in range(ANGLE_PLACES, MAX_ANGLE_PLACES + 1):
        step = np.radians(0.5 * 10.0**-places) * radius
        fitted = fit_keys(arc, budget if places == ANGLE_PLACES else max(0.0, budget - step), places + 4)
        keys = Keys(fitted.frames, rounded(np.degrees(fitted.values[:, 0, 0] / radius), places))
        shown = interpolate(keys.frames, keys.values[:, None, None], tracks.frame_count)[:, 0, 0]
        if float(np.radians(np.abs(shown - tracks.rotation)).max()) * radius <= budget:
            break
    return keys


def plan_keyframes(tracks: Tracks, tolerance: float = DEFAULT_TOLERANCE, *, motion: bool = False,
                   easing: bool = False, processes: int | None = None) -> KeyframePlan:
    """Choose keyframes and rounding for every shape and the roll; measure the error actually left.

    ``motion`` lets shapes move through their group transform where that is smaller; ``easing``
    lets a path's span between keyframes follow one of :data:`.easing.EASINGS` instead of a line.
    The face's parts are planned apart (a shape may follow only a shape of its own part), shared
    between ``processes`` (by default one per core, where forking is safe: :mod:`toonvec.forked`);
    the plan is the same however many.
    """
    if not tolerance >= MIN_TOLERANCE:
        raise ExportError(f"the tolerance must be at least {MIN_TOLERANCE} px, not {tolerance}")
    places = places_for(tolerance)
    # Drawings held in float32 (tracks.DTYPE): what is measured against them may be off the true
    # distance by half a float32 step, which the budget and every check leave room for.
    single = any(s.points.dtype == np.float32 for s in tracks.shapes)
    step = float(np.finfo(np.float32).eps) * 2.0 * max(tracks.width, tracks.height, 1) if single else 0.0
    slack = min(step, 0.25 * (tolerance - rounding_error(places)))
    rolled = bool(np.any(tracks.rotation))
    if rolled:  # the pivot as written (written_pivot), which the errors are measured about
        slack += 2.0 * rounding_error(PIVOT_PLACES)
    budget = tolerance - rounding_error(places) - slack
    tolerance -= slack
    rotation = _plan_rotation(tracks, ROTATION_SHARE * budget)
    path_budget = budget * (1.0 - ROTATION_SHARE) if rolled else budget
    shown_angle = interpolate(rotation.frames, rotation.values[:, None, None], tracks.frame_count)[:, 0, 0]
    angle = shown_angle if rolled else None
    sample = _first_frames(tracks, SAMPLE) if motion and tracks.frame_count > 2 * SAMPLE else None
    easings = ALL if easing else LINEAR_ONLY

    def plan_part(indices: Sequence[int]) -> list[tuple[int, Keys, Motion | None, float]]:
        """The shapes of one part, in order (a shape may follow an earlier one of its part)."""
        keys: dict[int, ShapeKeys] = {}
        sampled: dict[int, ShapeKeys] = {}
        planned = []
        for k in indices:
            track = tracks.shapes[k]
            only, leaders = None, _leaders(keys) if motion else []
            if sample is not None:  # a long clip: choose the kind of motion (or whose) on its first frames
                chosen, _, lead = _plan_shape(sample, sample.shapes[k], places, path_budget, tolerance,
                                              None if angle is None else angle[:SAMPLE], True, easings, None,
                                              _leaders(sampled))
                sampled[k] = chosen
                followed = lead is not None and lead in keys and keys[lead].motion is not None
                own = chosen.motion is not None and lead is None
                only = (chosen.motion.kind, chosen.motion.share) if own else ("none", 0.0)
                leaders = [(lead, keys[lead])] if followed else []
            chosen, error, _ = _plan_shape(tracks, track, places, path_budget, tolerance, angle, motion, easings,
                                           only, leaders)
            keys[k] = chosen
            # What travels back from a forked copy: the keys without the track, which is here already.
            planned.append((k, Keys(chosen.frames, chosen.values, chosen.easing), chosen.motion, error))
        return planned

    parts = _parts(tracks)
    done = {k: (shape, motion_, error) for part in forked_map(plan_part, parts, processes or cores())
            for k, shape, motion_, error in part}
    shapes = tuple(_shape_keys(done[k][0], track, done[k][1]) for k, track in enumerate(tracks.shapes))
    worst = max((error for _, _, error in done.values()), default=0.0)
    return KeyframePlan(tracks, tolerance + slack, places, shapes, worst, rotation)


def _parts(tracks: Tracks) -> list[list[int]]:
    """The shapes' indices by part (planned apart from each other), the costliest part first:
    a part's cost grows with its shapes' points (what the planner measures, frame by frame)."""
    parts: dict[str, list[int]] = {}
    for k, track in enumerate(tracks.shapes):
        parts.setdefault(track.shape.part, []).append(k)
    return sorted(parts.values(), key=lambda ks: -sum(8 + tracks.shapes[k].points.shape[1] for k in ks))


def _plan_shape(tracks: Tracks, track: ShapeTrack, places: int, budget: float, tolerance: float,
                angle: np.ndarray | None, motion: bool, easings: tuple[int, ...],
                only: tuple[str, float] | None = None,
                leaders: Sequence[tuple[int, ShapeKeys]] = ()) -> tuple[ShapeKeys, float, int | None]:
    """One shape's keyframes: the path morphed, or (``motion``) moved by a transform, its own or
    one of its ``leaders``' (earlier shapes of its part, by index), where that is smaller and
    measured within the tolerance; with the error a player shows and the leader followed."""
    # A gradient is painted where it was drawn: a group transform would carry it along.
    painted = track.shape.fill_gradient is not None or track.shape.stroke_gradient is not None

    def own(kind: str, share: float) -> ShapeKeys:
        """The shape moved by a transform of its own, of ``kind`` at ``share``, fitted as written."""
        ((m, k),) = plan_motion(track.points, budget, places, easings, only=(kind, share))
        return _shape_keys(k, track, m)

    if only is not None and only[0] != "none" and not painted:
        # A long clip's kind of motion is chosen already (on its first frames): the path morphed is
        # only the fallback, should that motion miss the tolerance over the whole clip.
        chosen = own(*only)
        error = _error(tracks, chosen, angle)
        if error <= tolerance:
            return chosen, error, None
    plain = _shape_keys(fit_keys(track.points, budget, places, easings), track)
    if plain.static or not motion or painted:
        return plain, _error(tracks, plain, angle), None
    # Every kind and share is sized with the samples' own values (quick); the FINALISTS smallest
    # are fitted as written and measured, and the smallest within the tolerance wins. Following a
    # leader repeats its transform's keyframes byte for byte, which gzip stores for a few bytes:
    # the shape pays for its residual path alone.
    finalists = [] if only is not None and only[0] == "none" else plan_motion(
        track.points, budget, places, easings, limit=path_cost(plain), only=only, keep=FINALISTS)
    candidates: list[tuple[ShapeKeys, int | None]] = [(_shape_keys(k, track, m), None) for m, k in finalists]
    for index, leader in leaders:
        local, stretch = follow(leader.motion, track.points)
        candidates.append((_shape_keys(fit_keys(local, budget / stretch, places, easings), track, leader.motion), index))
    best, best_cost, best_error, lead = plain, path_cost(plain), None, None
    for candidate, index in candidates:
        cost = path_cost(candidate) + (candidate.motion.cost() if index is None else candidate.motion.repeat_cost())
        if cost < best_cost:
            error = _error(tracks, candidate, angle)
            if error <= tolerance:
                best, best_cost, best_error, lead = candidate, cost, error, index
    return best, _error(tracks, best, angle) if best_error is None else best_error, lead


def _leaders(planned: Mapping[int, ShapeKeys]) -> list[tuple[int, ShapeKeys]]:
    """The shapes planned so far (of one part) that move by a transform of their own."""
    return [(j, keys) for j, keys in planned.items() if keys.motion is not None]


def _shape_keys(keys: Keys, track: ShapeTrack, motion: Motion | None = None) -> ShapeKeys:
    return ShapeKeys(keys.frames, keys.values, keys.easing, track=track, motion=motion)


def _first_frames(tracks: Tracks, count: int) -> Tracks:
    """The first ``count`` frames of ``tracks``."""
    shapes = tuple(replace(s, points=s.points[:count], opacity=None if s.opacity is None else s.opacity[:count])
                   for s in tracks.shapes)
    return replace(tracks, frame_count=count, shapes=shapes, rotation=tracks.rotation[:count])


def _error(tracks: Tracks, keys: ShapeKeys, shown_angle: np.ndarray | None) -> float:
    """The largest distance between what a player draws of ``keys`` and the exact track, in chunks of frames."""
    worst = 0.0
    count = tracks.frame_count
    for start in range(0, count, CHUNK):
        stop = min(count, start + CHUNK)
        drawn = shown(keys.motion, keys, stop, start)
        exact = keys.track.points[start:stop]
        if shown_angle is not None:
            angle = radians(shown_angle[start:stop])
            true_angle = radians(tracks.rotation[start:stop])
            drawn, exact = rotate_points(drawn, angle, written_pivot(tracks)), rotate_points(exact, true_angle, tracks.pivot)
        worst = max(worst, deviation(drawn - exact))
    return worst


def written_pivot(tracks: Tracks) -> tuple[float, float]:
    """The pivot of the roll as a format writes it: rounded to PIVOT_PLACES."""
    return (round(float(tracks.pivot[0]), PIVOT_PLACES) + 0.0, round(float(tracks.pivot[1]), PIVOT_PLACES) + 0.0)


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


def part_runs(shapes: Sequence[ShapeKeys]) -> list[tuple[str, list[ShapeKeys]]]:
    """Consecutive shapes of one part, in painting order (a part split by another stays split)."""
    runs: list[tuple[str, list[ShapeKeys]]] = []
    for s in shapes:
        part = s.track.shape.part
        if runs and runs[-1][0] == part:
            runs[-1][1].append(s)
        else:
            runs.append((part, [s]))
    return runs


def gzip_bytes(data: bytes) -> bytes:
    """gzip with no timestamp or name, so output is reproducible."""
    return gzip.compress(data, compresslevel=9, mtime=0)


def export_plan(
    animation: Animation,
    path: str | Path,
    options: KeyframeOptions | None,
    progress: ProgressCallback | None,
    *,
    format: str,
    encode: Callable[[KeyframePlan], bytes | Iterable[str]],
    motion: bool = False,
    easing: bool = False,
) -> ExportReport:
    """Plan the keyframes of ``animation`` (default options if none; ``motion`` and ``easing``
    as for :func:`plan_keyframes`), write what ``encode`` makes of them (bytes, or text in
    pieces, which is written as it comes), and report."""
    tolerance = (options or KeyframeOptions()).tolerance
    plan = plan_keyframes(read_tracks(animation, progress), tolerance, motion=motion, easing=easing)
    data = encode(plan)
    if isinstance(data, bytes):
        write_bytes_atomic(path, data)
        return plan_report(format, path, plan, len(data), len(gzip_bytes(data)))
    size, gzipped = write_text_atomic(path, data)
    return plan_report(format, path, plan, size, gzipped)


def write_text_atomic(path: str | Path, pieces: Iterable[str]) -> tuple[int, int]:
    """Write text pieces as UTF-8, a megabyte at a time, placed atomically; (bytes, gzipped bytes).

    The gzipped size is counted as it goes (same compressor settings as :func:`gzip_bytes`), so
    neither the whole text nor its compressed copy is ever held."""
    squeeze = zlib.compressobj(9, zlib.DEFLATED, -zlib.MAX_WBITS)
    size = packed = 0
    with atomic_path(path) as tmp, open(tmp, "wb") as handle:
        buffer: list[str] = []
        held = 0
        for piece in itertools.chain(pieces, [None]):
            if piece is not None:
                buffer.append(piece)
                held += len(piece)
            if held >= WRITE_CHUNK or (piece is None and buffer):
                chunk = "".join(buffer).encode("utf-8")
                handle.write(chunk)
                size += len(chunk)
                packed += len(squeeze.compress(chunk))
                buffer, held = [], 0
    packed += len(squeeze.flush())
    return size, packed + GZIP_FRAME
