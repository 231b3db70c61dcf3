"""The keyframe planner's ways of saving bytes (issue 15): fitted values, eased spans, leaders,
held numbers. Each is held to what a player draws, measured here independently of the planner:
the keys are interpolated with the tests' own easing solver (readers.eased, numpy's roots)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from readers import eased
from synthetic import talking_animation

from toonvec.formats.easing import ALL, EASINGS, LINEAR_ONLY, progress
from toonvec.formats.lottie import lottie_bytes
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.reduction import fit_keys, reduce_keyframes, rounding_error
from toonvec.formats.tracks import read_tracks

BUDGET = 0.43
PLACES = 1


def _shown(keys, count: int) -> np.ndarray:
    """What a player draws of ``keys`` at every frame, from the tests' own easing solver."""
    out = np.empty((count, *keys.values.shape[1:]))
    frames = list(keys.frames)
    for f in range(count):
        if len(frames) == 1 or f >= frames[-1]:
            out[f] = keys.values[-1 if len(frames) > 1 else 0]
            continue
        j = max(k for k, start in enumerate(frames) if start <= f)
        x1, y1, x2, y2 = EASINGS[keys.easing[j] if keys.easing else 0]
        share = eased({"o": {"x": x1, "y": y1}, "i": {"x": x2, "y": y2}}, (f - frames[j]) / (frames[j + 1] - frames[j]))
        out[f] = keys.values[j] + share * (keys.values[j + 1] - keys.values[j])
    return out


def _worst(keys, points: np.ndarray) -> float:
    return float(np.sqrt(((_shown(keys, len(points)) - points) ** 2).sum(axis=-1)).max())


def _noisy_ramp(count: int = 120) -> np.ndarray:
    """Four points drifting 30 px with 0.25 px of tracker-like jitter."""
    rng = np.random.default_rng(7)
    base = np.array([[100.0, 100.0], [140.0, 100.0], [140.0, 130.0], [100.0, 130.0]])
    drift = np.linspace(0.0, 30.0, count)[:, None, None] * np.array([1.0, 0.4])
    return base + drift + rng.normal(0.0, 0.25, (count, 4, 2))


def test_fitted_values_need_fewer_keyframes_and_stay_within_the_budget():
    points = _noisy_ramp()
    samples, _ = reduce_keyframes(points, BUDGET)
    fitted = fit_keys(points, BUDGET, PLACES)
    assert len(fitted.frames) < 0.8 * len(samples)
    assert _worst(fitted, points) <= BUDGET + rounding_error(PLACES) + 1e-9
    # The values are fitted, not the frames' own samples.
    assert not np.allclose(fitted.values, np.round(points[list(fitted.frames)], PLACES))


def test_the_easing_curves_match_an_independent_solver():
    tau = np.linspace(0.0, 1.0, 41)
    for curve, (x1, y1, x2, y2) in enumerate(EASINGS):
        mine = progress(curve, tau)
        theirs = [eased({"o": {"x": x1, "y": y1}, "i": {"x": x2, "y": y2}}, float(t)) for t in tau]
        assert np.allclose(mine, theirs, atol=1e-9), curve
        assert mine[0] == 0 and mine[-1] == pytest.approx(1.0) and np.all(np.diff(mine) >= -1e-12)


@pytest.mark.parametrize("curve", [1, 2, 3, 4])
def test_an_eased_motion_needs_fewer_keyframes(curve):
    """A lid that drops along an easing curve. Accelerating (ease-in), it is one eased span where
    lines need four or five; decelerating (ease-out), the search from the first frame, which
    pushes a span only as far as its shorter spans fit, stops part way (the start of an ease-out
    is no ease-out), but still keeps fewer keyframes than lines do."""
    count = 24
    share = progress(curve, np.linspace(0.0, 1.0, count))
    start, end = np.array([[50.0, 40.0], [60.0, 40.0]]), np.array([[50.0, 58.0], [60.0, 52.0]])
    points = start + share[:, None, None] * (end - start)
    eased_keys = fit_keys(points, BUDGET, PLACES, ALL)
    linear_keys = fit_keys(points, BUDGET, PLACES, LINEAR_ONLY)
    assert len(linear_keys.frames) >= 4 and not linear_keys.easing
    if EASINGS[curve][0] > 0:  # ease-in
        assert eased_keys.frames == (0, count - 1) and eased_keys.easing == (curve,)
    else:
        assert len(eased_keys.frames) < len(linear_keys.frames) and any(eased_keys.easing)
    assert _worst(eased_keys, points) <= BUDGET + rounding_error(PLACES)


def test_followers_repeat_their_leaders_transform_in_the_file():
    """A pupil or catch-light moving with its iris writes the iris's transform keyframes again,
    byte for byte; the whole drawing stays within the tolerance."""
    tracks = read_tracks(talking_animation(60))
    plan = plan_keyframes(tracks, 0.5, motion=True, easing=True)
    assert plan.max_error <= 0.5
    followers = [(k, j) for k, keys in enumerate(plan.shapes) for j, other in enumerate(plan.shapes[:k])
                 if keys.motion is not None and keys.motion is other.motion]
    assert followers, "no shape follows another's transform"
    doc = json.loads(lottie_bytes(plan))
    groups = {sub["nm"]: sub for part in doc["layers"][0]["shapes"] for sub in part["it"] if sub["ty"] == "gr"}
    for k, j in followers:
        a, b = plan.shapes[k].track.shape, plan.shapes[j].track.shape
        assert a.part == b.part
        mine, theirs = groups[a.name]["it"][-1], groups[b.name]["it"][-1]
        assert json.dumps(mine["p"]) == json.dumps(theirs["p"]) and mine["a"] == theirs["a"]


def test_numbers_within_a_rounding_step_are_repeated():
    """A coordinate that barely moves between keyframes is written as the same number: a corner
    that holds still on a rounding boundary (100.05 px, 0.02 px of noise) would flip between
    100.0 and 100.1 from keyframe to keyframe."""
    points = _noisy_ramp()
    points[:, 0] = [100.05, 100.05]
    points[:, 0] += np.random.default_rng(3).normal(0.0, 0.02, (len(points), 2))
    keys = fit_keys(points, BUDGET, PLACES)
    assert len(keys.frames) > 10
    changes = int((np.abs(np.diff(keys.values[:, 0], axis=0)) > 0).any(axis=-1).sum())
    assert changes <= 1
    assert _worst(keys, points) <= BUDGET + rounding_error(PLACES) + 1e-9
    flips = np.round(points[list(keys.frames), 0], PLACES)  # what the samples alone would write
    assert int((np.abs(np.diff(flips, axis=0)) > 0).any(axis=-1).sum()) > 5
