"""A personal face model from one photo (the seed's Section 2.2): landmarks, regions, colours.

Chen and Tsai's method, as the seed reviews it, extracts the background, hair and face regions
by hierarchical bi-level thresholding, finds the eyes as a symmetric region pair and the
feature points by knowledge-based edge detection, then fills in the 72-point model and its
FAPUs. toonvec keeps the steps and uses today's tools for two of them: dlib's landmarks (the
tracker a clip goes through) give the eyes and feature points, and GrabCut seeded by those
landmarks plus two colour classes (the cheeks' skin against the crown's hair) give the regions.

:func:`build_portrait` finds the face (``photo``), splits the head into background, hair and
skin (``segment``), traces the hairline, hair and ears (``outline``), samples the palette
(``colours``), checks the expression and glasses (``checks``) and assembles a validated
:class:`~toonvec.model.FaceModel` (``assemble``). ``toonvec.build_model`` writes it.
"""

from .assemble import PortraitReport, build_portrait

__all__ = ["PortraitReport", "build_portrait"]
