"""What the photo shows beyond the 72 points, as the model's extras (``FaceModel.extras``).

The detectors work in the work frame; this module takes their outlines to the canvas, names
them as parts (``hair``, ``glasses``, ``beard``...) and says which points each follows. The
points are then changed (an open mouth closed, a caricature, the shrink that keeps the head on
the canvas): :func:`carried` moves every extra with them, by the same moving-least-squares
binding the drawing uses, so a beard rises with a chin that was closed and the hair follows an
exaggerated head.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

import numpy as np

from ..contracts import Point
from ..deform import mls_weights
from ..model.facemodel import FOLLOW
from .silhouette import HairShape

Canvas = Callable[[Point], Point]


def extra(part: str, name: str, style: str, kind: str, layer: str, follow: str, points: Iterable[Point], *,
          smooth: bool = True) -> dict[str, Any]:
    """One extra in the model file's form."""
    return {"part": part, "name": name, "style": style, "kind": kind, "layer": layer, "follow": follow,
            "smooth": smooth, "points": [[float(x), float(y)] for x, y in points]}


def hair_extras(shape: HairShape, canvas: Canvas) -> list[dict[str, Any]]:
    """The traced head as the hair's place: the hair itself, or a bald head's scalp and side hair."""
    outline = [canvas(p) for p in shape.outline]
    if not shape.bald:
        out = [extra("hair", "hair-silhouette", "hair", "fill", "hair", "head", outline)]
        out += [extra("hair", f"hair-strand-{i + 1}", "strands", "line", "hair", "head", [canvas(p) for p in strand])
                for i, strand in enumerate(shape.strands)]
    else:
        out = [extra("hair", "hair-scalp", "skin", "fill", "hair", "head", outline)]
        out += [extra("hair", f"hair-side-{i + 1}", "hair", "fill", "hair", "head", [canvas(p) for p in side])
                for i, side in enumerate(shape.sides)]
    return out


def carried(extras: list[dict[str, Any]], before: Mapping[str, Point], after: Mapping[str, Point]
            ) -> list[dict[str, Any]]:
    """``extras`` moved from the points ``before`` to ``after``, each by the points it follows."""
    out = []
    for e in extras:
        names = FOLLOW[e["follow"]]
        weights, offsets = mls_weights(np.array(e["points"], float), np.array([before[n] for n in names], float))
        moved = weights @ np.array([after[n] for n in names], float) + offsets
        out.append(e | {"points": [[float(x), float(y)] for x, y in moved]})
    return out
