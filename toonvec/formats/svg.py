"""Static SVG: one labelled group per face part, true cubic ``C`` commands.

Written as text by a small serialiser of its own rather than an XML tree, so the animated SVG
can stream a long clip (one shape at a time) instead of holding its whole tree and then its
whole text (2 GB at 36,000 frames). The output is what lxml's pretty printer wrote before,
byte for byte: two spaces an indentation level, attributes in the order given, every attribute
and text node escaped here (``&``, ``<``, ``>``, quotes and line breaks in attributes), and a
string that XML cannot hold (control characters) refused, as lxml refused it. Output is
deterministic: ids come from part and shape names, numbers from one formatter.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

from ..atomic import write_bytes_atomic
from ..contracts import Drawing, Gradient, Point, Recording, Shape
from ..draw.pens import replay

SVG_NS = "http://www.w3.org/2000/svg"
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
#: Decimal places of coordinates: 1/100 px is far below what any screen shows.
PLACES = 2
XML_DECLARATION = "<?xml version='1.0' encoding='UTF-8'?>\n"
#: A string XML 1.0 can hold: its characters are all in the spec's ``Char`` production.
_XML_TEXT = re.compile("[\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]*")
_ATTRIBUTE_ESCAPES = (("&", "&amp;"), ("<", "&lt;"), (">", "&gt;"), ('"', "&quot;"),
                      ("\n", "&#10;"), ("\r", "&#13;"), ("\t", "&#9;"))
_TEXT_ESCAPES = (("&", "&amp;"), ("<", "&lt;"), (">", "&gt;"), ("\r", "&#13;"))


def fmt(value: float, places: int = PLACES) -> str:
    """The one number formatter: fixed places, no trailing zeros, never ``-0``."""
    text = f"{value:.{places}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _escape(text: str, escapes: tuple[tuple[str, str], ...]) -> str:
    if _XML_TEXT.fullmatch(text) is None:
        raise ValueError("All strings must be XML compatible: Unicode or ASCII, no NULL bytes or control characters")
    for char, entity in escapes:
        if char in text:
            text = text.replace(char, entity)
    return text


@dataclass(frozen=True, slots=True)
class Element:
    """One element to write: a tag (``prefix:name`` for Inkscape's), attributes in order, and
    either children or text."""

    tag: str
    attrs: Mapping[str, str]
    children: tuple[Element, ...] = ()
    text: str | None = None


def start_tag(tag: str, attrs: Mapping[str, str], depth: int, *, empty: bool = False) -> str:
    """The line opening an element at ``depth`` (``empty``: one that closes itself)."""
    written = "".join(f' {name}="{_escape(value, _ATTRIBUTE_ESCAPES)}"' for name, value in attrs.items())
    return f"{'  ' * depth}<{tag}{written}{'/' if empty else ''}>\n"


def end_tag(tag: str, depth: int) -> str:
    return f"{'  ' * depth}</{tag}>\n"


def xml_lines(element: Element, depth: int) -> Iterator[str]:
    """``element`` as indented lines of XML."""
    if element.text is not None:
        yield f"{start_tag(element.tag, element.attrs, depth)[:-1]}{_escape(element.text, _TEXT_ESCAPES)}</{element.tag}>\n"
    elif element.children:
        yield start_tag(element.tag, element.attrs, depth)
        for child in element.children:
            yield from xml_lines(child, depth + 1)
        yield end_tag(element.tag, depth)
    else:
        yield start_tag(element.tag, element.attrs, depth, empty=True)


class PathDataPen:
    """A pen that writes SVG path data: absolute commands only, one per pen call (never shortened)."""

    def __init__(self, places: int = PLACES) -> None:
        self._places = places
        self._parts: list[str] = []

    def _command(self, letter: str, *points: Point) -> None:
        coords = " ".join(f"{fmt(x, self._places)} {fmt(y, self._places)}" for x, y in points)
        self._parts.append(f"{letter}{coords}")

    def move_to(self, p: Point) -> None:
        self._command("M", p)

    def line_to(self, p: Point) -> None:
        self._command("L", p)

    def curve_to(self, c1: Point, c2: Point, p: Point) -> None:
        self._command("C", c1, c2, p)

    def close_path(self) -> None:
        self._command("Z")

    def data(self) -> str:
        return " ".join(self._parts)


def path_data(recording: Recording, places: int = PLACES) -> str:
    """SVG path data of a recording (see :class:`PathDataPen`)."""
    pen = PathDataPen(places)
    replay(recording, pen)
    return pen.data()


def shape_attributes(shape: Shape) -> dict[str, str]:
    """Paint attributes of one shape (shared with the animated SVG backend)."""
    attrs = {"fill": _paint(shape, "fill", shape.fill_gradient) if shape.fill else "none"}
    if shape.opacity < 1:
        attrs["opacity"] = fmt(shape.opacity, 3)
    if shape.label:
        attrs["inkscape:label"] = shape.label
    if shape.stroke and shape.stroke_width > 0:
        attrs.update(
            {
                "stroke": _paint(shape, "stroke", shape.stroke_gradient),
                "stroke-width": fmt(shape.stroke_width),
                "stroke-linecap": "round",
                "stroke-linejoin": "round",
            }
        )
    return attrs


def _paint(shape: Shape, kind: str, gradient: Gradient | None) -> str:
    return f"url(#{shape.name}-{kind}-gradient)" if gradient is not None else str(getattr(shape, kind))


def paint_servers(shape: Shape) -> list[Element]:
    """The gradients a shape paints with, as elements its ``url(#...)`` finds (put before it)."""
    servers = []
    for kind, gradient in (("fill", shape.fill_gradient), ("stroke", shape.stroke_gradient)):
        if gradient is None or (kind == "fill" and not shape.fill) or (kind == "stroke" and not shape.stroke):
            continue
        (sx, sy), (ex, ey) = gradient.start, gradient.end
        if gradient.kind == "linear":
            tag, coords = "linearGradient", {"x1": sx, "y1": sy, "x2": ex, "y2": ey}
        else:
            tag, coords = "radialGradient", {"cx": sx, "cy": sy, "r": ((ex - sx) ** 2 + (ey - sy) ** 2) ** 0.5}
        stops = []
        for offset, colour, opacity in gradient.stops:
            stop = {"offset": fmt(offset, 4), "stop-color": colour}
            if opacity < 1:
                stop["stop-opacity"] = fmt(opacity, 3)
            stops.append(Element("stop", stop))
        attrs = {"id": f"{shape.name}-{kind}-gradient", "gradientUnits": "userSpaceOnUse",
                 **{k: fmt(v, 3) for k, v in coords.items()}}
        servers.append(Element(tag, attrs, tuple(stops)))
    return servers


def svg_start(drawing: Drawing) -> str:
    """The declaration, the ``<svg>`` start tag sized to the drawing, and its title."""
    attrs = {"xmlns": SVG_NS, "xmlns:inkscape": INKSCAPE_NS, "width": str(drawing.width),
             "height": str(drawing.height), "viewBox": f"0 0 {drawing.width} {drawing.height}", "version": "1.1"}
    title = "".join(xml_lines(Element("title", {}, text=f"toonvec: {drawing.title}"), 1)) if drawing.title else ""
    return XML_DECLARATION + start_tag("svg", attrs, 0) + title


def shape_id(shape: Shape) -> str:
    """A path's id: the shape's name, unless that is its part's name, which the part's group has
    (a model's ``beard`` shape in the ``beard`` part would give the document two ``id="beard"``)."""
    return f"{shape.name}-shape" if shape.name == shape.part else shape.name


def part_attributes(part: str) -> dict[str, str]:
    """A group that vector editors (Inkscape, Illustrator via id) show as a named layer."""
    return {"id": part, "inkscape:groupmode": "layer", "inkscape:label": part}


def rotate_value(angle: float, pivot: tuple[float, float], places: int = 3, pivot_places: int = 3) -> str:
    """An SVG rotation about a point (also the value syntax of ``animateTransform``), the angle
    to ``places`` and the point to ``pivot_places`` (a planned roll and pivot are rounded already)."""
    return f"{fmt(angle, places)} {fmt(pivot[0], pivot_places)} {fmt(pivot[1], pivot_places)}"


def head_attributes(drawing: Drawing, places: int = 3, pivot_places: int = 3) -> dict[str, str]:
    """The group that holds every part and carries the head's roll (as :func:`rotate_value`)."""
    attrs = {"id": "head"}
    if drawing.rotation:
        attrs["transform"] = f"rotate({rotate_value(drawing.rotation, drawing.pivot, places, pivot_places)})"
    return attrs


def drawing_to_svg(drawing: Drawing) -> bytes:
    """The drawing as a standalone SVG document."""
    parts: dict[str, list[Element]] = {}  # a part split by another part is still one group
    for shape in drawing.shapes:
        attrs = {"id": shape_id(shape), "d": path_data(shape.path), **shape_attributes(shape)}
        parts.setdefault(shape.part, []).extend([*paint_servers(shape), Element("path", attrs)])
    groups = tuple(Element("g", part_attributes(part), tuple(members)) for part, members in parts.items())
    head = "".join(xml_lines(Element("g", head_attributes(drawing), groups), 1))
    return (svg_start(drawing) + head + end_tag("svg", 0)).encode("utf-8")


def write_svg(drawing: Drawing, path: str | Path) -> None:
    write_bytes_atomic(path, drawing_to_svg(drawing))
