"""Static SVG: one labelled group per face part, true cubic ``C`` commands.

Written with lxml rather than svgwrite: lxml escapes every attribute and text
node itself, needs no monkey-patching of the standard library (svgwrite
patches its XML serializer at import and is no longer maintained), and is
what the project already uses to parse SVG safely. Output is deterministic:
ids come from part and shape names, numbers from one formatter.
"""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from ..atomic import write_bytes_atomic
from ..contracts import Drawing, Gradient, Point, Recording, Shape
from ..draw.pens import replay

SVG_NS = "http://www.w3.org/2000/svg"
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
NSMAP = {None: SVG_NS, "inkscape": INKSCAPE_NS}
#: Decimal places of coordinates: 1/100 px is far below what any screen shows.
PLACES = 2


def fmt(value: float, places: int = PLACES) -> str:
    """The one number formatter: fixed places, no trailing zeros, never ``-0``."""
    text = f"{value:.{places}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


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
        attrs[f"{{{INKSCAPE_NS}}}label"] = shape.label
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


def paint_servers(parent: etree._Element, shape: Shape) -> None:
    """The gradients a shape paints with, as elements its ``url(#...)`` finds (put before it)."""
    for kind, gradient in (("fill", shape.fill_gradient), ("stroke", shape.stroke_gradient)):
        if gradient is None or (kind == "fill" and not shape.fill) or (kind == "stroke" and not shape.stroke):
            continue
        (sx, sy), (ex, ey) = gradient.start, gradient.end
        if gradient.kind == "linear":
            tag, coords = "linearGradient", {"x1": sx, "y1": sy, "x2": ex, "y2": ey}
        else:
            tag, coords = "radialGradient", {"cx": sx, "cy": sy, "r": ((ex - sx) ** 2 + (ey - sy) ** 2) ** 0.5}
        element = etree.SubElement(parent, f"{{{SVG_NS}}}{tag}", attrib={
            "id": f"{shape.name}-{kind}-gradient", "gradientUnits": "userSpaceOnUse",
            **{k: fmt(v, 3) for k, v in coords.items()}})
        for offset, colour, opacity in gradient.stops:
            stop = {"offset": fmt(offset, 4), "stop-color": colour}
            if opacity < 1:
                stop["stop-opacity"] = fmt(opacity, 3)
            etree.SubElement(element, f"{{{SVG_NS}}}stop", attrib=stop)


def svg_root(drawing: Drawing) -> etree._Element:
    """The ``<svg>`` element with its title, sized to the drawing."""
    root = etree.Element(
        f"{{{SVG_NS}}}svg",
        nsmap=NSMAP,
        attrib={
            "width": str(drawing.width),
            "height": str(drawing.height),
            "viewBox": f"0 0 {drawing.width} {drawing.height}",
            "version": "1.1",
        },
    )
    if drawing.title:
        etree.SubElement(root, f"{{{SVG_NS}}}title").text = f"toonvec: {drawing.title}"
    return root


def part_group(parent: etree._Element, part: str) -> etree._Element:
    """A group that vector editors (Inkscape, Illustrator via id) show as a named layer."""
    return etree.SubElement(
        parent,
        f"{{{SVG_NS}}}g",
        attrib={"id": part, f"{{{INKSCAPE_NS}}}groupmode": "layer", f"{{{INKSCAPE_NS}}}label": part},
    )


def rotate_value(angle: float, pivot: tuple[float, float]) -> str:
    """An SVG rotation about a point (also the value syntax of ``animateTransform``)."""
    return f"{fmt(angle, 3)} {fmt(pivot[0], 3)} {fmt(pivot[1], 3)}"


def head_group(root: etree._Element, drawing: Drawing) -> etree._Element:
    """The group that holds every part and carries the head's roll."""
    head = etree.SubElement(root, f"{{{SVG_NS}}}g", attrib={"id": "head"})
    if drawing.rotation:
        head.set("transform", f"rotate({rotate_value(drawing.rotation, drawing.pivot)})")
    return head


def drawing_to_svg(drawing: Drawing) -> bytes:
    """The drawing as a standalone SVG document."""
    root = svg_root(drawing)
    head = head_group(root, drawing)
    groups: dict[str, etree._Element] = {}
    for shape in drawing.shapes:
        group = groups.get(shape.part)
        if group is None:
            group = groups[shape.part] = part_group(head, shape.part)
        attrs = {"id": shape.name, "d": path_data(shape.path), **shape_attributes(shape)}
        paint_servers(group, shape)
        etree.SubElement(group, f"{{{SVG_NS}}}path", attrib=attrs)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def write_svg(drawing: Drawing, path: str | Path) -> None:
    write_bytes_atomic(path, drawing_to_svg(drawing))
