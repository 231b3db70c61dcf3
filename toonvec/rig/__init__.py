"""An artist's SVG drawing as the face: parsed safely, rigged from its own geometry, deformed per pose.

``load_rig`` (what :func:`toonvec.model.load_model` calls for a ``.svg``) gives a
:class:`RigModel`: an ordinary :class:`~toonvec.model.FaceModel` whose 72 points
and parameters were measured on the art, so the transformer drives it like the
built-ins, carrying the art and its MLS weights; :func:`draw_pose` draws any
model for a pose (the built-in drawer for the others).
"""

from .model import RigModel

__all__ = ["RigModel"]
