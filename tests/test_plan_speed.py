"""The keyframe planner's shortcuts (issue 15's speed goal): each must give the very keys the long
way gives, so a plan (and its bytes) stays the same however it was reached."""

from __future__ import annotations

import numpy as np
import pytest

from toonvec.formats.easing import (
    ALL,
    BLOCK,
    CACHED,
    EASINGS,
    LINEAR,
    LINEAR_ONLY,
    frame_progress,
    progress,
    span_progress,
)
from toonvec.formats.motion import plan_motion, size
from toonvec.formats.reduction import Spans, fit_keys, reduce_keyframes

BUDGET = 0.43
PLACES = 2


def _moving_shape(count: int = 45, seed: int = 3) -> np.ndarray:
    """Twelve points that nod, turn, narrow and jitter like a tracked brow."""
    rng = np.random.default_rng(seed)
    angle = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False)
    outline = np.stack([30.0 * np.cos(angle), 12.0 * np.sin(angle)], axis=-1)
    t = np.arange(count)
    turn = np.radians(4.0 * np.sin(t / 7.0))[:, None]
    narrow = (1.0 - 0.1 * np.sin(t / 5.0))[:, None]
    x, y = outline[None, :, 0] * narrow, outline[None, :, 1]
    turned = np.stack([np.cos(turn) * x - np.sin(turn) * y, np.sin(turn) * x + np.cos(turn) * y], axis=-1)
    centre = np.stack([300.0 + 8.0 * np.sin(t / 9.0), 200.0 + 5.0 * np.cos(t / 6.0)], axis=-1)[:, None, :]
    return turned + centre + rng.normal(0.0, 0.15, (count, 12, 2))


def _same_keys(a, b) -> bool:
    return a.frames == b.frames and a.easing == b.easing and a.values.tobytes() == b.values.tobytes()


def _same_motion(a, b) -> bool:
    props = [(getattr(a, p), getattr(b, p)) for p in ("position", "rotation", "scale")]
    return (a.kind, a.share, a.anchor) == (b.kind, b.share, b.anchor) and all(
        (x is None and y is None) or (x is not None and y is not None and _same_keys(x, y)) for x, y in props)


@pytest.mark.parametrize("seed", [3, 4, 5])
@pytest.mark.parametrize("keep", [1, 2, 4])
def test_kept_finalists_are_the_smallest_sized_then_fitted_as_alone(seed, keep):
    points = _moving_shape(seed=seed)
    sized = sorted((size(m, k), m.kind, m.share) for m, k in plan_motion(points, BUDGET, PLACES, ALL, fit=False))
    expected = [plan_motion(points, BUDGET, PLACES, ALL, only=(kind, share))[0] for _, kind, share in sized[:keep]]
    kept = plan_motion(points, BUDGET, PLACES, ALL, keep=keep)
    assert len(kept) == len(expected) == keep
    for (m, k), (em, ek) in zip(kept, expected):
        assert _same_motion(m, em) and _same_keys(k, ek)


def test_a_limit_on_the_transform_still_holds_with_keep():
    points = _moving_shape()
    every = plan_motion(points, BUDGET, PLACES, ALL, fit=False)
    limit = sorted(m.cost() for m, _ in every)[len(every) // 2]
    kept = plan_motion(points, BUDGET, PLACES, ALL, limit=limit, keep=len(every))
    assert kept and all(m.cost() < limit for m, _ in kept)
    assert len(kept) == sum(m.cost() < limit for m, _ in every)


@pytest.mark.parametrize("easings", [ALL, LINEAR_ONLY])
def test_a_bound_on_the_keyframes_gives_up_only_past_it(easings):
    points = _moving_shape(90)
    frames, curves = reduce_keyframes(points, BUDGET, easings)
    assert len(frames) > 3
    assert reduce_keyframes(points, BUDGET, easings, most=len(frames)) == (frames, curves)
    assert reduce_keyframes(points, BUDGET, easings, most=len(frames) - 1) is None
    assert reduce_keyframes(points, BUDGET, easings, most=1) is None


@pytest.mark.parametrize("easings", [ALL, LINEAR_ONLY])
def test_spans_kept_across_budgets_give_the_keys_of_a_fresh_search(easings):
    points = _moving_shape(90)
    spans = Spans.of(points, easings)
    for budget in (0.2, 0.43, 0.3, 0.6, 0.43):
        assert reduce_keyframes(points, budget, easings, spans) == reduce_keyframes(points, budget, easings)
        assert _same_keys(fit_keys(points, budget, PLACES, easings, spans), fit_keys(points, budget, PLACES, easings))
    assert spans.checked or easings == LINEAR_ONLY  # the short spans' checks were kept


def test_span_progress_solved_in_blocks_is_the_bisection_of_each_length():
    for length in [1, 2, BLOCK - 1, BLOCK, BLOCK + 1, 45, CACHED - 1, CACHED, CACHED + 1, 400]:
        tau = np.arange(length + 1) / length
        for curve in range(len(EASINGS)):
            table = span_progress(curve, length)
            assert table.tobytes() == progress(curve, tau).tobytes()
            assert not table.flags.writeable
        both = span_progress(ALL[1:], length)
        assert both.tobytes() == np.stack([progress(c, tau) for c in ALL[1:]]).tobytes()
        assert not both.flags.writeable


def _progress_span_by_span(frames, easing, f, j) -> np.ndarray:
    """frame_progress the long way: each eased span's frames read from its own table."""
    keys = np.asarray(frames)
    out = np.clip((f - keys[j]) / (keys[j + 1] - keys[j]), 0.0, 1.0)
    for span in np.unique(j):
        if easing and easing[span] != LINEAR:
            inside = j == span
            table = span_progress(easing[span], int(keys[span + 1] - keys[span]))
            out[inside] = table[np.clip(f[inside] - keys[span], 0, len(table) - 1)]
    return out


def test_frame_progress_reads_every_eased_span_as_its_own_table_would():
    rng = np.random.default_rng(11)
    for _ in range(300):
        count = int(rng.integers(2, 30))
        frames = np.sort(rng.choice(np.arange(600), count, replace=False)).tolist()
        easing = tuple(int(c) for c in rng.integers(0, len(EASINGS), count - 1)) if rng.random() < 0.8 else ()
        start = int(rng.integers(0, frames[-1] + 1))
        f = np.arange(start, int(rng.integers(start + 1, frames[-1] + 40)))  # before, inside and after the keys
        j = np.clip(np.searchsorted(frames, f, side="right") - 1, 0, count - 2)
        assert frame_progress(frames, easing, f, j).tobytes() == _progress_span_by_span(frames, easing, f, j).tobytes()
