"""Lottie JSON: one shape layer, one group per face part, animated shape paths.

The objects and their JSON keys are in :mod:`toonvec.formats.lottie_objects`
(what must be written and why is in FORMATS.md). Earlier items are drawn on
top in Lottie, so groups and the shapes inside them are written in reverse
painting order.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..contracts import Animation, ExportReport, Gradient, ProgressCallback
from .lottie_objects import (
    COLOUR_PLACES,
    Animated,
    Bezier,
    Composition,
    Fill,
    GradientColours,
    GradientFill,
    GradientStroke,
    Group,
    GroupTransform,
    LayerTransform,
    ShapeLayer,
    ShapePath,
    Static,
    Stroke,
    colour,
    iter_json,
    keyframes,
)
from .motion import Motion
from .plan import KeyframeOptions, KeyframePlan, Keys, ShapeKeys, export_plan, part_runs, written_pivot
from .reduction import rounded
from .slots import slot_plan, slotted
from .themes import SlotPlan
from .tracks import ShapeTrack, split_contours

#: Decimal places of a gradient's end points (the head's pivot is the plan's: plan.written_pivot).
GRADIENT_PLACES = 3
#: Decimal places of stroke widths.
WIDTH_PLACES = 2


def _beziers(keys: ShapeKeys, index: int, places: int) -> list[Bezier]:
    """One Bezier per contour of kept keyframe ``index`` (tangents from rounded points, so exact)."""
    out = []
    for layout, v, i, o in split_contours(keys.track.layout, keys.values[index]):
        out.append(
            Bezier(
                closed=layout.closed,
                vertices=v,
                in_tangents=rounded(i - v, places),
                out_tangents=rounded(o - v, places),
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
            prop = keyframes(keys.frames, [[per_key[k][c]] for k in range(len(keys.frames))], keys.easing)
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
    start = [round(float(v), GRADIENT_PLACES) + 0.0 for v in gradient.start]
    end = [round(float(v), GRADIENT_PLACES) + 0.0 for v in gradient.end]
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
    return Static(value=values[0][0]) if len(frames) == 1 else keyframes(frames, values)


def _motion_transform(motion: Motion | None) -> GroupTransform:
    """A shape's rigid motion as its group's transform: the anchor fixed, the rest keyframed."""
    if motion is None:
        return GroupTransform()

    def prop(keys: Keys, value: Any) -> Static | Animated:
        """Static: the value itself (a scalar for the rotation); keyframed: each value as a list."""
        values = [value(v) for v in keys.values.tolist()]
        if keys.static:
            return Static(value=values[0][0] if len(values[0]) == 1 else values[0])
        return keyframes(keys.frames, values, keys.easing)

    transform = GroupTransform(anchor=Static(value=motion.anchor), position=prop(motion.position, list))
    if motion.rotation is not None:
        transform = dataclasses.replace(transform, rotation=prop(motion.rotation, list))
    if motion.scale is not None:
        transform = dataclasses.replace(transform, scale=prop(motion.scale, list))
    return transform


def _head_transform(plan: KeyframePlan) -> LayerTransform:
    """The head's roll as the layer's rotation about the pivot (anchor and position both on it)."""
    pivot = Static(value=(*written_pivot(plan.tracks), 0))
    roll = plan.rotation
    rotation: Static | Animated
    if roll.static:
        rotation = Static(value=float(roll.values[0]))
    else:
        rotation = keyframes(roll.frames, [[float(v)] for v in roll.values])
    return LayerTransform(rotation=rotation, position=pivot, anchor=pivot)


def lottie_composition(plan: KeyframePlan, *, tgs: bool = False, slots: SlotPlan | None = None) -> Composition:
    """The plan as a Lottie composition (bottom shapes last, as Lottie paints), its colours in
    slots a page can recolour (:mod:`.slots`; ``slots``, when the caller has planned them); a
    Telegram sticker's carry none."""
    tracks = plan.tracks
    groups = [
        Group(name=part, items=[*(_shape_group(s, plan.places) for s in reversed(members)), GroupTransform()])
        for part, members in reversed(part_runs(plan.shapes))
    ]
    layer = ShapeLayer(
        name=tracks.title or "face", out_point=tracks.frame_count, shapes=groups, transform=_head_transform(plan)
    )
    composition = Composition(
        tgs=1 if tgs else None,
        name=tracks.title or "toonvec",
        fps=tracks.fps,
        out_point=tracks.frame_count,
        width=tracks.width,
        height=tracks.height,
        layers=[layer],
    )
    return composition if tgs else slotted(composition, slots or slot_plan(plan))


def lottie_bytes(plan: KeyframePlan, *, tgs: bool = False) -> bytes:
    """Compact, deterministic JSON (same plan, same bytes)."""
    return "".join(lottie_text(plan, tgs=tgs)).encode("utf-8")


def lottie_text(plan: KeyframePlan, *, tgs: bool = False) -> Iterator[str]:
    """The same JSON in pieces, as it is made (what :func:`export_lottie` streams to the file)."""
    return iter_json(lottie_composition(plan, tgs=tgs))


def export_lottie(
    animation: Animation,
    path: str | Path,
    options: KeyframeOptions | None = None,
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write ``animation`` as Lottie JSON; keyframes within ``options.tolerance`` px are dropped."""
    return export_plan(animation, path, options, progress, format="lottie", encode=lottie_text, motion=True, easing=True)
