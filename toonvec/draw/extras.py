"""The shapes a model has beyond its 72 points (``FaceModel.extras``), drawn for a pose.

Each extra's vertices are bound to the model points it follows (moving least squares, fixed
when the model is built), so here a frame's vertices are one matrix product of the posed,
turned points: the hair's own silhouette moves and turns as the 23-point hair does, glasses
sit on the eyes' corners, a moustache rides the upper lip and a beard stretches with the chin.
Every frame has the same operations: ``fill`` outlines are closed Catmull-Rom curves (or
polygons when not ``smooth``), ``line`` a tapered stroke, ``stroke`` an open curve stroked at
the style's width.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial

import numpy as np

from ..contracts import Point
from ..geometry import Affine
from ..model.facemodel import FOLLOW, Extra
from .curves import through_bezier
from .features import line, polyline
from .painter import Painter
from .pens import Pen
from .strokes import draw_segments

#: Width left at a tapered extra's tips (share of its widest): hair strands and age marks thin out.
STRAND_TIP = 0.25


def posed(extra: Extra, pts: Mapping[str, Point]) -> list[Point]:
    """The extra's vertices for the posed (and turned) model points ``pts``."""
    controls = np.array([pts[n] for n in FOLLOW[extra.follow]], dtype=float).reshape(-1, 2)
    moved = extra.weights @ controls + extra.offsets
    return [(float(x), float(y)) for x, y in moved]


def draw_extras(painter: Painter, extras: tuple[Extra, ...], layer: str, pts: Mapping[str, Point], *,
                through: Affine | None = None) -> None:
    """Paint the extras of one layer, in the model's order; ``through`` moves them first (the
    body's layer is drawn against the head's roll, as the clothes are)."""
    for extra in extras:
        if extra.layer != layer or extra.style not in painter.style:
            continue
        vertices = posed(extra, pts)
        if extra.kind == "line":
            if through is not None:  # a tapered stroke is made from its middle line: move that
                vertices = [through.apply(v) for v in vertices]
            line(painter, extra.part, extra.name, extra.style, vertices, start=STRAND_TIP, end=STRAND_TIP)
        elif extra.kind == "stroke":
            painter.add(extra.part, extra.name, extra.style, partial(_open_curve, points=vertices), fill=False,
                        through=through)
        elif extra.smooth:
            loop = through_bezier(vertices, closed=True)
            painter.add(extra.part, extra.name, extra.style, partial(draw_segments, segments=loop, closed=True),
                        through=through)
        else:
            painter.add(extra.part, extra.name, extra.style, partial(polyline, points=vertices, closed=True),
                        through=through)


def _open_curve(pen: Pen, points: list[Point]) -> None:
    pen.move_to(points[0])
    for _, c1, c2, p in through_bezier(points):
        pen.curve_to(c1, c2, p)
