"""Animated SVG: every moving path morphs through SMIL ``<animate attributeName="d">``.

Written from the same keyframe plan as Lottie (same kept frames, same
rounded numbers), so the two formats show the same geometry. Every value of
one path has the same command sequence (``M``, one absolute ``C`` per
segment, straight ones included, then ``Z``), which Chromium needs to
interpolate rather than jump. The base ``d`` is frame 0, what renderers
without SMIL (resvg, CairoSVG, Inkscape) draw. Timing follows FORMATS.md
section 4: keyTime = frame / frame count, ``dur`` = frame count / fps, and the
last value is repeated at keyTime 1. Nothing external, no script: the file
plays inside ``<img>`` too. The document is written as it is made, one shape at a time
(:func:`animated_svg_text`), so a long clip's SVG is never held whole.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

from ..contracts import Animation, Drawing, ExportReport, ProgressCallback
from .plan import MAX_ANGLE_PLACES, PIVOT_PLACES, KeyframeOptions, KeyframePlan, ShapeKeys, export_plan, part_runs
from .svg import (
    Element,
    PathDataPen,
    end_tag,
    fmt,
    head_attributes,
    paint_servers,
    part_attributes,
    rotate_value,
    shape_attributes,
    shape_id,
    start_tag,
    svg_start,
    xml_lines,
)
from .tracks import draw_contours

#: Decimal places of keyTimes and dur: finer than a millisecond in any clip.
TIME_PLACES = 6


def keyframe_path_data(keys: ShapeKeys, index: int, places: int) -> str:
    """Kept keyframe ``index`` of a shape as path data: ``M``, a ``C`` per segment, ``Z`` if closed."""
    pen = PathDataPen(places)
    draw_contours(keys.track.layout, keys.values[index], pen)
    return pen.data()


def key_times(frames: tuple[float, ...], frame_count: int) -> list[float]:
    """keyTimes of the kept frames, plus 1 for the repeated last value."""
    times = [f / frame_count for f in frames]
    if times[-1] < 1.0:
        times.append(1.0)
    return times


def _animate(tag: str, attrib: dict[str, str], frames: tuple[float, ...], values: list[str], frame_count: int) -> Element:
    """A SMIL animation through ``values`` at the kept ``frames`` (the last value held to the end)."""
    times = key_times(frames, frame_count)
    held = values + [values[-1]] * (len(times) - len(values))
    keyed = {"keyTimes": ";".join(fmt(t, TIME_PLACES) for t in times), "values": ";".join(held)}
    return Element(tag, {**attrib, **keyed})


def _animate_opacity(keys: ShapeKeys, timing: dict[str, str], frame_count: int) -> list[Element]:
    """A shape shown and hidden in turns (an artist's blink layer, mouth shapes): discrete opacity steps."""
    steps = keys.track.opacity_steps()
    if len(steps) <= 1:
        return []
    # Each step begins half a frame early, so a player seeking to the frame's time (rounded
    # either way) lands inside it: a discrete animation has no in-between to forgive it.
    frames = tuple(max(f - 0.5, 0.0) for f, _ in steps)
    values = [fmt(v, 3) for _, v in steps]
    what = {"attributeName": "opacity", **timing, "calcMode": "discrete"}
    return [_animate("animate", what, frames, values, frame_count)]


def animated_svg_text(plan: KeyframePlan) -> Iterator[str]:
    """The plan as one SVG document, in pieces as it is made (deterministic: same plan, same
    text); paths morph, so a plan whose shapes move through transforms (``motion=True``) is refused."""
    if any(keys.motion is not None for keys in plan.shapes):
        raise ValueError("the animated SVG morphs paths: plan its keyframes with motion=False")
    tracks = plan.tracks
    roll = plan.rotation
    count = tracks.frame_count
    first = Drawing(tracks.width, tracks.height, (), tracks.title, float(roll.values[0]), tracks.pivot)
    yield svg_start(first)
    head = head_attributes(first, MAX_ANGLE_PLACES, PIVOT_PLACES)
    dur = fmt(count / tracks.fps, TIME_PLACES)
    timing = {"dur": f"{dur}s", "repeatCount": "indefinite", "fill": "freeze", "calcMode": "linear"}
    if roll.static and not plan.shapes:
        yield start_tag("g", head, 1, empty=True)
    else:
        if not roll.static:
            angles = [rotate_value(float(v), tracks.pivot, MAX_ANGLE_PLACES, PIVOT_PLACES) for v in roll.values]
            head["transform"] = f"rotate({angles[0]})"
        yield start_tag("g", head, 1)
        if not roll.static:
            what = {"attributeName": "transform", "type": "rotate", **timing}
            yield from xml_lines(_animate("animateTransform", what, roll.frames, angles, count), 2)
        for part, members in part_runs(plan.shapes):
            yield start_tag("g", part_attributes(part), 2)
            for keys in members:
                yield from _shape_lines(keys, plan.places, timing, count)
            yield end_tag("g", 2)
        yield end_tag("g", 1)
    yield end_tag("svg", 0)


def _shape_lines(keys: ShapeKeys, places: int, timing: dict[str, str], frame_count: int) -> Iterator[str]:
    """One shape's gradients and its path, with its animations."""
    shape = keys.track.shape
    values = [keyframe_path_data(keys, k, places) for k in range(len(keys.frames))]
    animations = _animate_opacity(keys, timing, frame_count)
    if not keys.static:
        animations.append(_animate("animate", {"attributeName": "d", **timing}, keys.frames, values, frame_count))
    for server in paint_servers(shape):
        yield from xml_lines(server, 3)
    path = {"id": shape_id(shape), "d": values[0], **shape_attributes(shape)}
    yield from xml_lines(Element("path", path, tuple(animations)), 3)


def animated_svg(plan: KeyframePlan) -> bytes:
    """The whole document of :func:`animated_svg_text` (for a page that inlines it)."""
    return "".join(animated_svg_text(plan)).encode("utf-8")


def export_svg_anim(
    animation: Animation,
    path: str | Path,
    options: KeyframeOptions | None = None,
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write ``animation`` as one SMIL-animated SVG, as it is made; keyframes within
    ``options.tolerance`` px are dropped."""
    return export_plan(animation, path, options, progress, format="svg", encode=animated_svg_text)
