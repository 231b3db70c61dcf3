"""Drawings between frames: what must stay the same, and the roll baked into the paths."""

from __future__ import annotations

from dataclasses import replace

from ..contracts import Drawing
from ..errors import TopologyError
from ..geometry import Affine
from .pens import transformed


def head_transform(drawing: Drawing) -> Affine:
    """The head's roll: ``drawing.rotation`` degrees about ``drawing.pivot``."""
    return Affine.rotation(drawing.rotation, drawing.pivot)


def baked(drawing: Drawing) -> Drawing:
    """The same picture with the rotation applied to every path (rotation 0)."""
    if drawing.rotation == 0.0:
        return drawing
    t = head_transform(drawing)
    shapes = tuple(replace(s, path=transformed(s.path, t),
                           fill_gradient=s.fill_gradient and s.fill_gradient.mapped(t.apply),
                           stroke_gradient=s.stroke_gradient and s.stroke_gradient.mapped(t.apply))
                   for s in drawing.shapes)
    return replace(drawing, shapes=shapes, rotation=0.0)


def check_topology(reference: Drawing, other: Drawing, *, frame: int | None = None) -> None:
    """Refuse two drawings that cannot morph into each other vertex by vertex."""
    a, b = reference.signature(), other.signature()
    if a == b:
        return
    if len(a) != len(b):
        raise TopologyError(f"{len(b)} shapes where the first frame has {len(a)}", frame=frame)
    for sa, sb in zip(a, b):
        if sa != sb:
            raise TopologyError(
                f"shape {sb[1]!r} has operations that differ from the first frame's {sa[1]!r}", frame=frame
            )
