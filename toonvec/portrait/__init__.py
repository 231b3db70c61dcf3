"""A personal face model from one photo (the seed's Section 2.2): landmarks, regions, colours.

:func:`build_portrait` finds the face (``photo``), splits the head into background, hair and
skin (``segment``), traces the hairline, hair and ears (``outline``), samples the palette
(``colours``), checks the expression and glasses (``checks``) and assembles a validated
:class:`~toonvec.model.FaceModel` (``assemble``). ``toonvec.build_model`` writes it.
"""

from .assemble import PortraitReport, build_portrait

__all__ = ["PortraitReport", "build_portrait"]
