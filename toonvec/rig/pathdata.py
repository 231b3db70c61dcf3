"""SVG geometry as pen calls: path data, basic shapes, and transform lists.

Everything becomes ``move_to``/``line_to``/``curve_to``/``close_path`` in the
pen convention of :mod:`toonvec.draw.pens` (a closed contour's last segment
ends on its first point, then ``close_path``), so the art replays into every
backend like the built-in drawings. Quadratics are raised to cubics exactly;
elliptical arcs become cubics of at most a quarter turn each.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence

from ..contracts import Point
from ..draw.pens import Pen
from ..geometry import Affine

_TOKEN = re.compile(r"[A-Za-z]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
#: Bezier handle length of a quarter circle of radius 1.
KAPPA = 0.5522847498307936


class PathSyntaxError(ValueError):
    """Path data, a number list or a transform that cannot be read."""


class _Builder:
    """Tracks the current point and subpath start, and closes contours explicitly."""

    def __init__(self, pen: Pen, transform: Affine) -> None:
        self._pen, self._t = pen, transform
        self.current: Point = (0.0, 0.0)
        self.start: Point = (0.0, 0.0)
        self.open = False

    def move(self, p: Point) -> None:
        self.current = self.start = p
        self.open = True
        self._pen.move_to(self._t.apply(p))

    def line(self, p: Point) -> None:
        self._ensure()
        self.current = p
        self._pen.line_to(self._t.apply(p))

    def curve(self, c1: Point, c2: Point, p: Point) -> None:
        self._ensure()
        self.current = p
        t = self._t.apply
        self._pen.curve_to(t(c1), t(c2), t(p))

    def close(self) -> None:
        if not self.open:
            return
        if self.current != self.start:
            self.line(self.start)
        self._pen.close_path()
        self.current = self.start
        self.open = False

    def _ensure(self) -> None:
        if not self.open:  # drawing after Z continues from the closed subpath's start
            self.move(self.current)


def numbers(text: str) -> list[float]:
    """A list of numbers separated by commas and/or white space."""
    tokens = _TOKEN.findall(text or "")
    try:
        values = [float(t) for t in tokens]
    except ValueError:
        raise PathSyntaxError(f"not a list of numbers: {text[:40]!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise PathSyntaxError("a number is not finite")
    return values


def draw_path_data(d: str, pen: Pen, transform: Affine) -> None:
    """Parse SVG path data into ``pen`` (every command, absolute and relative)."""
    b = _Builder(pen, transform)
    tokens = _TOKEN.findall(d)
    i, command = 0, ""
    last_c2: Point | None = None  # reflected by S
    last_q: Point | None = None  # reflected by T
    while i < len(tokens):
        if tokens[i].isalpha():
            command = tokens[i]
            i += 1
        elif not command:
            raise PathSyntaxError("path data must start with a command")
        upper = command.upper()
        if upper not in _ARGS:
            raise PathSyntaxError(f"unknown path command {command!r}")
        n = _ARGS[upper]
        if n == 0:
            b.close()
            last_c2 = last_q = None
            if i < len(tokens) and not tokens[i].isalpha():  # Z takes no numbers (and must not loop on them)
                raise PathSyntaxError("numbers after Z")
            continue
        if upper == "A":
            _split_flags(tokens, i)
        args = tokens[i : i + n]
        if len(args) < n or any(a.isalpha() for a in args):
            raise PathSyntaxError(f"command {command!r} lacks numbers")
        values = [float(a) for a in args]
        if not all(math.isfinite(v) for v in values):
            raise PathSyntaxError("a number is not finite")
        i += n
        rel = command.islower()
        x0, y0 = b.current if rel else (0.0, 0.0)

        def pt(k: int, values: list[float] = values, x0: float = x0, y0: float = y0) -> Point:
            return (x0 + values[k], y0 + values[k + 1])

        c2_next: Point | None = None
        q_next: Point | None = None
        if upper == "M":
            b.move(pt(0))
            command = "l" if rel else "L"  # further pairs are line-tos
        elif upper == "L":
            b.line(pt(0))
        elif upper == "H":
            b.line((x0 + values[0] if rel else values[0], b.current[1]))
        elif upper == "V":
            b.line((b.current[0], y0 + values[0] if rel else values[0]))
        elif upper == "C":
            c2_next = pt(2)
            b.curve(pt(0), c2_next, pt(4))
        elif upper == "S":
            cx, cy = b.current
            c1 = (2 * cx - last_c2[0], 2 * cy - last_c2[1]) if last_c2 else b.current
            c2_next = pt(0)
            b.curve(c1, c2_next, pt(2))
        elif upper in ("Q", "T"):
            cx, cy = b.current
            if upper == "Q":
                q, end = pt(0), pt(2)
            else:
                q = (2 * cx - last_q[0], 2 * cy - last_q[1]) if last_q else b.current
                end = pt(0)
            q_next = q
            b.curve(_lerp(b.current, q, 2 / 3), _lerp(end, q, 2 / 3), end)
        elif upper == "A":
            end = pt(5)
            try:
                arc = arc_cubics(b.current, values[0], values[1], values[2], bool(values[3]), bool(values[4]), end)
            except (OverflowError, ZeroDivisionError):  # radii like 1e300: squared, they overflow
                raise PathSyntaxError("an arc's radii are out of range") from None
            for c1, c2, p in arc:
                b.curve(c1, c2, p)
        last_c2, last_q = c2_next, q_next


def _split_flags(tokens: list[str], i: int) -> None:
    """Split an arc's flags where minifiers (svgo) run them together: ``a5 5 0 1110 10`` is
    ``a 5 5 0 1 1 10 10`` (a flag is one character, so what follows it starts the next number)."""
    for j in (i + 3, i + 4):
        if j < len(tokens) and len(tokens[j]) > 1 and tokens[j][0] in "01":
            rest = tokens[j][1:]
            if not _TOKEN.fullmatch(rest) or rest.isalpha():
                raise PathSyntaxError(f"an arc flag must be 0 or 1, not {tokens[j][:20]!r}")
            tokens[j : j + 1] = [tokens[j][0], rest]


def _lerp(a: Point, b: Point, t: float) -> Point:
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)


def arc_cubics(p0: Point, rx: float, ry: float, angle: float, large: bool, sweep: bool,
               p1: Point) -> list[tuple[Point, Point, Point]]:
    """An SVG elliptical arc as cubics (SVG 1.1 implementation notes F.6, endpoint to centre)."""
    if p0 == p1:
        return []
    rx, ry = abs(rx), abs(ry)
    if rx == 0 or ry == 0:
        return [(p0, p1, p1)]
    phi = math.radians(angle % 360)
    cos, sin = math.cos(phi), math.sin(phi)
    dx, dy = (p0[0] - p1[0]) / 2, (p0[1] - p1[1]) / 2
    x1, y1 = cos * dx + sin * dy, -sin * dx + cos * dy
    scale = (x1 / rx) ** 2 + (y1 / ry) ** 2
    if scale > 1:
        rx, ry = rx * math.sqrt(scale), ry * math.sqrt(scale)
    num = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1
    den = rx * rx * y1 * y1 + ry * ry * x1 * x1
    k = math.sqrt(max(num, 0.0) / den) if den else 0.0
    if large == sweep:
        k = -k
    cx1, cy1 = k * rx * y1 / ry, -k * ry * x1 / rx
    cx = cos * cx1 - sin * cy1 + (p0[0] + p1[0]) / 2
    cy = sin * cx1 + cos * cy1 + (p0[1] + p1[1]) / 2
    start = math.atan2((y1 - cy1) / ry, (x1 - cx1) / rx)
    end = math.atan2((-y1 - cy1) / ry, (-x1 - cx1) / rx)
    delta = end - start
    if sweep and delta < 0:
        delta += 2 * math.pi
    elif not sweep and delta > 0:
        delta -= 2 * math.pi
    pieces = max(1, math.ceil(abs(delta) / (math.pi / 2) - 1e-9))
    step = delta / pieces
    h = 4 / 3 * math.tan(step / 4)
    out = []

    def on(t: float) -> tuple[Point, Point]:
        ex, ey = rx * math.cos(t), ry * math.sin(t)
        tx, ty = -rx * math.sin(t), ry * math.cos(t)
        return ((cx + cos * ex - sin * ey, cy + sin * ex + cos * ey), (cos * tx - sin * ty, sin * tx + cos * ty))

    for k in range(pieces):
        a, b = start + k * step, start + (k + 1) * step
        (pa, ta), (pb, tb) = on(a), on(b)
        out.append(((pa[0] + h * ta[0], pa[1] + h * ta[1]), (pb[0] - h * tb[0], pb[1] - h * tb[1]),
                    p1 if k == pieces - 1 else pb))
    return out


def draw_ellipse(pen: Pen, transform: Affine, cx: float, cy: float, rx: float, ry: float) -> None:
    """An ellipse as four cubics, clockwise from its rightmost point (as SVG starts it)."""
    b = _Builder(pen, transform)
    kx, ky = KAPPA * rx, KAPPA * ry
    b.move((cx + rx, cy))
    b.curve((cx + rx, cy + ky), (cx + kx, cy + ry), (cx, cy + ry))
    b.curve((cx - kx, cy + ry), (cx - rx, cy + ky), (cx - rx, cy))
    b.curve((cx - rx, cy - ky), (cx - kx, cy - ry), (cx, cy - ry))
    b.curve((cx + kx, cy - ry), (cx + rx, cy - ky), (cx + rx, cy))
    b.close()


def draw_rect(pen: Pen, transform: Affine, x: float, y: float, w: float, h: float, rx: float, ry: float) -> None:
    """A rectangle, its corners rounded by quarter ellipses when ``rx``/``ry`` are given."""
    b = _Builder(pen, transform)
    rx, ry = min(rx, w / 2), min(ry, h / 2)
    if rx <= 0 or ry <= 0:
        b.move((x, y))
        for p in ((x + w, y), (x + w, y + h), (x, y + h)):
            b.line(p)
        b.close()
        return
    kx, ky = (1 - KAPPA) * rx, (1 - KAPPA) * ry
    b.move((x + rx, y))
    b.line((x + w - rx, y))
    b.curve((x + w - kx, y), (x + w, y + ky), (x + w, y + ry))
    b.line((x + w, y + h - ry))
    b.curve((x + w, y + h - ky), (x + w - kx, y + h), (x + w - rx, y + h))
    b.line((x + rx, y + h))
    b.curve((x + kx, y + h), (x, y + h - ky), (x, y + h - ry))
    b.line((x, y + ry))
    b.curve((x, y + ky), (x + kx, y), (x + rx, y))
    b.close()


def draw_points(pen: Pen, transform: Affine, values: Sequence[float], *, closed: bool) -> None:
    """A polyline or polygon from its ``points`` list."""
    pairs = list(zip(values[0::2], values[1::2]))
    if len(pairs) < 2:
        return
    b = _Builder(pen, transform)
    b.move(pairs[0])
    for p in pairs[1:]:
        b.line(p)
    if closed:
        b.close()


_TRANSFORM = re.compile(r"\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)\s*,?")


def parse_transform(text: str) -> Affine:
    """An SVG transform list as one affine (applied right to left, as SVG composes them)."""
    result = Affine()
    pos = 0
    text = text.strip()
    for match in _iter_transforms(text):
        name, args = match.group(1), numbers(match.group(2))
        result = _one_transform(name, args).then(result)
        pos = match.end()
    if text[pos:].strip():
        raise PathSyntaxError(f"cannot read transform {text[:40]!r}")
    return result


def _iter_transforms(text: str) -> Iterator[re.Match[str]]:
    pos = 0
    while pos < len(text):
        match = _TRANSFORM.match(text, pos)
        if match is None:
            return
        yield match
        pos = match.end()


def _one_transform(name: str, a: list[float]) -> Affine:
    counts = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3), "skewX": (1,), "skewY": (1,)}
    if len(a) not in counts[name]:
        raise PathSyntaxError(f"{name}() takes {' or '.join(map(str, counts[name]))} numbers, not {len(a)}")
    if name == "matrix":
        return Affine(*a)
    if name == "translate":
        return Affine(1, 0, 0, 1, a[0], a[1] if len(a) > 1 else 0.0)
    if name == "scale":
        return Affine(a[0], 0, 0, a[1] if len(a) > 1 else a[0], 0, 0)
    if name == "rotate":
        return Affine.rotation(a[0], (a[1], a[2]) if len(a) == 3 else (0.0, 0.0))
    t = math.tan(math.radians(a[0]))
    return Affine(1, 0, t, 1, 0, 0) if name == "skewX" else Affine(1, t, 0, 1, 0, 0)
