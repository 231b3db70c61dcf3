"""Animated SVG: every moving path morphs through SMIL ``<animate attributeName="d">``.

Written from the same keyframe plan as Lottie (same kept frames, same
rounded numbers), so the two formats show the same geometry. Every value of
one path has the same command sequence (``M``, one absolute ``C`` per
segment, straight ones included, then ``Z``), which Chromium needs to
interpolate rather than jump. The base ``d`` is frame 0, what renderers
without SMIL (resvg, CairoSVG, Inkscape) draw. Timing follows FORMATS.md
section 4: keyTime = frame / frame count, ``dur`` = frame count / fps, and the
last value is repeated at keyTime 1. Nothing external, no script: the file
plays inside ``<img>`` too.
"""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from ..contracts import Animation, Drawing, ExportReport, ProgressCallback
from .plan import KeyframeOptions, KeyframePlan, ShapeKeys, export_plan, part_runs
from .svg import (
    SVG_NS,
    PathDataPen,
    fmt,
    head_group,
    paint_servers,
    part_group,
    rotate_value,
    shape_attributes,
    svg_root,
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


def _animate(
    parent: etree._Element, tag: str, attrib: dict[str, str], frames: tuple[float, ...], values: list[str], frame_count: int
) -> None:
    """A SMIL animation of ``parent`` through ``values`` at the kept ``frames`` (the last value held to the end)."""
    times = key_times(frames, frame_count)
    held = values + [values[-1]] * (len(times) - len(values))
    keyed = {"keyTimes": ";".join(fmt(t, TIME_PLACES) for t in times), "values": ";".join(held)}
    etree.SubElement(parent, f"{{{SVG_NS}}}{tag}", attrib={**attrib, **keyed})


def _animate_opacity(element: etree._Element, keys: ShapeKeys, timing: dict[str, str], frame_count: int) -> None:
    """A shape shown and hidden in turns (an artist's blink layer, mouth shapes): discrete opacity steps."""
    steps = keys.track.opacity_steps()
    if len(steps) > 1:
        # Each step begins half a frame early, so a player seeking to the frame's time (rounded
        # either way) lands inside it: a discrete animation has no in-between to forgive it.
        frames = tuple(max(f - 0.5, 0.0) for f, _ in steps)
        values = [fmt(v, 3) for _, v in steps]
        what = {"attributeName": "opacity", **timing, "calcMode": "discrete"}
        _animate(element, "animate", what, frames, values, frame_count)


def animated_svg(plan: KeyframePlan) -> bytes:
    """The plan as one SVG document (deterministic: same plan, same bytes); paths morph, so a
    plan whose shapes move through transforms (``motion=True``) is refused."""
    if any(keys.motion is not None for keys in plan.shapes):
        raise ValueError("the animated SVG morphs paths: plan its keyframes with motion=False")
    tracks = plan.tracks
    roll = plan.rotation
    first = Drawing(tracks.width, tracks.height, (), tracks.title, float(roll.values[0]), tracks.pivot)
    root = svg_root(first)
    head = head_group(root, first)
    dur = fmt(tracks.frame_count / tracks.fps, TIME_PLACES)
    timing = {"dur": f"{dur}s", "repeatCount": "indefinite", "fill": "freeze", "calcMode": "linear"}
    if not roll.static:
        angles = [rotate_value(float(v), tracks.pivot) for v in roll.values]
        head.set("transform", f"rotate({angles[0]})")
        what = {"attributeName": "transform", "type": "rotate"}
        _animate(head, "animateTransform", {**what, **timing}, roll.frames, angles, tracks.frame_count)
    for part, members in part_runs(plan.shapes):
        group = part_group(head, part)
        for keys in members:
            shape = keys.track.shape
            values = [keyframe_path_data(keys, k, plan.places) for k in range(len(keys.frames))]
            attrs = {"id": shape.name, "d": values[0], **shape_attributes(shape)}
            paint_servers(group, shape)
            element = etree.SubElement(group, f"{{{SVG_NS}}}path", attrib=attrs)
            _animate_opacity(element, keys, timing, tracks.frame_count)
            if keys.static:
                continue
            _animate(element, "animate", {"attributeName": "d", **timing}, keys.frames, values, tracks.frame_count)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def export_svg_anim(
    animation: Animation,
    path: str | Path,
    options: KeyframeOptions | None = None,
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write ``animation`` as one SMIL-animated SVG; keyframes within ``options.tolerance`` px are dropped."""
    return export_plan(animation, path, options, progress, format="svg", encode=animated_svg)
