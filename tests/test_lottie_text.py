"""The Lottie writer's text (issue 15, export speed): written a container at a time and a number
list at a time, it must stay exactly what ``json.dumps`` makes of the plain JSON value."""

from __future__ import annotations

import json

import numpy as np
import pytest
from synthetic import talking_animation

from toonvec.formats.lottie import lottie_bytes, lottie_composition
from toonvec.formats.lottie_objects import Animated, Bezier, Keyframe, Static, iter_json, to_json
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.tracks import read_tracks


def _dumps(value) -> str:
    return json.dumps(to_json(value), separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def test_a_whole_animation_is_what_json_dumps_writes():
    plan = plan_keyframes(read_tracks(talking_animation(30)), 0.3, motion=True, easing=True)
    assert lottie_bytes(plan).decode() == _dumps(lottie_composition(plan))


@pytest.mark.parametrize("numbers", [
    np.array([[0.0, -0.0], [1e20, -3.0]]),
    np.array([[[0.1, 2.5, -7.25]], [[1 / 3, 123456.789, -1e-7]]]),
    np.zeros((0, 2)),
    np.zeros((3, 0)),
    np.array([1, 2, 3], dtype=np.int64),
    np.array([0.5, 2.0], dtype=np.float32),
])
def test_numbers_in_arrays_and_alone(numbers):
    items = [Static(value=numbers), Static(value=float(numbers.sum()) if numbers.size else -0.0),
             Static(value=np.float64(2.0)), Static(value=(True, False, 3, -0.0, 2.0, 0.25))]
    for item in items:
        assert "".join(iter_json(item)) == _dumps(item)


def test_keyframes_nested_in_lists_and_empty_ones():
    bezier = Bezier(closed=True, vertices=np.array([[1.0, 2.0], [3.5, -0.0]]),
                    in_tangents=np.zeros((2, 2)), out_tangents=np.ones((2, 2)))
    value = Animated(keyframes=[Keyframe(time=0, start=[bezier]), Keyframe(time=5, start=[])])
    assert "".join(iter_json(value)) == _dumps(value)
    assert "".join(iter_json([])) == "[]"


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), np.array([1.0, np.inf])])
def test_numbers_json_cannot_hold_are_refused(bad):
    with pytest.raises(ValueError):
        "".join(iter_json(Static(value=bad)))
