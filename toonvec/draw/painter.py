"""Collects a drawing's shapes, each drawn through the model-to-canvas transform in its part's style."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from ..contracts import Shape
from ..geometry import Affine
from ..model.facemodel import PartStyle
from .pens import Pen, RecordingPen


@dataclass
class Painter:
    """Shapes in paint order (first is bottom); ``style`` is the model's, keyed by part style."""

    style: Mapping[str, PartStyle]
    to_canvas: Affine
    shapes: list[Shape] = field(default_factory=list)

    def has(self, style_key: str) -> bool:
        return style_key in self.style

    def add(
        self,
        part: str,
        name: str,
        style_key: str,
        build: Callable[[Pen], None],
        *,
        fill: bool = True,
        stroke: bool = True,
        through: Affine | None = None,
    ) -> None:
        """A shape filled and/or stroked as ``style_key`` says; ``through`` moves it first (model units)."""
        s = self.style[style_key]
        self._append(part, name, build, s.fill if fill else None, s.stroke if stroke else None,
                     s.width * self.to_canvas.mean_scale, through)

    def add_line(self, part: str, name: str, style_key: str, build: Callable[[Pen], None]) -> None:
        """A tapered line: ``build`` draws its outline, filled with the style's line colour."""
        s = self.style[style_key]
        self._append(part, name, build, s.stroke or s.fill, None, 0.0, None)

    def width(self, style_key: str) -> float:
        """The style's line width, in model units."""
        return self.style[style_key].width

    def _append(self, part: str, name: str, build: Callable[[Pen], None], fill: str | None, stroke: str | None,
                width: float, through: Affine | None) -> None:
        rec = RecordingPen(self.to_canvas if through is None else through.then(self.to_canvas))
        build(rec)
        self.shapes.append(Shape(part=part, name=name, path=rec.recording(), fill=fill, stroke=stroke,
                                 stroke_width=width if stroke else 0.0))
