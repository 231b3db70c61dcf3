"""An artist's SVG, read safely, as flat shapes of pen operations with their paint.

The file is untrusted: lxml parses it with entities unresolved, no DTD
loading and no network, after bounds on its size and element count; a
document declaring entities is refused. Only geometry and paint are read out
of it, into :class:`ArtShape` values: no element, attribute or text of the
input is ever copied to an output, so scripts, event attributes,
``javascript:`` links and ``foreignObject`` cannot reach one. Group and
element transforms (nested), presentation attributes, simple internal style
sheets (:mod:`toonvec.rig.css`) and ``style=`` are resolved here, once.
"""

from __future__ import annotations

import math
import os
import re
import stat
from dataclasses import dataclass

from ..contracts import Recording
from ..draw.pens import RecordingPen
from ..errors import ModelError
from ..geometry import Affine
from .css import cascade, read_rules
from .paint import IDENTITY, Paint, inherited_paint
from .pathdata import (
    PathSyntaxError,
    draw_ellipse,
    draw_path_data,
    draw_points,
    draw_rect,
    numbers,
    parse_transform,
)

#: Illustrator's "Save As" SVG with "Preserve Illustrator Editing Capabilities" declares entities;
#: its "Export As" SVG does not.
ENTITIES = ("the SVG declares entities, which toonvec does not read (from Illustrator, "
            "use File > Export > Export As... SVG)")
MAX_SVG_BYTES = 5_000_000
MAX_ELEMENTS = 20_000
#: Numbers in all path data and point lists: every vertex is weighed at load and moved each frame
#: (the test characters have under 2 000; a path of a million numbers took 30 s to load).
MAX_NUMBERS = 200_000
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
SVG_NS = "http://www.w3.org/2000/svg"
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"
#: Affinity Designer keeps layer names in ``serif:id``.
SERIF_NS = "http://www.serif.com/"
#: Elements that hold no drawing of their own and are passed over quietly.
QUIET = {"title", "desc", "metadata", "defs", "namedview", "linearGradient", "radialGradient", "stop", "style"}
DRAWN = {"path", "rect", "circle", "ellipse", "line", "polyline", "polygon"}


@dataclass(frozen=True, slots=True)
class ArtShape:
    """One drawn element: its path in canvas units, its paint, and the names around it.

    ``names`` are the element's own name first, then its ancestors' (each the
    ``inkscape:label`` and the ``id``, as written), innermost first.
    """

    key: str
    names: tuple[tuple[str, ...], ...]
    path: Recording
    paint: Paint
    #: The element's transforms, all the way to the canvas (for its stroke width and gradients).
    ctm: Affine = IDENTITY
    #: Hidden in the file (``display:none``, ``visibility:hidden``): kept only if it is a swap
    #: layer (a blink layer or mouth shape), which artists keep hidden and the rig shows.
    hidden: bool = False


@dataclass(frozen=True, slots=True)
class Art:
    """The parsed document: canvas size, shapes in painting order, and what was not drawn."""

    width: float
    height: float
    shapes: tuple[ArtShape, ...]
    warnings: tuple[str, ...]
    #: The names of every element walked, drawn or not (an empty layer's too).
    names: tuple[str, ...] = ()


def read_art(path: str | os.PathLike[str]) -> Art:
    """Read and flatten an SVG file (errors are :class:`ModelError` naming the file)."""
    source = os.fspath(path)
    try:
        # Opened without blocking and checked on the descriptor: a FIFO's open would block forever.
        with os.fdopen(os.open(source, os.O_RDONLY | os.O_NONBLOCK), "rb") as handle:
            if not stat.S_ISREG(os.fstat(handle.fileno()).st_mode):
                raise ModelError("is not a regular file, so not an SVG drawing", path=source)
            data = handle.read(MAX_SVG_BYTES + 1)
    except OSError as exc:
        raise ModelError(f"cannot read the SVG: {exc.strerror or exc}", path=source) from None
    if len(data) > MAX_SVG_BYTES:
        raise ModelError(f"the SVG is larger than {MAX_SVG_BYTES // 1_000_000} MB", path=source)
    return parse_art(data, source=source)


def parse_art(data: bytes, *, source: str) -> Art:
    """Parse SVG bytes into :class:`Art`."""
    from lxml import etree

    if re.search(rb"<!ENTITY", data, re.IGNORECASE):
        raise ModelError(ENTITIES, path=source)
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False,
                             huge_tree=False, remove_comments=True, remove_pis=True)
    try:
        root = etree.fromstring(data, parser)
    except etree.XMLSyntaxError as exc:
        if "Excessive depth" in str(exc):  # libxml2's bound, which toonvec keeps (no huge_tree)
            raise ModelError("its elements are nested more than 256 deep", path=source) from None
        raise ModelError(f"not well-formed XML: {' '.join(str(exc).split())}", path=source) from None
    dtd = root.getroottree().docinfo.internalDTD  # the byte check misses UTF-16 and other encodings
    if dtd is not None and next(iter(dtd.iterentities()), None) is not None:
        raise ModelError(ENTITIES, path=source)
    if _local(root.tag) != "svg":
        raise ModelError("the document's root is not <svg>", path=source)
    count = sum(1 for _ in root.iter())
    if count > MAX_ELEMENTS:
        raise ModelError(f"the SVG has {count} elements, more than the {MAX_ELEMENTS} toonvec reads", path=source)
    numbers_given = sum(sum(1 for _ in _NUMBER.finditer(e.get(k) or "")) for e in root.iter()
                        if isinstance(e.tag, str) for k in ("d", "points"))
    if numbers_given > MAX_NUMBERS:
        raise ModelError(f"the SVG's paths hold {numbers_given} numbers, more than the {MAX_NUMBERS} toonvec "
                         "reads (simplify the paths)", path=source)
    width, height, canvas = _canvas(root, source)
    rules, css_warnings = read_rules(root)
    walker = _Walker(source, _gradients(root), rules)
    walker.warnings.extend(css_warnings)
    try:
        walker.walk(root, canvas, Paint(), ())
    except PathSyntaxError as exc:
        raise ModelError(f"{walker.where}: {exc}", path=source) from None
    return Art(width, height, tuple(walker.shapes), tuple(walker.warnings), tuple(walker.names))


def _local(tag: object) -> str:
    return tag.rpartition("}")[2] if isinstance(tag, str) else ""


#: CSS pixels per unit of an SVG length (``width="210mm"`` is 793.7 px wide, as browsers show it).
UNITS = {"": 1.0, "px": 1.0, "mm": 96 / 25.4, "cm": 96 / 2.54, "in": 96.0, "pt": 96 / 72, "pc": 16.0}


def _length(text: str | None) -> float | None:
    """A positive length in CSS pixels (``mm``, ``in``, ``pt``... converted), else None (``%``, ``em``)."""
    match = re.fullmatch(r"\s*([-+.\deE]+?)\s*([a-zA-Z]*)\s*", text or "")
    if not match or match.group(2).lower() not in UNITS:
        return None
    try:
        values = numbers(match.group(1))
    except PathSyntaxError:
        return None
    return values[0] * UNITS[match.group(2).lower()] if len(values) == 1 and values[0] > 0 else None


def _canvas(root, source: str) -> tuple[float, float, Affine]:
    """Canvas size in pixels, and the map from the root's user space onto it.

    The size is the root's ``width`` and ``height`` where they are lengths, else the viewBox's;
    the viewBox is fitted into it as SVG's default ``xMidYMid meet`` does, so a drawing in
    millimetres or in a viewBox of a few units is as large as a browser shows it."""
    box = root.get("viewBox")
    width, height = _length(root.get("width")), _length(root.get("height"))
    if box:
        try:
            x, y, w, h = numbers(box)
        except (ValueError, PathSyntaxError):
            raise ModelError(f"cannot read viewBox {box[:40]!r}", path=source) from None
        if not (w > 0 and h > 0):
            raise ModelError("the viewBox has no area", path=source)
        if width is None or height is None:
            return w, h, Affine(1, 0, 0, 1, -x, -y)
        return width, height, _fitted((x, y, w, h), width, height)
    if width is None or height is None:
        raise ModelError("the SVG has neither a viewBox nor a width and height", path=source)
    return width, height, Affine()


def _fitted(box: tuple[float, float, float, float], width: float, height: float) -> Affine:
    """A viewBox into a ``width`` x ``height`` viewport at the origin, as ``xMidYMid meet`` does."""
    x, y, w, h = box
    k = min(width / w, height / h)
    dx, dy = (width - k * w) / 2, (height - k * h) / 2
    return Affine(k, 0, 0, k, dx - k * x, dy - k * y)


def _nested_viewport(element) -> Affine:
    """A nested ``<svg>``'s map into its parent: placed at ``x``, ``y``, its viewBox fitted into its
    ``width`` x ``height`` when all are given (its viewport does not clip the art)."""
    try:
        x, y = (numbers(element.get(k) or "0")[:1] or [0.0] for k in ("x", "y"))
        box = numbers(element.get("viewBox") or "")
    except PathSyntaxError:
        return Affine()
    width, height = _length(element.get("width")), _length(element.get("height"))
    fit = (_fitted((box[0], box[1], box[2], box[3]), width, height)
           if len(box) == 4 and box[2] > 0 and box[3] > 0 and width and height else Affine())
    return fit.then(Affine(1, 0, 0, 1, x[0], y[0]))


def _gradients(root) -> dict[str, object]:
    """Gradient definitions by id (resolved by :mod:`toonvec.rig.paint`)."""
    from .paint import read_gradients

    return read_gradients(root)


class _Walker:
    """Depth-first over the tree, carrying the transform, the inherited paint and the names."""

    def __init__(self, source: str, gradients: dict[str, object], rules: dict[str, dict[str, str]]) -> None:
        self.source = source
        self.gradients = gradients
        self.rules = rules
        self.shapes: list[ArtShape] = []
        self.warnings: list[str] = []
        self.where = "<svg>"
        self.names: list[str] = []
        self._keys: set[str] = set()

    def walk(self, element, transform: Affine, paint: Paint, names: tuple[tuple[str, ...], ...],
             hidden: bool = False, invisible: bool = False) -> None:
        """``hidden``: under ``display:none``; ``invisible``: the inherited ``visibility`` is hidden
        (unlike display, a child may set ``visibility:visible`` again)."""
        for child in element:
            tag = _local(child.tag)
            if not tag or tag in QUIET or child.tag.startswith("{http://sodipodi"):
                continue
            label = _describe(child)
            self.where = label
            self.names.extend(_names(child))
            if tag not in DRAWN and tag not in ("g", "svg", "a", "switch"):
                self.warnings.append(f"{label} is not drawn (toonvec draws paths and basic shapes)")
                continue
            style = cascade(child, tag, self.rules)
            here_hidden = hidden or style.get("display") == "none"
            vis = style.get("visibility", "inherit").strip()
            here_invisible = invisible if vis == "inherit" else vis in ("hidden", "collapse")
            effects = [k for k in ("filter", "mask", "clip-path") if style.get(k, "none").strip() != "none"]
            if effects:
                self.warnings.append(f"{label}: its {', '.join(effects)} is not drawn (the shapes are, without it)")
            own = parse_transform(child.get("transform", "")) if child.get("transform") else Affine()
            if tag == "svg":
                own = _nested_viewport(child).then(own)
            here = own.then(transform)
            if not here.a * here.d - here.b * here.c:  # SVG renders nothing under a singular transform
                self.warnings.append(f"{label} is not drawn: its transform is singular (a scale of 0)")
                self.names.extend(n for inner in child.iterdescendants() if isinstance(inner.tag, str)
                                  for n in _names(inner))
                continue
            here_paint = inherited_paint(paint, style, self.gradients, here)
            here_names = (_names(child), *names)
            if tag in ("g", "svg", "a", "switch"):
                self.walk(child, here, here_paint, here_names, here_hidden, here_invisible)
                continue
            here_hidden = here_hidden or here_invisible
            recording = _geometry(tag, child, here)
            if recording:
                self.shapes.append(ArtShape(self._key(child, tag), here_names, recording, here_paint, here,
                                            here_hidden))

    def _key(self, element, tag: str) -> str:
        """A unique, plain identifier for the output (the element's id when it is plain)."""
        wanted = re.sub(r"[^A-Za-z0-9_.-]", "-", element.get("id") or tag).strip("-")[:60] or tag
        if not wanted[0].isalpha():
            wanted = f"{tag}-{wanted}"
        key, n = wanted, 1
        while key in self._keys:
            n += 1
            key = f"{wanted}-{n}"
        self._keys.add(key)
        return key


def _describe(element) -> str:
    tag = _local(element.tag)
    ident = element.get("id")
    safe = re.sub(r"[^A-Za-z0-9_.:+ -]", "?", ident)[:40] if ident else ""
    return f"<{tag} id={safe!r}>" if safe else f"<{tag}> on line {element.sourceline}"


def _names(element) -> tuple[str, ...]:
    out = []
    for attr in (f"{{{INKSCAPE_NS}}}label", "id", "data-name", f"{{{SERIF_NS}}}id"):
        value = element.get(attr)
        if value:
            out.append(value[:80])
    return tuple(out)


def _geometry(tag: str, element, transform: Affine) -> Recording:
    pen = RecordingPen()
    get = element.get

    def num(name: str, default: float = 0.0) -> float:
        text = get(name)
        values = numbers(re.sub(r"[a-zA-Z%]+\s*$", "", text.strip())) if text else []
        return values[0] if values else default

    if tag == "path":
        draw_path_data(get("d") or "", pen, transform)
    elif tag == "rect":
        w, h = num("width"), num("height")
        if w > 0 and h > 0:
            rx, ry = get("rx"), get("ry")
            r_x = num("rx") if rx else num("ry")
            r_y = num("ry") if ry else r_x
            draw_rect(pen, transform, num("x"), num("y"), w, h, r_x, r_y)
    elif tag == "circle":
        r = num("r")
        if r > 0:
            draw_ellipse(pen, transform, num("cx"), num("cy"), r, r)
    elif tag == "ellipse":
        rx, ry = num("rx"), num("ry")
        if rx > 0 and ry > 0:
            draw_ellipse(pen, transform, num("cx"), num("cy"), rx, ry)
    elif tag == "line":
        draw_points(pen, transform, [num("x1"), num("y1"), num("x2"), num("y2")], closed=False)
    else:
        draw_points(pen, transform, numbers(get("points") or ""), closed=tag == "polygon")
    recording = pen.recording()
    if not all(math.isfinite(v) for op in recording for p in op.points for v in p):
        raise PathSyntaxError("its coordinates are out of range (a huge transform or arc)")
    return recording
