"""Lottie JSON: one shape layer, one group per face part, animated shape paths.

The few Lottie objects toonvec emits are frozen dataclasses; one table,
:data:`LOTTIE_KEYS`, maps their Python field names to the terse JSON keys, and
one function, :func:`to_json`, turns them into plain JSON. What must be written
and why is in FORMATS.md (measured on rlottie, lottie-web and python-lottie):
``v`` for rlottie, ``ip``/``op``/``st``/``ks`` on the layer, ``a p s r o`` on
every group transform, ``lc``/``lj``/``ml`` on strokes, easing on every
keyframe but the last. Earlier items are drawn on top in Lottie, so groups and
the shapes inside them are written in reverse painting order.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np

from ..contracts import Animation, ExportReport, Gradient, ProgressCallback
from .motion import Motion
from .plan import KeyframeOptions, KeyframePlan, Keys, ShapeKeys, export_plan, part_runs
from .tracks import ShapeTrack, split_contours

#: The bodymovin version written as ``v``: rlottie refuses a file without one.
BODYMOVIN_VERSION = "5.7.0"
#: Decimal places of colour channels: enough to give back the exact 8-bit value.
COLOUR_PLACES = 3
#: Decimal places of the head's pivot: it is written once, so keep it exact.
PIVOT_PLACES = 3
#: Decimal places of stroke widths.
WIDTH_PLACES = 2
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


def colour(hex_colour: str) -> Static:
    """``#rrggbb`` as Lottie's [r, g, b, 1] in 0..1."""
    rgb = [round(int(hex_colour[i : i + 2], 16) / 255.0, COLOUR_PLACES) for i in (1, 3, 5)]
    return Static(value=(*rgb, 1))


def _beziers(keys: ShapeKeys, index: int, places: int) -> list[Bezier]:
    """One Bezier per contour of kept keyframe ``index`` (tangents from rounded points, so exact)."""
    out = []
    for layout, v, i, o in split_contours(keys.track.layout, keys.values[index]):
        out.append(
            Bezier(
                closed=layout.closed,
                vertices=v,
                in_tangents=np.round(i - v, places) + 0.0,
                out_tangents=np.round(o - v, places) + 0.0,
            )
        )
    return out


def _shape_group(keys: ShapeKeys, places: int) -> Group:
    """``sh`` per contour, then stroke (on top) and fill, then the transform."""
    shape = keys.track.shape
    per_key = [_beziers(keys, k, places) for k in range(len(keys.frames))]
    items: list[Any] = []
    for c in range(len(keys.track.layout)):
        if keys.static:
            prop: Static | Animated = Static(value=per_key[0][c])
        else:
            prop = _keyframes(keys.frames, [[per_key[k][c]] for k in range(len(keys.frames))])
        items.append(ShapePath(shape=prop))
    if shape.stroke and shape.stroke_width > 0:
        width = Static(value=round(shape.stroke_width, WIDTH_PLACES))
        if shape.stroke_gradient is not None:
            items.append(GradientStroke(width=width, **_gradient(shape.stroke_gradient)))
        else:
            items.append(Stroke(colour=colour(shape.stroke), width=width))
    if shape.fill:
        if shape.fill_gradient is not None:
            items.append(GradientFill(**_gradient(shape.fill_gradient)))
        else:
            items.append(Fill(colour=colour(shape.fill)))
    items.append(dataclasses.replace(_motion_transform(keys.motion), opacity=_opacity(keys.track)))
    return Group(name=shape.name, items=items)


def _gradient(gradient: Gradient) -> dict[str, Any]:
    """A gradient paint's fields (in canvas coordinates: a shape with one is never moved by its group)."""
    start = [round(float(v), PIVOT_PLACES) + 0.0 for v in gradient.start]
    end = [round(float(v), PIVOT_PLACES) + 0.0 for v in gradient.end]
    values: list[float] = []
    for offset, hex_colour, _ in gradient.stops:
        values += [round(offset, COLOUR_PLACES), *colour(hex_colour).value[:3]]
    if any(a < 1 for _, _, a in gradient.stops):
        for offset, _, a in gradient.stops:
            values += [round(offset, COLOUR_PLACES), round(a, COLOUR_PLACES)]
    radial = gradient.kind == "radial"
    return {"gradient_type": 2 if radial else 1, "start": Static(value=start), "end": Static(value=end),
            "colours": GradientColours(stop_count=len(gradient.stops), value=Static(value=values)),
            "highlight": Static(value=0) if radial else None, "highlight_angle": Static(value=0) if radial else None}


def _opacity(track: ShapeTrack) -> Static | Animated:
    """The shape's opacity in percent; a swap layer's steps are held from one frame to the next."""
    steps = track.opacity_steps()
    frames: list[int] = []
    values: list[list[float]] = []
    for k, (frame, value) in enumerate(steps):
        if k and frame - 1 > frames[-1]:  # the old value up to the frame before the swap
            frames.append(frame - 1)
            values.append(values[-1])
        frames.append(frame)
        values.append([round(value * 100, 1)])
    return Static(value=values[0][0]) if len(frames) == 1 else _keyframes(frames, values)


def _motion_transform(motion: Motion | None) -> GroupTransform:
    """A shape's rigid motion as its group's transform: the anchor fixed, the rest keyframed."""
    if motion is None:
        return GroupTransform()

    def prop(keys: Keys, value: Any) -> Static | Animated:
        """Static: the value itself (a scalar for the rotation); keyframed: each value as a list."""
        values = [value(v) for v in keys.values.tolist()]
        if keys.static:
            return Static(value=values[0][0] if len(values[0]) == 1 else values[0])
        return _keyframes(keys.frames, values)

    transform = GroupTransform(anchor=Static(value=motion.anchor), position=prop(motion.position, list))
    if motion.rotation is not None:
        transform = dataclasses.replace(transform, rotation=prop(motion.rotation, list))
    if motion.scale is not None:
        transform = dataclasses.replace(transform, scale=prop(motion.scale, list))
    return transform


def _keyframes(frames: Sequence[int], values: Sequence[Any]) -> Animated:
    """Linear keyframes; every one but the last carries its easing (rlottie needs it)."""
    last = len(frames) - 1
    return Animated(
        keyframes=[
            Keyframe(time=t, start=values[k])
            if k == last
            else Keyframe(time=t, start=values[k], ease_out=LINEAR_OUT, ease_in=LINEAR_IN)
            for k, t in enumerate(frames)
        ]
    )


def _head_transform(plan: KeyframePlan) -> LayerTransform:
    """The head's roll as the layer's rotation about the pivot (anchor and position both on it)."""
    px, py = plan.tracks.pivot
    pivot = Static(value=(round(px, PIVOT_PLACES) + 0.0, round(py, PIVOT_PLACES) + 0.0, 0))
    roll = plan.rotation
    rotation: Static | Animated
    if roll.static:
        rotation = Static(value=float(roll.values[0]))
    else:
        rotation = _keyframes(roll.frames, [[float(v)] for v in roll.values])
    return LayerTransform(rotation=rotation, position=pivot, anchor=pivot)


def lottie_composition(plan: KeyframePlan, *, tgs: bool = False) -> Composition:
    """The plan as a Lottie composition (bottom shapes last, as Lottie paints)."""
    tracks = plan.tracks
    groups = [
        Group(name=part, items=[*(_shape_group(s, plan.places) for s in reversed(members)), GroupTransform()])
        for part, members in reversed(part_runs(plan.shapes))
    ]
    layer = ShapeLayer(
        name=tracks.title or "face", out_point=tracks.frame_count, shapes=groups, transform=_head_transform(plan)
    )
    return Composition(
        tgs=1 if tgs else None,
        name=tracks.title or "toonvec",
        fps=tracks.fps,
        out_point=tracks.frame_count,
        width=tracks.width,
        height=tracks.height,
        layers=[layer],
    )


def lottie_bytes(plan: KeyframePlan, *, tgs: bool = False) -> bytes:
    """Compact, deterministic JSON (same plan, same bytes)."""
    data = to_json(lottie_composition(plan, tgs=tgs))
    return json.dumps(data, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")


def export_lottie(
    animation: Animation,
    path: str | Path,
    options: KeyframeOptions | None = None,
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write ``animation`` as Lottie JSON; keyframes within ``options.tolerance`` px are dropped."""
    return export_plan(animation, path, options, progress, format="lottie", encode=lottie_bytes, motion=True)
