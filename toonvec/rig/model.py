"""A face model that is an artist's drawing: :func:`toonvec.draw.draw_face` draws its ``artwork``."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..model.facemodel import FaceModel
from .drawer import RigArtwork


@dataclass(frozen=True, slots=True)
class RigModel(FaceModel):
    """A :class:`FaceModel` measured on an SVG drawing, with the rigged art to draw it.

    ``warnings`` say what the rig could not use (parts missing, elements not drawn).
    """

    artwork: RigArtwork | None = field(default=None, compare=False)
    warnings: tuple[str, ...] = field(default=(), compare=False)
