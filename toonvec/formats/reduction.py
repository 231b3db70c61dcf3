"""Keyframe reduction: which frames a player needs, at what values, and how many decimals to write.

Players interpolate between keyframes, linearly or along a span's easing curve
(:mod:`.easing`), so a keyframe is dropped when interpolating its kept
neighbours reproduces every control point within the budget. A cubic Bezier is
a convex combination of its control points, so the same bound holds for every
point of the drawn curve. The kept values are fitted (:func:`fit_keys`), not
the frames' own samples, wherever that is measured within the budget.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .easing import LINEAR_ONLY, frame_progress, inner_progress, interpolate, span_of, span_progress

#: Most decimal places written, whatever the tolerance.
MAX_PLACES = 4
#: Series of at most this many points per frame are checked span by span for every start at
#: once (:func:`_window_fits`), spans up to ``WINDOW`` frames long.
SMALL_SERIES = 2
WINDOW = 16
#: Spans up to this many frames are checked along every easing at once (:func:`_span_fits`).
SHORT_SPAN = 64
#: Frames checked at once: a span of a long clip is checked in pieces, so the memory a check
#: takes stays small however many frames the span covers.
CHUNK = 1024


@dataclass(frozen=True, slots=True)
class Keys:
    """Kept keyframes: frame numbers, the rounded values at them, and each span's timing."""

    frames: tuple[int, ...]
    values: np.ndarray
    #: The easing curve (an index into :data:`.easing.EASINGS`) of each span between
    #: consecutive frames; empty: every span is linear.
    easing: tuple[int, ...] = ()

    @property
    def static(self) -> bool:
        return len(self.frames) == 1


def rounding_error(places: int) -> float:
    """Largest distance a point moves when both coordinates are rounded to ``places``."""
    return math.sqrt(2.0) * 0.5 * 10.0**-places


def rounded(values: np.ndarray, places: int) -> np.ndarray:
    """``values`` as doubles rounded to ``places`` (without -0): what a file writes, whatever the
    precision the drawings are held in (a float32 rounded to 0.1 would print as 0.10000000149)."""
    return np.round(np.asarray(values, dtype=np.float64), places) + 0.0


def places_for(tolerance: float) -> int:
    """Fewest decimal places whose rounding uses at most half the tolerance."""
    for places in range(MAX_PLACES + 1):
        if rounding_error(places) <= tolerance / 2:
            return places
    return MAX_PLACES


def reduce_keyframes(points: np.ndarray, budget: float, easings: tuple[int, ...] = LINEAR_ONLY,
                     spans: Spans | None = None, most: int | None = None) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
    """Frames to keep, and each span's easing, so that a player stays within ``budget`` of ``points``.

    ``points`` is (frames, n, 2). One keyframe (frame 0) when every frame is
    within the budget of the first: the path is static. Otherwise the first
    and last frames are kept, and from each kept frame the next is pushed as
    far as it will go (galloping, then bisecting), with the first of ``easings``
    (indices into :data:`.easing.EASINGS`, linear first) that fits. Every
    accepted span is checked on every frame inside it, so the bound holds even
    where the search misses a longer span. ``spans``: the series' :class:`Spans`, if kept. With
    ``most``, None once more than ``most`` keyframes are sure (a candidate too big to matter).
    """
    count = len(points)
    if count == 1 or all(deviation(points[a : a + CHUNK] - points[0]) <= budget for a in range(0, count, CHUNK)):
        return (0,), ()
    return _greedy(spans or Spans.of(points, easings), budget, 0, count - 1, most)


@dataclass(frozen=True, slots=True)
class Spans:
    """A series of points (frames, n, 2) with what searches through it measured: its
    :func:`span_errors`, and each short span's squared worst error per easing once checked
    (:meth:`fits`), as a series is reduced at several budgets (shares, widenings)."""

    points: np.ndarray
    easings: tuple[int, ...]
    errors: np.ndarray | None
    checked: dict[tuple[int, int], tuple[float, ...]] = field(default_factory=dict)

    @staticmethod
    def of(points: np.ndarray, easings: tuple[int, ...]) -> Spans:
        return Spans(points, easings, span_errors(points, easings))

    def fits(self, a: int, b: int, budget: float) -> int | None:
        """The first of the easings along which the span from ``a`` to ``b`` stays within
        ``budget``, or None (as :func:`_span_fits`, whose arithmetic a short span's check shares)."""
        if b - a < 2 or b - a > SHORT_SPAN or len(self.easings) == 1:
            return _span_fits(self.points, a, b, budget, self.easings)
        worst = self.checked.get((a, b))
        if worst is None:
            worst = self.checked[a, b] = tuple(_short_worst(self.points, a, b, self.easings).tolist())
        limit = budget * budget
        return next((curve for curve, error in zip(self.easings, worst) if error <= limit), None)


def span_errors(points: np.ndarray, easings: tuple[int, ...]) -> np.ndarray | None:
    """For a series of at most SMALL_SERIES points (a position, an angle) over more than
    4 WINDOW frames: the squared worst error of the span from every frame ``a`` to ``a + k``
    along each of ``easings`` (frames, WINDOW + 1, easings), infinite past the end; else None.
    A few dozen array operations, after which each reduction of the series (at any budget)
    takes the longest span that fits with no search."""
    count = len(points)
    if points.shape[1] > SMALL_SERIES or count <= WINDOW + 1:
        return None
    errors = np.full((count, WINDOW + 1, len(easings)), np.inf)
    errors[: count - 1, 1] = 0.0
    for k in range(2, WINDOW + 1):
        n = count - k
        inner = np.arange(1, k)
        t = span_progress(easings, k).reshape(len(easings), -1)[:, inner][:, :, None, None, None]
        for lo in range(0, n, CHUNK):
            hi = min(n, lo + CHUNK)
            d = points[None, None, lo:hi] + t * (points[None, None, lo + k : hi + k] - points[None, None, lo:hi])
            d -= points[inner[:, None] + np.arange(lo, hi)][None]
            errors[lo:hi, k] = (d * d).sum(axis=-1).max(axis=(1, 3)).T  # (start, curve)
    return errors


def _greedy(spans: Spans, budget: float, first: int, last: int,
            most: int | None = None) -> tuple[tuple[int, ...], tuple[int, ...]] | None:
    """:func:`reduce_keyframes` from frame ``first`` to ``last`` of ``spans`` without its static
    case: both are always kept."""
    errors = spans.errors
    near = None if errors is None else _window_fits(errors[first : last + 1], budget, spans.easings)
    kept = [first]
    curves: list[int] = []
    a = first
    while a < last:
        if most is not None and len(kept) >= most:  # one more keyframe at least is to come
            return None
        if near is not None:
            row = near[a - first][: last + 1 - a]  # spans ending inside this series
            good = a + max(k for k in range(1, len(row)) if row[k] >= 0)
            if good < min(last, a + WINDOW):
                kept.append(good)
                curves.append(row[good - a])
                a = good
                continue
            curve = row[good - a]
        else:
            good, curve = a + 1, spans.easings[0]
        good, curve = _push(spans, a, good, curve, budget, last)
        kept.append(good)
        curves.append(curve)
        a = good
    return tuple(kept), tuple(curves)


def _push(spans: Spans, a: int, good: int, curve: int, budget: float, last: int) -> tuple[int, int]:
    """The span from ``a`` pushed past ``good`` (which fits along ``curve``) as far as it goes,
    up to ``last``, galloping then bisecting; with the easing it fits along."""
    step = max(1, (good - a) // 2)
    bad = None
    while good < last:
        b = min(a + 2 * step, last)
        if b <= good:
            step *= 2
            continue
        fitted = spans.fits(a, b, budget)
        if fitted is not None:
            good, curve = b, fitted
            step *= 2
        else:
            bad = b
            break
    if bad is not None:
        while bad - good > 1:
            mid = (good + bad) // 2
            fitted = spans.fits(a, mid, budget)
            if fitted is not None:
                good, curve = mid, fitted
            else:
                bad = mid
    return good, curve


def _window_fits(errors: np.ndarray, budget: float, easings: tuple[int, ...]) -> list[list[int]]:
    """``fits[a][k]``: the first of ``easings`` along which the span from frame ``a`` to ``a + k``
    stays within ``budget`` (from :func:`span_errors`), or -1."""
    ok = errors <= budget * budget
    return np.where(ok.any(axis=-1), np.asarray(easings)[np.argmax(ok, axis=-1)], -1).tolist()


def _span_fits(points: np.ndarray, a: int, b: int, budget: float, easings: tuple[int, ...]) -> int | None:
    """The first of ``easings`` along which the span from ``a`` to ``b`` stays within ``budget``, or None.

    The first curve (linear) is tried alone, as most spans that fit, fit linearly; the rest
    together, unless a point already lies farther than the budget from the line its two keys
    draw it along, which no timing can mend."""
    if b - a < 2:
        return easings[0]
    start, step = points[a], points[b] - points[a]
    limit = budget * budget
    if b - a <= SHORT_SPAN and len(easings) > 1:
        fits = np.flatnonzero(_short_worst(points, a, b, easings) <= limit)
        return easings[int(fits[0])] if len(fits) else None
    pieces = _pieces(a + 1, b) if b - a > CHUNK else ((a + 1, b),)
    line = span_progress(easings[0], b - a)
    along = (step * step).sum(axis=-1)
    off = 0.0
    for lo, hi in pieces:
        d = start + line[lo - a : hi - a, None, None] * step - points[lo:hi]
        if float(np.einsum("fpk,fpk->fp", d, d).max()) > limit:
            break
    else:
        return easings[0]
    if len(easings) == 1:
        return None
    for lo, hi in pieces:
        d = points[lo:hi] - start
        cross = d[..., 0] * step[:, 1] - d[..., 1] * step[:, 0]
        off = max(off, float((cross * cross / np.maximum(along, 1e-18)).max()))
    if off > limit:
        return None
    group = easings[1:]
    table = span_progress(group if len(group) > 1 else group[0], b - a).reshape(len(group), -1)
    fits = np.ones(len(group), dtype=bool)
    for lo, hi in pieces:
        d = start + table[:, lo - a : hi - a, None, None] * step - points[lo:hi]
        fits &= np.einsum("cfpk,cfpk->cfp", d, d).reshape(len(group), -1).max(axis=1) <= limit
        if not fits.any():
            return None
    return group[int(np.argmax(fits))]


def _short_worst(points: np.ndarray, a: int, b: int, easings: tuple[int, ...]) -> np.ndarray:
    """The squared worst error of the span from ``a`` to ``b`` (at most SHORT_SPAN frames) along
    each of ``easings``. Every curve at once: a short span's check is a few tiny arrays, so what
    counts is the number of numpy calls, not their size (the same arithmetic as the long check's)."""
    start, step = points[a], points[b] - points[a]
    d = start + inner_progress(easings, b - a) * step - points[a + 1 : b]
    d *= d
    return (d[..., 0] + d[..., 1]).reshape(len(easings), -1).max(axis=1)  # a sum over axis -1 costs more


def _pieces(lo: int, hi: int) -> list[tuple[int, int]]:
    """``lo``..``hi`` in pieces of at most CHUNK frames."""
    return [(x, min(hi, x + CHUNK)) for x in range(lo, hi, CHUNK)]


def fit_keys(points: np.ndarray, budget: float, places: int, easings: tuple[int, ...] = LINEAR_ONLY,
             spans: Spans | None = None) -> Keys:
    """Keyframes for a player that stay within ``budget`` of ``points`` (frames, n, 2), their
    values rounded to ``places`` (the caller leaves room for the rounding), each span eased by
    one of ``easings``.

    A keyframe's value need not be the frame's own: a line through noisy samples has to hit
    the noise at its ends, a line fitted through them need not, so fitted values cover longer
    spans. One keyframe when a single value (the middle of each point's range) is within the
    budget of every frame. Otherwise the frames are chosen through the samples with a wider
    budget (:func:`reduce_keyframes`), and the values refitted window by window
    (:func:`_refit`); a window whose refit misses the budget is chosen again with a narrower
    one, down to the budget itself, where the samples' own values always fit. So the bound
    holds on every frame. ``spans`` are the series' :class:`Spans`, when kept.
    """
    count = len(points)
    middle = _middle(points)
    if count == 1 or all(deviation(points[a : a + CHUNK] - middle) <= budget for a in range(0, count, CHUNK)):
        return Keys((0,), rounded(middle[None], places))
    frames, curves, values = _fitted(spans or Spans.of(points, easings), 0, count - 1, budget, WIDENINGS)
    keys = Keys(frames, rounded(values, places), curves if any(curves) else ())
    held = hold_repeats(keys, places)
    # Point by point: a point held past the budget keeps its fitted values.
    worse = point_errors(points, held) > budget + rounding_error(places)
    if np.any(worse):
        held.values[:, worse] = keys.values[:, worse]
    return held


def hold_repeats(keys: Keys, places: int) -> Keys:
    """``keys`` with every coordinate that moves by one rounding step or less from the keyframe
    before it held at that keyframe's value instead: a number repeated from one keyframe to the
    next is one gzip stores for little (2 % of obama2s's Lottie). The caller checks the error."""
    values = keys.values.copy()
    step = 10.0**-places * (1 + 1e-9)
    for k in range(1, len(values)):
        near = np.abs(values[k] - values[k - 1]) <= step
        values[k][near] = values[k - 1][near]
    return Keys(keys.frames, values, keys.easing)


def point_errors(points: np.ndarray, keys: Keys) -> np.ndarray:
    """Per point, the largest distance between what a player shows of ``keys`` and ``points``."""
    count = len(points)
    worst = np.zeros(points.shape[1])
    for a in range(0, count, CHUNK):
        diff = interpolate(keys.frames, keys.values, min(count, a + CHUNK), a, keys.easing) - points[a : a + CHUNK]
        worst = np.maximum(worst, np.sqrt((diff**2).sum(axis=-1).max(axis=0)))  # the root of the largest: the same, fewer roots
    return worst


#: How much wider than the budget frames are first chosen, then chosen again where a refit misses.
WIDENINGS = (1.4, 1.15, 1.0)


def _fitted(spans: Spans, first: int, last: int, budget: float,
            widenings: tuple[float, ...]) -> tuple[tuple[int, ...], tuple[int, ...], np.ndarray]:
    """Keyframes from ``first`` to ``last`` (both kept with their samples' values): frames, easings, values."""
    points = spans.points
    found = _greedy(spans, budget * widenings[0], first, last)
    assert found is not None  # no bound on the keyframes
    frames, curves = found
    out_frames, out_curves, out_values = [first], [], [points[first]]
    for w0 in range(0, len(frames) - 1, REFIT_WINDOW):
        w1 = min(len(frames) - 1, w0 + REFIT_WINDOW)
        keys, eased = frames[w0 : w1 + 1], curves[w0:w1]
        values = _refit(points, keys, eased, budget)
        if values is None and len(widenings) > 1:
            keys, eased, values = _fitted(spans, keys[0], keys[-1], budget, widenings[1:])
        elif values is None:
            values = points[list(keys)]
        out_frames.extend(keys[1:])
        out_curves.extend(eased)
        out_values.extend(values[1:])
    return tuple(out_frames), tuple(out_curves), np.array(out_values)


def _middle(points: np.ndarray) -> np.ndarray:
    """The middle of each coordinate's range over the frames, read in chunks of frames."""
    pieces = [points[a : a + CHUNK] for a in range(0, len(points), CHUNK)]
    low = np.min([p.min(axis=0) for p in pieces], axis=0)
    high = np.max([p.max(axis=0) for p in pieces], axis=0)
    return (low + high) / 2.0


#: Keyframes refitted together, and the reweighting passes that push the fit from least
#: squares toward the smallest worst error (Lawson's iteration).
REFIT_WINDOW = 32
REFIT_PASSES = 5


def _refit(points: np.ndarray, keys: tuple[int, ...], curves: tuple[int, ...], budget: float) -> np.ndarray | None:
    """Values at ``keys`` (the first and last keep their samples', so windows are independent)
    fitted to every frame between by reweighted least squares along the spans' ``curves``;
    None if the worst error left is over ``budget``.

    Each frame depends on the two keys around it only, so the normal equations are
    tridiagonal and every sum runs over the frames once (``reduceat`` per span)."""
    first, count = keys[0], len(keys)
    span = points[first : keys[-1] + 1]
    flat = span.reshape(len(span), -1).astype(float)
    values = flat[np.asarray(keys) - first].copy()
    f = np.arange(first, keys[-1] + 1)
    j = span_of(keys, f)
    t = frame_progress(keys, curves, f, j)
    rest = 1.0 - t
    starts = np.asarray(keys[:-1]) - first  # each span's first frame (the last frame closes the last span)
    error = None
    if count > 2:
        weight = np.ones(len(span))
        for _ in range(REFIT_PASSES):
            lo, hi = rest * weight, t * weight
            diag = np.bincount(j, lo * rest, count) + np.bincount(j + 1, hi * t, count)
            off = np.bincount(j, lo * t, count - 1)  # between key s and key s + 1
            rhs = np.zeros_like(values)
            rhs[:-1] += np.add.reduceat(lo[:, None] * flat, starts)
            rhs[1:] += np.add.reduceat(hi[:, None] * flat, starts)
            rhs[1] -= off[0] * values[0]
            rhs[-2] -= off[-1] * values[-1]
            # The inner keys' tridiagonal normal matrix (one inner key: a 1x1, the off-diagonals empty).
            normal = np.diag(diag[1:-1] + 1e-9) + np.diag(off[1:-1], 1) + np.diag(off[1:-1], -1)
            values[1:-1] = np.linalg.solve(normal, rhs[1:-1])
            error = _frame_errors(values, j, t, rest, flat)
            weight = weight * (error / max(float(error.max()), 1e-12)) + 1e-3
    if error is None:  # else measured already, at the values of the last pass
        error = _frame_errors(values, j, t, rest, flat)
    return values.reshape(count, *points.shape[1:]) if float(error.max()) <= budget else None


def _frame_errors(values: np.ndarray, j: np.ndarray, t: np.ndarray, rest: np.ndarray, flat: np.ndarray) -> np.ndarray:
    """Per frame, the worst point's distance between the spans drawn from ``values`` (at ``t``
    along span ``j``, ``rest`` = 1 - ``t``) and ``flat``."""
    drawn = values[j] * rest[:, None] + values[j + 1] * t[:, None] - flat
    squared = drawn * drawn
    return np.sqrt((squared[:, 0::2] + squared[:, 1::2]).max(axis=-1))  # the root of the largest: the same, fewer roots


def deviation(diff: np.ndarray) -> float:
    """The longest of the (..., 2) differences ``diff``: how far the worst point is off."""
    if diff.size == 0:
        return 0.0
    return math.sqrt(float((diff**2).sum(axis=-1).max()))  # the root of the largest: the same, fewer roots
