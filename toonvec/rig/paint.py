"""Paint of the art: colours, opacities, caps and joins, gradients, with SVG's inheritance.

Colours come out as ``#rrggbb`` (what every backend takes) whatever the file
wrote: ``#rgb``, ``rgb()``, the common CSS names, ``currentColor``. A gradient
keeps its stops and coordinates; the shape's plain colour is the gradient's
mean (see :func:`flat_colour`), for a backend that paints no gradients.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, replace

from ..contracts import Point
from ..geometry import Affine
from .pathdata import PathSyntaxError, numbers, parse_transform

#: The transform of an element that has none.
IDENTITY = Affine()

#: The CSS colour names artists' files use most (the rest are read as black, with a warning).
NAMED = {
    "black": "#000000", "white": "#ffffff", "red": "#ff0000", "green": "#008000", "blue": "#0000ff",
    "yellow": "#ffff00", "orange": "#ffa500", "pink": "#ffc0cb", "purple": "#800080", "brown": "#a52a2a",
    "gray": "#808080", "grey": "#808080", "silver": "#c0c0c0", "maroon": "#800000", "navy": "#000080",
    "teal": "#008080", "olive": "#808000", "lime": "#00ff00", "aqua": "#00ffff", "cyan": "#00ffff",
    "fuchsia": "#ff00ff", "magenta": "#ff00ff", "tan": "#d2b48c", "beige": "#f5f5dc", "salmon": "#fa8072",
    "darkred": "#8b0000", "peachpuff": "#ffdab9", "wheat": "#f5deb3", "ivory": "#fffff0",
}
INHERITED = ("fill", "stroke", "stroke-width", "stroke-linecap", "stroke-linejoin", "fill-opacity",
             "stroke-opacity", "color")


@dataclass(frozen=True, slots=True)
class Gradient:
    """A linear or radial gradient as the file defines it: stops (offset 0..1, ``#rrggbb``,
    opacity), its coordinates (``x1 y1 x2 y2`` or ``cx cy r``, fractions when ``bounding_box``),
    and its ``gradientTransform``."""

    kind: str
    stops: tuple[tuple[float, str, float], ...]
    coords: tuple[float, ...] = ()
    bounding_box: bool = True
    transform: Affine = IDENTITY

    def placed(self, ctm: Affine, box: tuple[float, float, float, float]) -> tuple[Point, Point]:
        """Its two points on the canvas (linear: start, end; radial: centre, a point at the radius
        across), for an element with transform ``ctm`` and bounding box ``box`` in its own user
        space (where ``objectBoundingBox`` fractions are taken, so a rotated element's gradient turns)."""
        if self.kind == "linear":
            a, b = (self.coords[0], self.coords[1]), (self.coords[2], self.coords[3])
        else:
            cx, cy, r = self.coords
            a, b = (cx, cy), (cx + r, cy)
        a, b = self.transform.apply(a), self.transform.apply(b)
        if self.bounding_box:
            x0, y0, x1, y1 = box
            a, b = (x0 + a[0] * (x1 - x0), y0 + a[1] * (y1 - y0)), (x0 + b[0] * (x1 - x0), y0 + b[1] * (y1 - y0))
        return ctm.apply(a), ctm.apply(b)


@dataclass(frozen=True, slots=True)
class Paint:
    """What an element paints with, after inheritance (SVG's initial values by default)."""

    fill: str | None = "#000000"
    stroke: str | None = None
    width: float = 1.0
    opacity: float = 1.0
    fill_opacity: float = 1.0
    stroke_opacity: float = 1.0
    cap: str = "butt"
    join: str = "miter"
    colour: str = "#000000"
    fill_gradient: Gradient | None = None
    stroke_gradient: Gradient | None = None
    problems: tuple[str, ...] = ()


def inherited_paint(parent: Paint, style: dict[str, str], gradients: dict[str, object], _transform=None) -> Paint:
    """The paint of an element whose own declarations are ``style``, inside ``parent``'s."""
    paint = parent
    problems: list[str] = []
    if "color" in style:
        c = colour(style["color"], parent.colour)
        if c == "":
            problems.append(f"color {style['color'].strip()[:30]!r} is not understood; currentColor stays as it was")
        paint = replace(paint, colour=c or parent.colour)
    for key in ("fill", "stroke"):
        if key not in style:
            continue
        value = style[key].strip()
        grad = _gradient_ref(value, gradients)
        if grad is not None:
            paint = _painted(paint, key, flat_colour(grad), grad)
            continue
        if value.startswith("url("):
            fallback = value.partition(")")[2].strip()
            value = fallback or "none"
            problems.append(f"{key} refers to a paint server toonvec does not read")
        c = colour(value, paint.colour)
        if _translucent(value):
            problems.append(f"{key} {value[:30]!r}: the colour's alpha is not read (use {key}-opacity); drawn opaque")
        if c == "":
            problems.append(f"{key} colour {value[:30]!r} is not understood; drawn black")
            c = "#000000"
        paint = _painted(paint, key, c, None)
    if "stroke-width" in style:
        w = _number(style["stroke-width"])
        if w is not None and w >= 0:
            paint = replace(paint, width=w)
    fill_alpha = _unit(style["fill-opacity"]) if "fill-opacity" in style else None
    if fill_alpha is not None:
        paint = replace(paint, fill_opacity=fill_alpha)
    stroke_alpha = _unit(style["stroke-opacity"]) if "stroke-opacity" in style else None
    if stroke_alpha is not None:
        paint = replace(paint, stroke_opacity=stroke_alpha)
    if "opacity" in style:  # not inherited: it multiplies down the tree
        v = _unit(style["opacity"])
        if v is not None:
            paint = replace(paint, opacity=parent.opacity * v)
    if style.get("stroke-linecap") in ("butt", "round", "square"):
        paint = replace(paint, cap=style["stroke-linecap"])
    if style.get("stroke-linejoin") in ("miter", "round", "bevel", "miter-clip", "arcs"):
        paint = replace(paint, join="miter" if style["stroke-linejoin"] in ("miter-clip", "arcs") else style["stroke-linejoin"])
    return replace(paint, problems=tuple(problems)) if problems else replace(paint, problems=())


def _painted(paint: Paint, key: str, value: str | None, gradient: Gradient | None) -> Paint:
    """``paint`` with its fill (``key`` "fill") or stroke set to a colour and gradient."""
    if key == "fill":
        return replace(paint, fill=value, fill_gradient=gradient)
    return replace(paint, stroke=value, stroke_gradient=gradient)


def colour(value: str, current: str) -> str | None:
    """``#rrggbb``, ``None`` for ``none``, or ``""`` when the value is not a colour toonvec reads."""
    v = value.strip().lower()
    if v in ("none", "transparent"):
        return None
    if v == "currentcolor":
        return current
    if re.fullmatch(r"#[0-9a-f]{6}(?:[0-9a-f]{2})?", v):  # an alpha (#rrggbbaa) is warned about by the caller
        return v[:7]
    if re.fullmatch(r"#[0-9a-f]{3,4}", v):
        return "#" + "".join(ch * 2 for ch in v[1:4])
    match = re.fullmatch(r"rgba?\(([^)]*)\)", v)
    if match:
        parts = _channels(match.group(1))
        if len(parts) >= 3:
            try:
                rgb = [float(p[:-1]) * 2.55 if p.endswith("%") else float(p) for p in parts[:3]]
            except ValueError:
                return ""
            return "#" + "".join(f"{max(0, min(255, round(c))):02x}" for c in rgb)
    return NAMED.get(v, "")


def _translucent(value: str) -> bool:
    """An ``rgba()``/``#rrggbbaa`` colour whose alpha is below 1 (toonvec keeps only the colour)."""
    v = value.strip().lower()
    match = re.fullmatch(r"rgba?\(([^)]*)\)", v)
    if match:
        parts = _channels(match.group(1))
        alpha = _unit(parts[3]) if len(parts) > 3 else None
        return alpha is not None and alpha < 1
    return (bool(re.fullmatch(r"#[0-9a-f]{8}", v)) and v[7:] != "ff") or (len(v) == 5 and v[4] != "f")


def _channels(text: str) -> list[str]:
    """``rgb()``'s channels, comma- or (CSS 4) space-separated, the alpha after ``/`` or a comma."""
    return [p for p in re.split(r"[\s,/]+", text.strip()) if p]


def flat_colour(gradient: Gradient) -> str:
    """The gradient's mean colour over its length (what a backend without gradients paints)."""
    stops = gradient.stops
    total = [0.0, 0.0, 0.0]
    weight = 0.0
    for (o0, c0, _), (o1, c1, _) in itertools.pairwise(stops):
        span = max(o1 - o0, 0.0)
        for i in range(3):
            total[i] += span * (int(c0[1 + 2 * i : 3 + 2 * i], 16) + int(c1[1 + 2 * i : 3 + 2 * i], 16)) / 2
        weight += span
    if weight <= 0:
        return stops[0][1]
    return "#" + "".join(f"{round(t / weight):02x}" for t in total)


def read_gradients(root) -> dict[str, object]:
    """Every gradient with at least two stops, by id (stops inherited through ``xlink:href``)."""
    raw: dict[str, tuple[str, list[tuple[float, str, float]], str | None]] = {}
    for element in root.iter():
        tag = element.tag.rpartition("}")[2] if isinstance(element.tag, str) else ""
        if tag not in ("linearGradient", "radialGradient") or not element.get("id"):
            continue
        stops: list[tuple[float, str, float]] = []
        for stop in element:
            if not isinstance(stop.tag, str) or not stop.tag.endswith("stop"):
                continue
            props = dict(stop.attrib)
            for declaration in (stop.get("style") or "").split(";"):
                k, _, v = declaration.partition(":")
                if v.strip():
                    props[k.strip()] = v.strip()
            offset = _unit(props.get("offset", "0")) or 0.0
            c = colour(props.get("stop-color", "black"), "#000000") or "#000000"
            stops.append((max(offset, stops[-1][0] if stops else 0.0), c, _unit(props.get("stop-opacity", "1")) or 0.0))
        href = element.get("{http://www.w3.org/1999/xlink}href") or element.get("href")
        raw[element.get("id")] = (element, stops, href[1:] if href and href.startswith("#") else None)
    out: dict[str, object] = {}
    for ident, (element, stops, href) in raw.items():
        seen = {ident}
        while not stops and href in raw and href not in seen:
            seen.add(href)
            stops, href = raw[href][1], raw[href][2]
        if len(stops) >= 2:
            out[ident] = _geometry(element, tuple(stops))
    return out


def _geometry(element, stops: tuple[tuple[float, str, float], ...]) -> Gradient:
    """A gradient element's coordinates (SVG's defaults where left out) and transform."""
    linear = element.tag.endswith("linearGradient")
    user = element.get("gradientUnits") == "userSpaceOnUse"
    defaults = {"x1": 0.0, "y1": 0.0, "x2": 1.0, "y2": 0.0} if linear else {"cx": 0.5, "cy": 0.5, "r": 0.5}
    coords = []
    for name, default in defaults.items():
        text = (element.get(name) or "").strip()
        value = _number(text[:-1]) if text.endswith("%") else _number(text) if text else None
        coords.append(default if value is None else value / 100 if text.endswith("%") else value)
    try:
        transform = parse_transform(element.get("gradientTransform") or "")
    except PathSyntaxError:
        transform = Affine()
    return Gradient("linear" if linear else "radial", stops, tuple(coords), not user, transform)


def _gradient_ref(value: str, gradients: dict[str, object]) -> Gradient | None:
    match = re.match(r"url\(\s*['\"]?#([^'\")]+)['\"]?\s*\)", value)
    found = gradients.get(match.group(1)) if match else None
    return found if isinstance(found, Gradient) else None


def _number(text: str) -> float | None:
    try:
        values = numbers(re.sub(r"[a-zA-Z]+\s*$", "", text.strip()))
    except PathSyntaxError:
        return None
    return values[0] if values else None


def _unit(text: str) -> float | None:
    """An opacity or offset: a number or a percentage, clamped to 0..1."""
    t = text.strip()
    value = _number(t[:-1]) if t.endswith("%") else _number(t)
    if value is None:
        return None
    if t.endswith("%"):
        value /= 100.0
    return max(0.0, min(1.0, value))
