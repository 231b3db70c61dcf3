"""The OpenCV reference raster: the same recording, rasterised by OpenCV.

Every other backend is held against this image. Curves are flattened finely
and each shape is drawn at ``SUPERSAMPLE`` times the size, then averaged down,
which anti-aliases fills and strokes alike and makes stroke widths accurate
to a fraction of a pixel (OpenCV itself only draws whole-pixel widths).
OpenCV draws thick lines with round caps and joins, so every backend does.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import cv2
import numpy as np

from ..atomic import write_bytes_atomic
from ..contracts import Drawing, Gradient, Point, Recording, Shape
from ..draw.curves import flatten_cubic
from ..draw.drawing import baked
from ..draw.pens import replay
from ..errors import ExportError

SUPERSAMPLE = 8
#: Fixed-point bits OpenCV uses for sub-pixel vertex positions.
SHIFT_BITS = 4
#: Fills thinner than this on average (pixels; twice the area over the perimeter) take
#: ``THIN_SUPERSAMPLE`` samples per pixel: a 3 px tapered nose line in resvg went from IoU
#: 0.944 to 0.98 against this raster (tests/test_render_svg.py, measured).
THIN_FILL = 6.0
THIN_SUPERSAMPLE = 24
#: Longest flattened chord, in output pixels.
MAX_CHORD = 0.75


class FlattenPen:
    """A pen that flattens curves into polylines (points, closed), in canvas coordinates."""

    def __init__(self) -> None:
        self._polylines: list[tuple[np.ndarray, bool]] = []
        self._current: list[np.ndarray] = []
        self._last = np.zeros(2)

    def _finish(self, closed: bool) -> None:
        if self._current:
            self._polylines.append((np.vstack(self._current), closed))
            self._current = []

    def move_to(self, p: Point) -> None:
        self._finish(False)
        self._last = np.asarray(p, dtype=float)
        self._current = [self._last[None]]

    def line_to(self, p: Point) -> None:
        self._last = np.asarray(p, dtype=float)
        self._current.append(self._last[None])

    def curve_to(self, c1: Point, c2: Point, p: Point) -> None:
        last = self._last
        seg = ((float(last[0]), float(last[1])), c1, c2, p)
        length = sum(math.dist(a, b) for a, b in itertools.pairwise(seg))
        steps = max(4, math.ceil(length / MAX_CHORD))
        self._current.append(flatten_cubic(seg, steps))
        self._last = np.asarray(p, dtype=float)

    def close_path(self) -> None:
        self._finish(True)

    def finish(self) -> list[tuple[np.ndarray, bool]]:
        """Every polyline drawn, an open last contour included."""
        self._finish(False)
        return self._polylines


def contours(recording: Recording) -> list[tuple[np.ndarray, bool]]:
    """Flatten a recording into polylines (points, closed) in canvas coordinates."""
    pen = FlattenPen()
    replay(recording, pen)
    return pen.finish()


def _hex_to_rgb(colour: str) -> np.ndarray:
    return np.array([int(colour[i : i + 2], 16) for i in (1, 3, 5)], dtype=np.float32) / 255.0


def _coverage(shape: Shape, polys: list[tuple[np.ndarray, bool]], kind: str, size: tuple[int, int]):
    """Anti-aliased coverage of a shape's fill or stroke: (array in [0,1], x0, y0) or None."""
    width, height = size
    pad = shape.stroke_width / 2 + 2 if kind == "stroke" else 2
    allpts = np.vstack([p for p, _ in polys])
    x0 = max(0, math.floor(allpts[:, 0].min() - pad))
    y0 = max(0, math.floor(allpts[:, 1].min() - pad))
    x1 = min(width, math.ceil(allpts[:, 0].max() + pad))
    y1 = min(height, math.ceil(allpts[:, 1].max() + pad))
    if x1 <= x0 or y1 <= y0:
        return None
    ss = _fill_supersample(polys) if kind == "fill" else _stroke_supersample(shape.stroke_width)
    mask = np.zeros(((y1 - y0) * ss, (x1 - x0) * ss), dtype=np.uint8)
    # OpenCV puts pixel centres on integers, SVG and Lottie on half-integers:
    # shift by half a supersampled pixel so both mean the same geometry.
    one = 1 << SHIFT_BITS
    fixed = [np.round(((p - (x0, y0)) * ss - 0.5) * one).astype(np.int32) for p, _ in polys]
    if kind == "fill":
        cv2.fillPoly(mask, fixed, 255, lineType=cv2.LINE_8, shift=SHIFT_BITS)
    else:
        thickness = max(1, _nearest_odd(shape.stroke_width * ss) - 1)
        for pts, (_, closed) in zip(fixed, polys):
            cv2.polylines(mask, [pts], closed, 255, thickness=thickness, lineType=cv2.LINE_8, shift=SHIFT_BITS)
    small = cv2.resize(mask, (x1 - x0, y1 - y0), interpolation=cv2.INTER_AREA)
    return small.astype(np.float32) / 255.0, x0, y0


def _fill_supersample(polys: list[tuple[np.ndarray, bool]]) -> int:
    """More samples for thin fills (a tapered line): OpenCV fills every sample an edge touches,
    which widens a fill by about half a sample on each side, a share that grows as it thins."""
    area = sum(abs(cv2.contourArea(p.astype(np.float32))) for p, _ in polys)
    perimeter = sum(cv2.arcLength(p.astype(np.float32), True) for p, _ in polys)
    mean_width = 2.0 * area / max(perimeter, 1e-9)
    return THIN_SUPERSAMPLE if mean_width < THIN_FILL else SUPERSAMPLE


def _nearest_odd(value: float) -> int:
    return 2 * round((value - 1) / 2) + 1


def _stroke_supersample(width: float) -> int:
    """The supersampling factor at which OpenCV can draw ``width`` most exactly.

    OpenCV's thick lines come out an odd number of pixels wide (thickness t
    draws 2*ceil(t/2)+1), so pick the factor that puts the width nearest an
    odd number of supersampled pixels.
    """
    return min(range(6, 13), key=lambda s: (abs(width * s - _nearest_odd(width * s)), -s))


def gradient_field(gradient: Gradient, x0: int, y0: int, w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """A gradient's colour (h, w, 3) and opacity (h, w) at the pixel centres of a ``w`` x ``h`` region.

    Linear: the position along start-end; radial: the distance from the centre over the radius
    (a focal point other than the centre is not drawn). Pad spread, colours interpolated linearly
    in sRGB between stops, as SVG does.
    """
    ys, xs = np.mgrid[y0 : y0 + h, x0 : x0 + w].astype(np.float32) + 0.5
    (sx, sy), (ex, ey) = gradient.start, gradient.end
    dx, dy = ex - sx, ey - sy
    if gradient.kind == "linear":
        t = ((xs - sx) * dx + (ys - sy) * dy) / max(dx * dx + dy * dy, 1e-12)
    else:
        t = np.hypot(xs - sx, ys - sy) / max(math.hypot(dx, dy), 1e-12)
    t = np.clip(t, 0.0, 1.0)
    offsets = np.array([o for o, _, _ in gradient.stops], dtype=np.float32)
    colours = np.array([_hex_to_rgb(c) for _, c, _ in gradient.stops], dtype=np.float32)
    opacities = np.array([a for _, _, a in gradient.stops], dtype=np.float32)
    field = np.dstack([np.interp(t, offsets, colours[:, i]) for i in range(3)]).astype(np.float32)
    return field, np.interp(t, offsets, opacities).astype(np.float32)


def render_rgba(drawing: Drawing, *, background: str | None = None) -> np.ndarray:
    """Rasterise to straight-alpha RGBA float32 in [0, 1], shape ``(height, width, 4)``."""
    drawing = baked(drawing)
    size = (drawing.width, drawing.height)
    rgb = np.zeros((drawing.height, drawing.width, 3), dtype=np.float32)
    alpha = np.zeros((drawing.height, drawing.width), dtype=np.float32)
    if background is not None:
        rgb[:] = _hex_to_rgb(background)
        alpha[:] = 1.0
    for shape in drawing.shapes:
        polys = contours(shape.path)
        if not polys or shape.opacity <= 0:
            continue
        layers = []
        if shape.fill:
            layers.append(("fill", shape.fill, shape.fill_gradient))
        if shape.stroke and shape.stroke_width > 0:
            layers.append(("stroke", shape.stroke, shape.stroke_gradient))
        for kind, colour, gradient in layers:
            cov = _coverage(shape, [p for p in polys if kind == "stroke" or len(p[0]) > 2], kind, size)
            if cov is None:
                continue
            a, x0, y0 = cov
            a = a * shape.opacity
            h, w = a.shape
            region = (slice(y0, y0 + h), slice(x0, x0 + w))
            paint: np.ndarray = _hex_to_rgb(colour)
            if gradient is not None:
                paint, stop_alpha = gradient_field(gradient, x0, y0, w, h)
                a = a * stop_alpha
            # Premultiplied "over": keep colour premultiplied while compositing.
            rgb[region] = paint * a[..., None] + rgb[region] * (1.0 - a[..., None])
            alpha[region] = a + alpha[region] * (1.0 - a)
    straight = np.where(alpha[..., None] > 1e-6, rgb / np.maximum(alpha[..., None], 1e-6), 0.0)
    return np.dstack([np.clip(straight, 0, 1), alpha]).astype(np.float32)


def to_bgra8(rgba: np.ndarray) -> np.ndarray:
    """Float RGBA to the 8-bit BGRA that OpenCV writes."""
    out = np.round(np.clip(rgba, 0, 1) * 255).astype(np.uint8)
    return out[..., [2, 1, 0, 3]]


def render_bgr(drawing: Drawing, *, background: str = "#ffffff") -> np.ndarray:
    """8-bit BGR on an opaque background (for video frames)."""
    return to_bgra8(render_rgba(drawing, background=background))[..., :3].copy()


def png_bytes(drawing: Drawing, *, background: str | None = None) -> bytes:
    """The reference raster as PNG file bytes (transparent unless a background is given)."""
    image = to_bgra8(render_rgba(drawing, background=background))
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise ExportError("OpenCV could not encode the PNG")
    return buf.tobytes()


def write_png(drawing: Drawing, path: str | Path, *, background: str | None = None) -> None:
    """The reference raster as a PNG file, written atomically."""
    write_bytes_atomic(path, png_bytes(drawing, background=background))
