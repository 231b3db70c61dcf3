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
import json
import math
from collections.abc import Iterator, Mapping, Sequence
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
LOTTIE_KEYS: Mapping[str, str] = MappingProxyType(
    {
        "anchor": "a",
        "animated": "a",
        "assets": "assets",
        "auto_orient": "ao",
        "blend_mode": "bm",
        "cap": "lc",
        "closed": "c",
        "colours": "g",
        "colour": "c",
        "ease_in": "i",
        "ease_out": "o",
        "end": "e",
        "fps": "fr",
        "gradient_type": "t",
        "height": "h",
        "highlight": "h",
        "highlight_angle": "a",
        "in_point": "ip",
        "in_tangents": "i",
        "index": "ind",
        "items": "it",
        "join": "lj",
        "keyframes": "k",
        "layers": "layers",
        "miter_limit": "ml",
        "name": "nm",
        "opacity": "o",
        "out_point": "op",
        "out_tangents": "o",
        "position": "p",
        "rotation": "r",
        "rule": "r",
        "scale": "s",
        "shape": "ks",
        "shapes": "shapes",
        "start": "s",
        "start_time": "st",
        "stop_count": "p",
        "stretch": "sr",
        "tgs": "tgs",
        "three_d": "ddd",
        "time": "t",
        "transform": "ks",
        "value": "k",
        "version": "v",
        "vertices": "v",
        "width": "w",
        "x": "x",
        "y": "y",
    }
)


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
    """The compact JSON text of :func:`to_json`'s value, in pieces, without building that value:
    a long animation's document is written as it is made (same characters as ``json.dumps``).
    The containers (composition, layer, groups, a property's keyframes) come piece by piece;
    each keyframe, and any other object, comes whole (:func:`_text`), as a generator per number
    took most of the writing's time."""
    if isinstance(value, _STREAMED):
        sep = "{"
        for key, item in _members(value):
            yield sep + key
            yield from iter_json(item)
            sep = ","
        yield "{}" if sep == "{" else "}"
    elif isinstance(value, (list, tuple)) and value:
        sep = "["
        for item in value:
            yield sep
            yield from iter_json(item)
            sep = ","
        yield "]"
    else:
        yield _text(value)


def _text(value: Any) -> str:
    """The compact JSON text of :func:`to_json`'s value, whole."""
    if type(value) is float:
        return _numbers_text([value])[0]
    if type(value) is int:
        return str(value)
    if isinstance(value, np.ndarray):
        return _array_text(value)
    if dataclasses.is_dataclass(value):
        return "{" + ",".join(key + _text(item) for key, item in _members(value)) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(map(_text, value)) + "]"
    return json.dumps(to_json(value), ensure_ascii=False, allow_nan=False)


def _members(value: Any) -> Iterator[tuple[str, Any]]:
    """A Lottie object's members as written: ``"ty":`` and its type first, then each field that
    is set, by its key (``"k":``)."""
    kind = getattr(value, "TYPE", None)
    if kind is not None:
        yield '"ty":', kind
    for name, key in _keys(type(value)):
        item = getattr(value, name)
        if item is not None:
            yield key, item


@functools.cache
def _keys(kind: type) -> tuple[tuple[str, str], ...]:
    """A Lottie object's fields, each with its JSON key as written (``"k":``), in order."""
    return tuple((f.name, json.dumps(LOTTIE_KEYS[f.name]) + ":") for f in dataclasses.fields(kind))


def _array_text(value: np.ndarray) -> str:
    """An array of numbers as compact JSON, nested as its shape, integers without their ``.0``
    (as :func:`to_json`): formatted as one flat list, then grouped, which is several times quicker
    than a ``json.dumps`` per number."""
    if value.ndim == 0 or 0 in value.shape:
        return json.dumps(to_json(value.tolist()), separators=(",", ":"), allow_nan=False)
    texts = _numbers_text(np.asarray(value, dtype=np.float64).ravel().tolist())
    for size in reversed(value.shape[1:]):
        texts = ["[" + ",".join(texts[i : i + size]) + "]" for i in range(0, len(texts), size)]
    return "[" + ",".join(texts) + "]"


def _numbers_text(numbers: list[float]) -> list[str]:
    """Each number as :func:`to_json` and ``json.dumps`` write it: a whole number without ``.0``,
    -0 as 0, any other as its shortest repr; NaN and infinities are not JSON."""
    if not all(map(math.isfinite, numbers)):
        raise ValueError("Out of range float values are not JSON compliant")
    return [str(int(x)) if x.is_integer() else repr(x + 0.0) for x in numbers]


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


#: What :func:`iter_json` writes piece by piece: the objects that hold a long list.
_STREAMED = (Composition, ShapeLayer, Group, ShapePath, Animated, GroupTransform, LayerTransform)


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
