"""Keyframe timing: the few easing curves a span between two keyframes may take.

A player moves a property from one keyframe's value to the next along ``v(τ) = A + e(τ)(B - A)``,
τ the share of the span's frames gone by and ``e`` a cubic Bezier timing curve from (0, 0) to
(1, 1) with control points (x1, y1) and (x2, y2): Lottie's keyframe easing (``o`` and ``i``
of the span's first keyframe), SMIL's ``keySplines``. A mouth that opens fast and settles, or a
lid that drops and stops, is one eased span where a straight one needs several keyframes.

Only a fixed set is tried: linear first, then CSS's ``ease-in`` and ``ease-out`` and a
stronger pair of each (measured on obama2s and the sample clip, this set kept 2 % fewer bytes
than CSS's four, ``ease-in-out`` included): fitting free control points per span would cost
four numbers a keyframe, where a curve repeated from a small set costs gzip almost nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache

import numpy as np

#: (x1, y1, x2, y2) of each timing curve; index 0, linear, is the default of every span.
EASINGS: tuple[tuple[float, float, float, float], ...] = (
    (0.0, 0.0, 1.0, 1.0),
    (0.42, 0.0, 1.0, 1.0),
    (0.0, 0.0, 0.58, 1.0),
    (0.7, 0.0, 1.0, 1.0),
    (0.0, 0.0, 0.3, 1.0),
)
LINEAR = 0
#: Every curve, and linear alone.
ALL = tuple(range(len(EASINGS)))
LINEAR_ONLY = (LINEAR,)
#: Bisection steps solving x(u) = τ: 2^-40 of the span, far below any pixel.
STEPS = 40
#: Longest span whose progress is memoised (at most 5 curves x 256 lengths x 257 values).
CACHED = 256
#: Span lengths whose progress is solved together, once one of them is asked for: the bisection's
#: cost is its numpy calls (STEPS of them, a dozen operations each), hardly their size.
BLOCK = 16


def progress(curve: np.ndarray | int, tau: np.ndarray) -> np.ndarray:
    """``e(τ)`` for each τ in 0..1, with ``curve`` an index into EASINGS (one, or one per τ)."""
    table = np.asarray(EASINGS)[np.asarray(curve)]
    x1, y1, x2, y2 = (np.broadcast_to(table[..., k], np.shape(tau)) for k in range(4))
    tau = np.asarray(tau, dtype=float)
    lo, hi = np.zeros_like(tau), np.ones_like(tau)
    for _ in range(STEPS):  # x(u) rises from 0 to 1 since 0 <= x1, x2 <= 1
        u = (lo + hi) / 2
        below = _bezier(u, x1, x2) < tau
        lo, hi = np.where(below, u, lo), np.where(below, hi, u)
    eased = np.where(tau <= 0.0, 0.0, np.where(tau >= 1.0, 1.0, _bezier((lo + hi) / 2, y1, y2)))
    return np.where(np.asarray(curve) == LINEAR, tau, eased)


def _bezier(u: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
    """One coordinate of the cubic from 0 through ``p1``, ``p2`` to 1, at ``u``."""
    v = 1.0 - u
    return 3.0 * v * v * u * p1 + 3.0 * v * u * u * p2 + u * u * u


def span_progress(curves: int | tuple[int, ...], length: int) -> np.ndarray:
    """``e`` at frames 0..length of a span ``length`` frames long, for one curve, or a row per
    curve of a tuple; read-only. Spans up to CACHED frames are kept (the reduction checks the
    same few short spans thousands of times); longer ones, whose check costs more than the
    bisection, are computed each time, so the memo stays small."""
    return _cached_progress(curves, length) if length <= CACHED else _span_progress(curves, length)


@cache
def _cached_progress(curves: int | tuple[int, ...], length: int) -> np.ndarray:
    if isinstance(curves, tuple):
        values = np.stack([_cached_progress(c, length) for c in curves])
        values.setflags(write=False)
        return values
    if curves == LINEAR:
        return _span_progress(curves, length)
    return _block_progress(curves, (length - 1) // BLOCK)[(length - 1) % BLOCK]


@cache
def _block_progress(curve: int, block: int) -> tuple[np.ndarray, ...]:
    """:func:`_span_progress` of ``curve`` for the BLOCK lengths from ``block * BLOCK + 1``, in
    one bisection (each value is solved on its own, so the same as one length at a time)."""
    lengths = range(block * BLOCK + 1, (block + 1) * BLOCK + 1)
    tau = np.concatenate([np.arange(length + 1) / length for length in lengths])
    values = progress(curve, tau)
    values.setflags(write=False)
    return tuple(np.split(values, np.cumsum([length + 1 for length in lengths])[:-1]))


@cache
def inner_progress(curves: tuple[int, ...], length: int) -> np.ndarray:
    """:func:`span_progress` of ``curves`` at the frames strictly inside a span of at most CACHED
    frames, shaped (curves, length - 1, 1, 1) to broadcast over a span's points; read-only."""
    values = np.ascontiguousarray(span_progress(curves, length).reshape(len(curves), -1)[:, 1:length, None, None])
    values.setflags(write=False)
    return values


def _span_progress(curves: int | tuple[int, ...], length: int) -> np.ndarray:
    if isinstance(curves, tuple):
        values = np.stack([_span_progress(c, length) for c in curves])
    elif curves == LINEAR:  # e(τ) = τ: no bisection
        values = np.arange(length + 1) / length
    else:
        values = progress(curves, np.arange(length + 1) / length)
    values.setflags(write=False)
    return values


def frame_progress(frames: Sequence[int], easing: Sequence[int], f: np.ndarray, j: np.ndarray) -> np.ndarray:
    """``e`` at frames ``f`` (ascending), each inside span ``j`` (from ``frames[j]`` to ``frames[j + 1]``).

    The eased spans' tables are read at once, laid end to end: a window has dozens of spans,
    and a few numpy calls per span cost more than their arithmetic."""
    keys = np.asarray(frames)
    tau = np.minimum(np.maximum((f - keys[j]) / (keys[j + 1] - keys[j]), 0.0), 1.0)  # np.clip, for less
    if not easing or not any(easing):
        return tau
    eased = [span for span in np.unique(j).tolist() if easing[span] != LINEAR]
    if not eased:
        return tau
    tables = [span_progress(easing[span], int(keys[span + 1] - keys[span])) for span in eased]
    first = np.full(len(keys) - 1, -1)  # where each eased span's table starts, end to end
    first[eased] = np.cumsum([0] + [len(table) for table in tables[:-1]])
    last = np.zeros(len(keys) - 1, dtype=int)
    last[eased] = [len(table) - 1 for table in tables]
    inside = first[j] >= 0
    at, span = f[inside], j[inside]
    out = tau.copy()
    out[inside] = np.concatenate(tables)[first[span] + np.minimum(np.maximum(at - keys[span], 0), last[span])]
    return out


def span_of(keys: Sequence[int], f: np.ndarray) -> np.ndarray:
    """The span (from ``keys[j]`` to ``keys[j + 1]``) each frame ``f`` is drawn in: the first
    before the first key, the last after the last (np.clip's answer, for less)."""
    return np.minimum(np.maximum(np.searchsorted(keys, f, side="right") - 1, 0), len(keys) - 2)


def interpolate(frames: Sequence[int], values: np.ndarray, count: int, start: int = 0, easing: Sequence[int] = ()) -> np.ndarray:
    """What a player shows at frames ``start``..``count``-1, from keyframes ``frames`` and the spans' ``easing``."""
    if len(frames) == 1:
        return np.broadcast_to(values[0], (count - start, *values.shape[1:]))
    keys = np.asarray(frames)
    f = np.arange(start, count)
    j = span_of(keys, f)
    t = frame_progress(frames, easing, f, j)[:, None, None]
    return values[j] * (1.0 - t) + values[j + 1] * t
