"""The Lottie writer's fast path (writers chosen once per class, cached number texts, array
templates, keyframes joined into pieces) against the plain definition: ``json.dumps`` of
:func:`to_json`'s value. test_lottie_text.py holds a whole animation and the number cases it
began with; these are every object toonvec writes, the caches' traps and the streaming."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from toonvec.formats.lottie_objects import (
    LINEAR_IN,
    LINEAR_OUT,
    PIECE_MEMBERS,
    Animated,
    Bezier,
    Composition,
    Easing,
    Fill,
    GradientColours,
    GradientFill,
    GradientStroke,
    Group,
    GroupTransform,
    Keyframe,
    LayerTransform,
    ShapeLayer,
    ShapePath,
    Static,
    Stroke,
    colour,
    iter_json,
    keyframes,
    to_json,
)


def _dumps(value) -> str:
    return json.dumps(to_json(value), separators=(",", ":"), ensure_ascii=False, allow_nan=False)


def _written(value) -> str:
    return "".join(iter_json(value))


def _bezier(n: int = 3, offset: float = 0.0) -> Bezier:
    points = np.arange(n * 2, dtype=np.float64).reshape(n, 2) * 1.5 + offset
    return Bezier(closed=True, vertices=points, in_tangents=points * -0.25, out_tangents=np.zeros((n, 2)))


def _gradient(kind, **more):
    stops = GradientColours(stop_count=2, value=Static(value=(0, 1, 0, 0, 1, 0, 0, 1, 0.5, 1, 1)))
    return kind(gradient_type=2, start=Static(value=(1.5, 2)), end=Static(value=(-0.0, 7.25)), colours=stops, **more)


def _composition(tgs: int | None = None) -> Composition:
    shapes = [[_bezier()], [_bezier(offset=0.5)], [_bezier()]]
    path = ShapePath(name="mouth", shape=keyframes([0, 4, 9], shapes, [1, 0]))
    transform = GroupTransform(position=keyframes([0, 9], [(0, -0.0), (2.5, 3)]), rotation=Static(value=-0.0))
    inner = Group(name="eye", items=[path, Fill(colour=colour("#b5544a")), transform])
    styles = [Stroke(colour=colour("#000000"), width=Static(value=2.0)), _gradient(GradientFill),
              _gradient(GradientStroke, width=Static(value=3), highlight=Static(value=0.5))]
    head = LayerTransform(rotation=keyframes([0, 5], [[0.0], [-3.124]]), position=Static(value=(256.0, 256, 0)))
    layer = ShapeLayer(name="face é", out_point=10, transform=head,
                       shapes=[Group(name="head", items=[inner, *styles, GroupTransform()]), Group(name="", items=[])])
    return Composition(tgs=tgs, name='"quoted" \\ name', fps=29.97, out_point=10, width=512, height=512, layers=[layer])


@pytest.mark.parametrize("value", [
    _composition(),
    _composition(tgs=1),
    Composition(name="empty", fps=30, out_point=0, width=1, height=1, layers=[]),
    _gradient(GradientFill, highlight=Static(value=1), highlight_angle=Static(value=-45.5)),
    ShapePath(shape=Static(value=_bezier(1))),
    Animated(keyframes=[]),
    Animated(keyframes=[Keyframe(time=0, start=[])]),
    Keyframe(time=2.0, start=(None, [None, 1.0], ()), ease_out=None, ease_in=LINEAR_IN),
    Static(value=None),
    Static(value=[[], (), [[]], "ünï\n", True, False, None]),
], ids=lambda v: type(v).__name__)
def test_every_object_is_what_json_dumps_writes(value):
    assert _written(value) == _dumps(value)


@pytest.mark.parametrize("numbers", [
    np.array([-0.0, 0.0, 1e16, 1e20, 5e-324, 1.7976931348623157e308, 0.1 + 0.2, 2.0**53 + 2]),
    np.arange(24, dtype=np.float64).reshape(2, 3, 4) / 4,
    np.arange(12, dtype=np.float64).reshape(3, 4)[::-1, ::2],  # not contiguous
    np.arange(6, dtype=np.float64).reshape(2, 3).T,
    np.array([[7.5]]),
    np.array([1.1, -2.2, 65504], dtype=np.float16),
    np.array([0.1, 16777217], dtype=np.float32),
    np.array([2**60 + 1, -(2**62), 0], dtype=np.int64),  # exact: not through a float
    np.array([[True, False]]),
    np.array([1, 2], dtype=np.uint8),
    np.zeros((2, 0, 3)),
    np.zeros((0,)),
], ids=lambda a: f"{a.dtype}{list(a.shape)}")
def test_arrays_of_every_kind_and_shape(numbers):
    for value in (Static(value=numbers), Keyframe(time=1, start=[numbers, numbers.tolist()])):
        assert _written(value) == _dumps(value)


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_array_subclasses_are_written_as_arrays():
    """np.matrix stays two-dimensional when flattened: it is written through a plain array."""
    for numbers in (np.matrix([[1.5, 2.0], [-0.0, 3.25]]), np.array([1.5, 2.0]).view(type("Sub", (np.ndarray,), {}))):
        assert _written(Static(value=numbers)) == _dumps(Static(value=numbers))


def test_a_0d_array_is_its_number():
    """to_json cannot iterate one; the writer, as before, writes the number."""
    assert _written(Static(value=np.array(-0.0))) == '{"a":0,"k":0}'
    assert _written(Static(value=np.float64(2.5))) == '{"a":0,"k":2.5}'


def test_numbers_written_by_value_keep_their_kind():
    """Easing handles are cached by value: 1 and 1.0 are both written 1, -0.0 and 0 both 0, but a
    bool equal to 1 must still be true, and a handle of other things is not looked up at all."""
    handles = [Easing(x=1, y=0), Easing(x=1.0, y=-0.0), Easing(x=True, y=False), Easing(x=np.float64(1), y=0),
               Easing(x=0.25, y=None), Easing(x=[1], y="0"), Easing(x=1, y=0), LINEAR_OUT, LINEAR_IN]
    for handle in handles + handles[::-1]:
        assert _written(handle) == _dumps(handle), handle
    assert _written(Easing(x=True, y=False)) == '{"x":true,"y":false}'


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -math.inf])
def test_numbers_json_cannot_hold_are_refused_every_time(bad):
    """A refused number is never cached: the same value fails again, wherever it sits."""
    for value in (Easing(x=bad, y=0), Keyframe(time=bad, start=[0]), Static(value=[1.0, bad]),
                  Static(value=np.array([[0.5, bad]])), Static(value=np.array([bad], dtype=np.float32))):
        for _ in range(2):
            with pytest.raises(ValueError):
                _written(value)


def test_a_long_property_streams_in_bounded_pieces():
    """A property's keyframes come a few hundred at a time, not as one string; the first pieces are
    written before a bad number further on is reached."""
    count = 5 * PIECE_MEMBERS + 3
    frames = list(range(count))
    values = [[_bezier(4, offset=k / 8)] for k in frames]
    animated = ShapePath(shape=keyframes(frames, values, [k % 3 for k in frames[:-1]]))
    pieces = list(iter_json(animated))
    assert "".join(pieces) == _dumps(animated)
    assert len(pieces) >= count // PIECE_MEMBERS
    assert max(map(len, pieces)) < len("".join(pieces)) / 4
    broken = ShapePath(shape=Animated(keyframes=[*animated.shape.keyframes, Keyframe(time=math.nan, start=[])]))
    stream = iter_json(broken)
    assert "".join(next(stream) for _ in range(3)) == "".join(pieces[:3])
    with pytest.raises(ValueError):
        list(stream)


NUMBERS = st.one_of(st.integers(-(2**64), 2**64), st.floats(allow_nan=False, allow_infinity=False), st.booleans())
ARRAYS = st.builds(
    lambda shape, data, dtype: np.array(data.draw(st.lists(st.floats(-1e6, 1e6, width=32), min_size=math.prod(shape),
                                                             max_size=math.prod(shape)))).reshape(shape).astype(dtype),
    st.sampled_from([(0,), (3,), (2, 2), (5, 2), (1, 2, 3)]), st.data(), st.sampled_from([np.float64, np.float32]),
)
VALUES = st.recursive(
    st.one_of(NUMBERS, st.none(), st.text(max_size=5), ARRAYS),
    lambda inner: st.one_of(
        st.lists(inner, max_size=4),
        st.builds(Static, value=inner),
        st.builds(Easing, x=inner, y=NUMBERS),
        st.builds(Keyframe, time=NUMBERS, start=inner, ease_out=st.none() | st.just(LINEAR_OUT), ease_in=inner),
        st.builds(Animated, keyframes=st.lists(inner, max_size=3)),
        st.builds(Group, name=st.text(max_size=3), items=st.lists(inner, max_size=3)),
        st.builds(ShapePath, name=st.none() | st.text(max_size=3), shape=inner),
    ),
    max_leaves=10,
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(VALUES)
def test_any_tree_of_lottie_objects_is_what_json_dumps_writes(value):
    try:
        expected = _dumps(value)
    except (TypeError, ValueError) as error:
        with pytest.raises(type(error)):
            _written(value)
    else:
        assert _written(value) == expected
