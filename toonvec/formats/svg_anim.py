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

from ..contracts import (
    Animation,
    Drawing,
    ExportReport,
    Op,
    PathOp,
    ProgressCallback,
    Recording,
)
from .keyframes import KeyframeOptions, KeyframePlan, ShapeKeys, split_contours
from .lottie import export_plan, part_runs
from .svg import (
    SVG_NS,
    fmt,
    head_group,
    part_group,
    path_data,
    rotate_value,
    shape_attributes,
    svg_root,
)

#: Decimal places of keyTimes and dur: finer than a millisecond in any clip.
TIME_PLACES = 6


def keyframe_recording(keys: ShapeKeys, index: int) -> Recording:
    """Kept keyframe ``index`` of a shape as pen calls: ``M``, a ``C`` per segment, ``Z`` if closed."""
    ops: list[PathOp] = []
    for layout, v, i, o in split_contours(keys.track.layout, keys.values[index]):
        pt = [(float(p[0]), float(p[1])) for p in v]
        cin = [(float(p[0]), float(p[1])) for p in i]
        cout = [(float(p[0]), float(p[1])) for p in o]
        ops.append(PathOp(Op.MOVE_TO, (pt[0],)))
        for k in range(1, layout.size):
            ops.append(PathOp(Op.CURVE_TO, (cout[k - 1], cin[k], pt[k])))
        if layout.closed:
            ops.append(PathOp(Op.CURVE_TO, (cout[-1], cin[0], pt[0])))
            ops.append(PathOp(Op.CLOSE_PATH))
    return tuple(ops)


def key_times(frames: tuple[int, ...], frame_count: int) -> list[float]:
    """keyTimes of the kept frames, plus 1 for the repeated last value."""
    times = [f / frame_count for f in frames]
    if times[-1] < 1.0:
        times.append(1.0)
    return times


def animated_svg(plan: KeyframePlan) -> bytes:
    """The plan as one SVG document (deterministic: same plan, same bytes)."""
    tracks = plan.tracks
    roll = plan.rotation
    first = Drawing(tracks.width, tracks.height, (), tracks.title, float(roll.values[0]), tracks.pivot)
    root = svg_root(first)
    head = head_group(root, first)
    dur = fmt(tracks.frame_count / tracks.fps, TIME_PLACES)
    timing = {"dur": f"{dur}s", "repeatCount": "indefinite", "fill": "freeze", "calcMode": "linear"}
    if not roll.static:
        times = key_times(roll.frames, tracks.frame_count)
        angles = [rotate_value(float(v), tracks.pivot) for v in roll.values]
        angles += [angles[-1]] * (len(times) - len(angles))
        head.set("transform", f"rotate({angles[0]})")
        etree.SubElement(
            head,
            f"{{{SVG_NS}}}animateTransform",
            attrib={
                "attributeName": "transform",
                "type": "rotate",
                **timing,
                "keyTimes": ";".join(fmt(t, TIME_PLACES) for t in times),
                "values": ";".join(angles),
            },
        )
    for part, members in part_runs(plan.shapes):
        group = part_group(head, part)
        for keys in members:
            shape = keys.track.shape
            values = [path_data(keyframe_recording(keys, k), plan.places) for k in range(len(keys.frames))]
            attrs = {"id": shape.name, "d": values[0], **shape_attributes(shape)}
            element = etree.SubElement(group, f"{{{SVG_NS}}}path", attrib=attrs)
            if keys.static:
                continue
            times = key_times(keys.frames, tracks.frame_count)
            values += [values[-1]] * (len(times) - len(values))
            etree.SubElement(
                element,
                f"{{{SVG_NS}}}animate",
                attrib={
                    "attributeName": "d",
                    **timing,
                    "keyTimes": ";".join(fmt(t, TIME_PLACES) for t in times),
                    "values": ";".join(values),
                },
            )
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def export_svg_anim(
    animation: Animation,
    path: str | Path,
    options: KeyframeOptions = KeyframeOptions(),
    progress: ProgressCallback | None = None,
) -> ExportReport:
    """Write ``animation`` as one SMIL-animated SVG; keyframes within ``options.tolerance`` px are dropped."""
    return export_plan(animation, path, format="svg", encode=animated_svg, tolerance=options.tolerance, progress=progress)
