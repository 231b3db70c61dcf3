"""What the drawer hands to every backend: named shapes with their recordings and style."""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import TopologyError
from .pens import Affine, Point, Recording, RecordingPen, TransformPen, replay


@dataclass(frozen=True, slots=True)
class Shape:
    """One path of a face part, painted with one fill and/or stroke.

    ``part`` is the group it belongs to (``hair``, ``face``, ``left-eye``...),
    ``name`` is unique within the drawing. Colours are ``#rrggbb`` or ``None``.
    Strokes have round caps and joins everywhere (OpenCV draws no other).
    """

    part: str
    name: str
    path: Recording
    fill: str | None
    stroke: str | None
    stroke_width: float


@dataclass(frozen=True, slots=True)
class Drawing:
    """A face drawn on a ``width`` x ``height`` canvas; shapes paint in order (first is bottom).

    The shapes are shown turned by ``rotation`` degrees (clockwise on screen)
    about ``pivot``: the head's roll. It stays a transform rather than being
    baked into the paths, so animated formats write one angle per keyframe
    instead of moving every vertex; :meth:`baked` gives the plain paths.
    """

    width: int
    height: int
    shapes: tuple[Shape, ...]
    title: str = ""
    rotation: float = 0.0
    pivot: Point = (0.0, 0.0)

    @property
    def parts(self) -> tuple[str, ...]:
        """Part names in painting order, each once."""
        return tuple(dict.fromkeys(s.part for s in self.shapes))

    def only(self, *parts: str) -> "Drawing":
        """The same drawing with just the given parts (to compare renderers part by part)."""
        return replace(self, shapes=tuple(s for s in self.shapes if s.part in parts))

    @property
    def transform(self) -> Affine:
        return Affine.rotation(self.rotation, self.pivot)

    def baked(self) -> "Drawing":
        """The same picture with the rotation applied to every path (rotation 0)."""
        if self.rotation == 0.0:
            return self
        t = self.transform
        shapes = []
        for s in self.shapes:
            pen = RecordingPen()
            replay(s.path, TransformPen(pen, t))
            shapes.append(replace(s, path=pen.recording()))
        return replace(self, shapes=tuple(shapes), rotation=0.0)

    def signature(self) -> tuple[tuple[str, str, tuple[str, ...]], ...]:
        """What must not change between frames of one animation."""
        return tuple((s.part, s.name, tuple(op.op for op in s.path)) for s in self.shapes)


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
