"""The Lottie objects toonvec writes, and how they become JSON.

The few Lottie objects toonvec emits are frozen dataclasses; one table,
:data:`LOTTIE_KEYS`, maps their Python field names to the terse JSON keys, and
one function, :func:`to_json`, turns them into plain JSON. What must be written
and why is in FORMATS.md (measured on rlottie, lottie-web and python-lottie):
``v`` for rlottie, ``ip``/``op``/``st``/``ks`` on the layer, ``a p s r o`` on
every group transform, ``lc``/``lj``/``ml`` on strokes, easing on every
keyframe but the last.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import json
import math
import operator
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from .easing import EASINGS, LINEAR

#: The bodymovin version written as ``v``: rlottie refuses a file without one.
BODYMOVIN_VERSION = "5.7.0"
#: Decimal places of colour channels: enough to give back the exact 8-bit value.
COLOUR_PLACES = 3
#: The one table from Python field names to Lottie's JSON keys (a name means the same in every object).
LOTTIE_KEYS: Mapping[str, str] = MappingProxyType({
    "anchor": "a", "animated": "a", "assets": "assets", "auto_orient": "ao", "blend_mode": "bm", "cap": "lc",
    "closed": "c", "colours": "g", "colour": "c", "ease_in": "i", "ease_out": "o", "end": "e", "fps": "fr",
    "gradient_type": "t", "height": "h", "highlight": "h", "highlight_angle": "a", "in_point": "ip",
    "in_tangents": "i", "index": "ind", "items": "it", "join": "lj", "keyframes": "k", "layers": "layers",
    "miter_limit": "ml", "name": "nm", "opacity": "o", "out_point": "op", "out_tangents": "o", "position": "p",
    "property": "p", "rotation": "r", "rule": "r", "scale": "s", "shape": "ks", "shapes": "shapes", "slot_id": "sid",
    "slots": "slots", "start": "s", "start_time": "st", "stop_count": "p", "stretch": "sr", "tgs": "tgs",
    "three_d": "ddd", "time": "t", "transform": "ks",
    "value": "k", "version": "v", "vertices": "v", "width": "w", "x": "x", "y": "y",
})


def to_json(value: Any) -> Any:
    """Lottie objects to plain JSON values; ``None`` fields are left out, ``ty`` comes first."""
    if dataclasses.is_dataclass(value):
        out: dict[str, Any] = {}
        kind = getattr(value, "TYPE", None)
        if kind is not None:
            out["ty"] = kind
        for f in dataclasses.fields(value):
            item = getattr(value, f.name)
            if item is not None:
                out[LOTTIE_KEYS[f.name]] = to_json(item)
        return out
    if isinstance(value, Mapping):  # keyed by name (slots by id), the values Lottie objects
        return {key: to_json(v) for key, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return [to_json(v) for v in value.tolist()]
    if isinstance(value, bool):
        return value
    if isinstance(value, (float, np.floating)):
        number = float(value) + 0.0  # no -0
        return int(number) if number.is_integer() else number
    return value


def iter_json(value: Any) -> Iterator[str]:
    """The compact JSON text of :func:`to_json`'s value (same characters as ``json.dumps``), in
    pieces, without building that value: a long animation's document is written as it is made.
    The containers (composition, layer, groups, a property's keyframes) come piece by piece; any
    other object comes whole, from its class's writer (:func:`_writer`, chosen once per class)."""
    kind = type(value)
    if kind not in _CONTAINERS or not value:
        yield _writer(kind)(value)
    elif kind is list or kind is tuple:
        yield from _pieces("[", "", zip(itertools.repeat(""), value), "]")
    else:
        keys, head, get = _layout(kind)
        members = ((key, item) for key, item in zip(keys, get(value)) if item is not None)
        yield from _pieces("{" + head, "," if head else "", members, "}")


def _pieces(start: str, sep: str, members: Iterable[tuple[str, Any]], end: str) -> Iterator[str]:
    """A container's members: the containers in pieces, the others joined to the text around them,
    up to :data:`PIECE_MEMBERS` at a time (a generator per keyframe took most of the time)."""
    texts = [start]
    for key, item in members:
        if type(item) in _CONTAINERS and item:
            yield "".join(texts) + sep + key
            yield from iter_json(item)
            texts = []
        else:
            texts.append(sep + key + _writer(type(item))(item))
            if len(texts) >= PIECE_MEMBERS:
                yield "".join(texts)
                texts = []
        sep = ","
    yield "".join(texts) + end


#: How many of a container's small members (keyframes) are joined into one piece at most.
PIECE_MEMBERS = 256


@functools.cache
def _writer(kind: type) -> Callable[[Any], str]:
    """The function that writes ``kind``'s values whole, chosen once per class (not by a chain of tests per value)."""
    if kind is float:
        return _float_text
    if kind is int:
        return int.__repr__
    if kind is bool:
        return {False: "false", True: "true"}.__getitem__
    if issubclass(kind, np.ndarray):
        return _array_text if kind is np.ndarray else lambda value: _array_text(np.asarray(value))
    if dataclasses.is_dataclass(kind):
        return _object_writer(kind)
    if issubclass(kind, (list, tuple)):
        return lambda value: "[" + ",".join([_writer(type(item))(item) for item in value]) + "]"
    if issubclass(kind, dict):  # a mapping keyed by name (slots by id), its values Lottie objects
        return lambda value: "{" + ",".join([json.dumps(k, ensure_ascii=False) + ":" + _writer(type(v))(v)
                                             for k, v in value.items()]) + "}"
    return lambda value: json.dumps(to_json(value), ensure_ascii=False, allow_nan=False)


@functools.cache
def _layout(kind: type) -> tuple[tuple[str, ...], str, Callable[[Any], tuple[Any, ...]]]:
    """A Lottie object's keys as written (``"k":``), its ``"ty":`` member (or ""), its fields' getter."""
    names = [f.name for f in dataclasses.fields(kind)]
    keys = tuple(json.dumps(LOTTIE_KEYS[n]) + ":" for n in names)
    kind_value = getattr(kind, "TYPE", None)
    get = operator.attrgetter(*names) if len(names) > 1 else lambda value: tuple(getattr(value, n) for n in names)
    return keys, "" if kind_value is None else '"ty":' + _writer(type(kind_value))(kind_value), get


def _object_writer(kind: type) -> Callable[[Any], str]:
    """A Lottie object's writer: ``"ty":`` first, then each field that is set. One of ints and floats
    (an easing handle: keyframes repeat a few curves) is looked up by value, as 1 and 1.0 are both 1."""
    keys, head, get = _layout(kind)
    first = [head] if head else []

    def write(values: tuple[Any, ...]) -> str:
        texts = [key + _writer(type(item))(item) for key, item in zip(keys, values) if item is not None]
        return "{" + ",".join(first + texts) + "}"

    known = functools.lru_cache(maxsize=1 << 12)(write)

    def numbers(value: Any) -> str:
        values = get(value)
        return known(values) if set(map(type, values)) <= {int, float} else write(values)

    if {f.type for f in dataclasses.fields(kind)} <= {"int", "float", int, float}:
        return numbers
    return lambda value: write(get(value))


@functools.lru_cache(maxsize=1 << 14)
def _float_text(number: float) -> str:
    """A float as :func:`to_json` and ``json.dumps`` write it (whole numbers without ``.0``, -0 as 0;
    NaN and infinities are not JSON), cached: 360 frames hold 117,000 numbers, 5,400 distinct."""
    if number.is_integer():
        return str(int(number))
    if math.isfinite(number):
        return repr(number)
    raise ValueError("Out of range float values are not JSON compliant")


def _array_text(value: np.ndarray) -> str:
    """An array nested as its shape: a float array's numbers go into a template of its shape at once."""
    template = _array_template(value.dtype.kind, value.shape)
    if template is None:
        plain = value.tolist()
        return _writer(type(plain))(plain)
    return template % tuple(map(_float_text, value.ravel().tolist()))


@functools.lru_cache(maxsize=1 << 10)
def _array_template(kind: str, shape: tuple[int, ...]) -> str | None:
    """``[[%s,%s],[%s,%s]]`` for a float array of shape (2, 2); None for one not float, empty or 0-d."""
    if kind != "f" or not shape or 0 in shape:
        return None
    text = "%s"
    for size in reversed(shape):
        text = "[" + ",".join([text] * size) + "]"
    return text


@dataclass(frozen=True, slots=True, kw_only=True)
class Static:
    """A property that never changes."""

    animated: int = 0
    value: Any


@dataclass(frozen=True, slots=True, kw_only=True)
class Easing:
    """One easing handle of a keyframe (scalars: shape keyframes animate a single value)."""

    x: float
    y: float


LINEAR_OUT = Easing(x=0, y=0)
LINEAR_IN = Easing(x=1, y=1)


@dataclass(frozen=True, slots=True, kw_only=True)
class Keyframe:
    """Value ``start`` from frame ``time``; the last keyframe has no easing."""

    time: float
    start: Sequence[Any]
    ease_out: Easing | None = None
    ease_in: Easing | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class Animated:
    animated: int = 1
    keyframes: Sequence[Keyframe]


@dataclass(frozen=True, slots=True, kw_only=True)
class Bezier:
    """Vertices in absolute coordinates; tangents relative to their vertex."""

    closed: bool
    vertices: Any
    in_tangents: Any
    out_tangents: Any


@dataclass(frozen=True, slots=True, kw_only=True)
class ShapePath:
    TYPE: ClassVar[str] = "sh"
    name: str | None = None
    shape: Static | Animated


@dataclass(frozen=True, slots=True, kw_only=True)
class Fill:
    TYPE: ClassVar[str] = "fl"
    colour: Static
    opacity: Static = Static(value=100)
    rule: int = 1  # nonzero, as SVG and OpenCV fill


@dataclass(frozen=True, slots=True, kw_only=True)
class Stroke:
    TYPE: ClassVar[str] = "st"
    colour: Static
    opacity: Static = Static(value=100)
    width: Static
    cap: int = 2  # round
    join: int = 2  # round
    miter_limit: float = 4


@dataclass(frozen=True, slots=True, kw_only=True)
class GradientColours:
    """A gradient's stops: ``stop_count`` colour stops [offset, r, g, b ...], then opacity stops [offset, a ...]."""

    stop_count: int
    value: Static


@dataclass(frozen=True, slots=True, kw_only=True)
class GradientFill:
    TYPE: ClassVar[str] = "gf"
    opacity: Static = Static(value=100)
    rule: int = 1
    gradient_type: int  # 1 linear, 2 radial
    start: Static
    end: Static
    colours: GradientColours
    highlight: Static | None = None
    highlight_angle: Static | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class GradientStroke:
    TYPE: ClassVar[str] = "gs"
    opacity: Static = Static(value=100)
    width: Static
    cap: int = 2  # round
    join: int = 2  # round
    miter_limit: float = 4
    gradient_type: int
    start: Static
    end: Static
    colours: GradientColours
    highlight: Static | None = None
    highlight_angle: Static | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class GroupTransform:
    TYPE: ClassVar[str] = "tr"
    anchor: Static = Static(value=(0, 0))
    position: Static | Animated = Static(value=(0, 0))
    scale: Static | Animated = Static(value=(100, 100))
    rotation: Static | Animated = Static(value=0)
    opacity: Static | Animated = Static(value=100)


@dataclass(frozen=True, slots=True, kw_only=True)
class Group:
    TYPE: ClassVar[str] = "gr"
    name: str
    items: Sequence[Any]


@dataclass(frozen=True, slots=True, kw_only=True)
class LayerTransform:
    opacity: Static = Static(value=100)
    rotation: Static | Animated = Static(value=0)
    position: Static = Static(value=(0, 0, 0))
    anchor: Static = Static(value=(0, 0, 0))
    scale: Static = Static(value=(100, 100, 100))


@dataclass(frozen=True, slots=True, kw_only=True)
class ShapeLayer:
    TYPE: ClassVar[int] = 4
    index: int = 1
    name: str
    in_point: float = 0
    out_point: float
    start_time: float = 0
    stretch: float = 1
    auto_orient: int = 0
    blend_mode: int = 0
    three_d: int = 0
    transform: LayerTransform = LayerTransform()
    shapes: Sequence[Group]


@dataclass(frozen=True, slots=True, kw_only=True)
class Composition:
    tgs: int | None = None
    version: str = BODYMOVIN_VERSION
    name: str
    fps: float
    in_point: float = 0
    out_point: float
    width: int
    height: int
    three_d: int = 0
    assets: Sequence[Any] = ()
    layers: Sequence[ShapeLayer]


#: What :func:`iter_json` writes piece by piece: lists, and the objects that hold a long one.
_CONTAINERS = frozenset(
    (list, tuple, Composition, ShapeLayer, Group, ShapePath, Animated, GroupTransform, LayerTransform)
)


def colour(hex_colour: str) -> Static:
    """``#rrggbb`` as Lottie's [r, g, b, 1] in 0..1."""
    rgb = [round(int(hex_colour[i : i + 2], 16) / 255.0, COLOUR_PLACES) for i in (1, 3, 5)]
    return Static(value=(*rgb, 1))


def keyframes(frames: Sequence[int], values: Sequence[Any], easing: Sequence[int] = ()) -> Animated:
    """Keyframes, each span linear or eased by its curve in ``easing`` (indices into
    :data:`.easing.EASINGS`); every keyframe but the last carries its span's easing (rlottie needs it)."""
    last = len(frames) - 1
    out = []
    for k, t in enumerate(frames):
        if k == last:
            out.append(Keyframe(time=t, start=values[k]))
            continue
        curve = easing[k] if easing else LINEAR
        if curve == LINEAR:
            out.append(Keyframe(time=t, start=values[k], ease_out=LINEAR_OUT, ease_in=LINEAR_IN))
        else:
            x1, y1, x2, y2 = EASINGS[curve]
            out.append(Keyframe(time=t, start=values[k], ease_out=Easing(x=x1, y=y1), ease_in=Easing(x=x2, y=y2)))
    return Animated(keyframes=out)
