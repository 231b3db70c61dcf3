"""A face model that is an artist's drawing, and the one place that picks its drawer."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..contracts import Drawing, Pose
from ..draw.face import draw_face
from ..model.facemodel import FaceModel
from .drawer import RigArtwork


@dataclass(frozen=True, slots=True)
class RigModel(FaceModel):
    """A :class:`FaceModel` measured on an SVG drawing, with the rigged art to draw it.

    ``warnings`` say what the rig could not use (parts missing, elements not drawn).
    """

    artwork: RigArtwork | None = field(default=None, compare=False)
    warnings: tuple[str, ...] = field(default=(), compare=False)


def draw_pose(model: FaceModel, pose: Pose | None = None, *, size: int | None = None) -> Drawing:
    """``pose`` of any model: its art deformed for a rig, the built-in drawer otherwise."""
    if isinstance(model, RigModel) and model.artwork is not None:
        return model.artwork.draw(model, pose or Pose(model.points), size)
    return draw_face(model, pose, size=size)
