"""An SVG file to a :class:`RigModel`: parse, name the parts, measure the rig, weigh the art."""

from __future__ import annotations

import math
import os
import re
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..contracts import Gradient, Shape
from ..errors import ModelError
from ..model.facemodel import FaceModel, default_oblique_weights
from .controls import (
    fitted_parameters,
    fitted_points,
    neutral_viseme,
    outline,
    viseme_measure,
)
from .drawer import RigArtwork, eye_clips, rig_shapes
from .model import RigModel
from .paint import IDENTITY, flat_colour
from .paint import Gradient as ArtGradient
from .parse import read_art
from .parts import EXPECTED, PARTS, Member, classify, looked_for, named_parts, normalise, present

#: The output group of shapes that belong to no part (they stay put).
STATIC_PART = "art"
#: How far outside the canvas a rig's point may lie, as a share of its size (a model file's bound).
CANVAS_MARGIN = 0.25
#: How far outside the canvas any art (a vertex, a gradient's point) may lie, in canvases: art
#: may bleed past the edge, but coordinates like 1e300 overflow the writers' arithmetic.
ART_MARGIN = 100.0
#: The canvas a rig may have, a side in pixels: a face model file's bounds.
MIN_CANVAS, MAX_CANVAS = 16, 4096


def load_rig(path: str | os.PathLike[str], *, reference: FaceModel) -> RigModel:
    """The rig of the SVG at ``path``; ``reference`` supplies the points of parts not drawn."""
    source = os.fspath(path)
    art = read_art(source)
    if not all(MIN_CANVAS <= side <= MAX_CANVAS for side in (art.width, art.height)):
        raise ModelError(f"the canvas is {art.width:.6g}x{art.height:.6g} px (as a browser shows it); a face "
                         f"model's is {MIN_CANVAS} to {MAX_CANVAS} px a side (set the SVG's width and height)",
                         path=source)
    members = [m for m in (classify(s) for s in art.shapes) if not m.shape.hidden or _swapped(m)]
    found = present(members)
    if not found:
        named = named_parts(art.names)
        if named:
            more = f" and {len(named) - 5} more" if len(named) > 5 else ""
            raise ModelError(f"the face parts it names ({', '.join(named[:5])}{more}) hold nothing drawn "
                             "(empty, hidden, of no size, or under a scale of 0)", path=source)
        raise ModelError(f"no face part is named in the SVG; toonvec looks for {looked_for()}", path=source)
    warnings = list(art.warnings)
    missing = [p for p in EXPECTED if p not in found]
    if missing:
        warnings.append(f"no {', '.join(missing)} in the drawing: the rest is animated")
    loose = [m.shape.key for m in members if m.part is None and m.role != "stay"]
    if loose:
        more = f" and {len(loose) - 5} more" if len(loose) > 5 else ""
        verb = "belongs to no face part and stays" if len(loose) == 1 else "belong to no face part and stay"
        warnings.append(f"{', '.join(loose[:5])}{more} {verb} put")
    for m in members:
        warnings.extend(f"{m.shape.key}: {problem}" for problem in m.shape.paint.problems)
    for m in members:
        if not _on_canvas([p for op in m.shape.path for p in op.points], art.width, art.height, ART_MARGIN):
            raise ModelError(f"{m.shape.key} lies far outside the {art.width:g}x{art.height:g} canvas "
                             f"(over {ART_MARGIN:g} canvases away)", path=source)
    points, scale = fitted_points(members, reference)
    if not all(math.isfinite(v) for p in points.values() for v in p):
        raise ModelError("the face parts' geometry gives no usable rig", path=source)
    width, height = art.width, art.height
    for name, (x, y) in points.items():  # as for a model file: the rig must be drawn on its canvas
        if not _on_canvas([(x, y)], width, height, CANVAS_MARGIN):
            raise ModelError(f"the rig's point {name} ({x:.6g}, {y:.6g}) is far outside the "
                             f"{width:g}x{height:g} canvas", path=source)
    if math.dist(points["3.5"], points["3.6"]) <= 1e-6:
        raise ModelError("the two eyes' pupils coincide", path=source)
    parameters = fitted_parameters(points, members, reference, scale)
    shapes = _unique_names([_shape(m, source, (width, height)) for m in members])
    rigged = rig_shapes(members, shapes, points)
    visemes = [m for m in members if m.role.startswith("viseme:")]
    mouths = {role: viseme_measure([m for m in visemes if m.role == role]) for role in {m.role for m in visemes}}
    artwork = RigArtwork(rigged, dict(points), eye_clips(rigged), mouths, neutral_viseme(visemes) if visemes else "")
    name = re.sub(r"[^A-Za-z0-9_.-]", "-", Path(source).stem)[:40] or "drawing"
    return RigModel(name=name, description=f"drawn in {Path(source).name}", width=max(1, round(art.width)),
                    height=max(1, round(art.height)), points=points, parameters=parameters,
                    oblique_weights=default_oblique_weights(), style=reference.style, source=source,
                    artwork=artwork, warnings=tuple(dict.fromkeys(warnings)))


def _shape(member: Member, source: str, canvas: tuple[float, float]) -> Shape:
    """The contracts' shape of one art element: its paint, in the part it animates with."""
    s, paint = member.shape, member.shape.paint
    width = paint.width * s.ctm.mean_scale
    if not width <= max(canvas):  # a stroke wider than the canvas (1e308): the writers' numbers overflow
        raise ModelError(f"{s.key}: its stroke width ({width:.6g} px) is wider than the "
                         f"{canvas[0]:g}x{canvas[1]:g} canvas", path=source)
    stroke = paint.stroke if paint.stroke and width > 0 else None
    fill = paint.fill
    opacity = paint.opacity * (paint.fill_opacity if fill else paint.stroke_opacity)
    if _swapped(member) and opacity == 0:  # hidden in the file (toonvec's own output does so): the rig shows it
        opacity = 1.0
    local = s.ctm.inverted()  # the bounding box is taken in the element's own user space
    ctm = s.ctm if local is not None else IDENTITY
    pts = outline([s.path])
    if local is not None and len(pts):
        pts = pts @ np.array([[local.a, local.b], [local.c, local.d]]) + (local.e, local.f)
    (x0, y0), (x1, y1) = (pts.min(0), pts.max(0)) if len(pts) else ((0.0, 0.0), (1.0, 1.0))
    box = (float(x0), float(y0), float(x1), float(y1))

    def gradient(g: ArtGradient | None) -> Gradient | None:
        if g is None:
            return None
        start, end = g.placed(ctm, box)
        if not _on_canvas([start, end], *canvas, ART_MARGIN):  # a gradientTransform like scale(1e308)
            raise ModelError(f"{s.key}: its gradient's coordinates are out of range", path=source)
        a = (float(start[0]), float(start[1]))
        if math.dist(start, end) < 1e-9:  # SVG paints a zero-length gradient in its last stop's colour
            last = g.stops[-1]
            return Gradient(g.kind, a, (a[0] + 1.0, a[1]), ((0.0, *last[1:]), (1.0, *last[1:])))
        return Gradient(g.kind, a, (float(end[0]), float(end[1])), g.stops)

    own = [n for n in s.names[0] if n != s.key] if s.names else []
    if not own and member.role.startswith("viseme:"):  # keep the mouth shape's name on its own element
        own = [n for level in s.names for n in level if normalise(n) == member.role.partition(":")[2]][:1]
    label = "".join(ch for ch in own[0] if ch.isprintable())[:80] if own else ""
    fill_gradient = gradient(paint.fill_gradient) if fill else None
    stroke_gradient = gradient(paint.stroke_gradient) if stroke else None
    if fill_gradient is not None:  # the plain colour is the gradient's mean (a degenerate one's changed)
        fill = flat_colour(ArtGradient(fill_gradient.kind, fill_gradient.stops))
    if stroke_gradient is not None:
        stroke = flat_colour(ArtGradient(stroke_gradient.kind, stroke_gradient.stops))
    return Shape(part=member.part or STATIC_PART, name=s.key, path=s.path, fill=fill, stroke=stroke, label=label,
                 stroke_width=width if stroke else 0.0, opacity=opacity,
                 fill_gradient=fill_gradient, stroke_gradient=stroke_gradient)


def _on_canvas(points, width: float, height: float, margin: float) -> bool:
    """Whether every point is finite and within ``margin`` canvases of the canvas."""
    return all(-margin * width <= x <= (1 + margin) * width and -margin * height <= y <= (1 + margin) * height
               for x, y in points)


def _swapped(member: Member) -> bool:
    """A swap layer: shown and hidden by the rig, whatever the file shows."""
    return member.role == "blink" or member.role.startswith("viseme:")


def _unique_names(shapes: list[Shape]) -> list[Shape]:
    """Shape names that no output group uses (``head``, the parts, ``art``): ids stay unique in SVG."""
    groups = {"head", STATIC_PART, *PARTS}
    taken = groups | {s.name for s in shapes}
    out = []
    for shape in shapes:
        if shape.name in groups:
            name, n = f"{shape.name}-shape", 1
            while name in taken:
                n += 1
                name = f"{shape.name}-shape-{n}"
            taken.add(name)
            shape = replace(shape, name=name)
        out.append(shape)
    return out
