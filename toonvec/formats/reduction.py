"""Keyframe reduction: which frames a linear player needs, and how many decimals to write.

Lottie and the animated SVG interpolate linearly between keyframes, so a
keyframe is dropped when interpolating its kept neighbours reproduces every
control point within the budget. A cubic Bezier is a convex combination of
its control points, so the same bound holds for every point of the drawn
curve.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

#: Most decimal places written, whatever the tolerance.
MAX_PLACES = 4
#: Series of at most this many points per frame are checked span by span for every start at
#: once (:func:`_window_fits`), spans up to ``WINDOW`` frames long.
SMALL_SERIES = 2
WINDOW = 16
#: Frames checked at once: a span of a long clip is checked in pieces, so the memory a check
#: takes stays small however many frames the span covers.
CHUNK = 1024


@dataclass(frozen=True, slots=True)
class Keys:
    """Kept keyframes: frame numbers and the rounded values at them."""

    frames: tuple[int, ...]
    values: np.ndarray

    @property
    def static(self) -> bool:
        return len(self.frames) == 1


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
    if count == 1 or all(deviation(points[a : a + CHUNK] - points[0]) <= budget for a in range(0, count, CHUNK)):
        return (0,)
    # A series of one or two points (a position, an angle) is cheap to check for every start and
    # every short span at once; then each step takes the longest span that fits, with no search.
    near = _window_fits(points, budget) if points.shape[1] <= SMALL_SERIES and count > 4 * WINDOW else None
    kept = [0]
    a = 0
    while a < count - 1:
        if near is not None:
            row = near[a]
            good = a + max(k for k in range(1, len(row)) if row[k])
            if good < min(count - 1, a + len(row) - 1):
                kept.append(good)
                a = good
                continue
        else:
            good = a + 1
        good = _push(points, a, good, budget)
        kept.append(good)
        a = good
    return tuple(kept)


def _push(points: np.ndarray, a: int, good: int, budget: float) -> int:
    """The span from ``a`` pushed past ``good`` (which fits) as far as it goes: galloping, then bisecting."""
    count = len(points)
    step = max(1, (good - a) // 2)
    bad = None
    while good < count - 1:
        b = min(a + 2 * step, count - 1)
        if b <= good:
            step *= 2
            continue
        if _span_fits(points, a, b, budget):
            good = b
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
    return good


def _window_fits(points: np.ndarray, budget: float) -> list[list[bool]]:
    """``fits[a][k]``: linear interpolation from frame ``a`` to ``a + k`` stays within ``budget``
    (k = 1..WINDOW, frames past the end never fit); a few dozen array operations in all."""
    count = len(points)
    window = min(WINDOW, count - 1)
    fits = np.zeros((count, window + 1), dtype=bool)
    fits[: count - 1, 1] = True
    limit = budget * budget
    for k in range(2, window + 1):
        n = count - k
        inner = np.arange(1, k)
        t = (inner / k)[:, None, None, None]
        d = points[None, :n] + t * (points[None, k : k + n] - points[None, :n]) - points[inner[:, None] + np.arange(n)]
        fits[:n, k] = (d * d).sum(axis=-1).max(axis=(0, 2)) <= limit
    return fits.tolist()


def _span_fits(points: np.ndarray, a: int, b: int, budget: float) -> bool:
    if b - a < 2:
        return True
    for lo in range(a + 1, b, CHUNK):
        hi = min(b, lo + CHUNK)
        t = (np.arange(lo, hi) - a) / (b - a)
        lerp = points[a] + t[:, None, None] * (points[b] - points[a])
        if deviation(lerp - points[lo:hi]) > budget:
            return False
    return True


def deviation(diff: np.ndarray) -> float:
    """The longest of the (..., 2) differences ``diff``: how far the worst point is off."""
    if diff.size == 0:
        return 0.0
    return float(np.sqrt((diff**2).sum(axis=-1)).max())


def interpolate(frames: Sequence[int], values: np.ndarray, count: int, start: int = 0) -> np.ndarray:
    """What a linear player shows at frames ``start``..``count``-1, from keyframes ``frames``."""
    if len(frames) == 1:
        return np.broadcast_to(values[0], (count - start, *values.shape[1:]))
    keys = np.asarray(frames)
    f = np.arange(start, count)
    j = np.clip(np.searchsorted(keys, f, side="right") - 1, 0, len(keys) - 2)
    t = np.clip((f - keys[j]) / (keys[j + 1] - keys[j]), 0.0, 1.0)[:, None, None]
    return values[j] * (1.0 - t) + values[j + 1] * t
