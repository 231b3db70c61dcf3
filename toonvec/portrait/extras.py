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
from ..model.facemodel import FOLLOW, NECK_WIDTH, SHOULDER_LINE
from ..model.wearables import suit, v_neck
from .clothes import Clothes
from .colours import darker
from .facial_hair import FacialHair
from .glasses import Glasses
from .hat import Hat
from .lids import Lids
from .marks import AgeMarks
from .silhouette import HairShape

Canvas = Callable[[Point], Point]

#: The thinnest rim drawn, in model units (a wire frame still shows).
MIN_RIM = 1.2
#: Stubble's fill: the skin this share of the way to the hair's colour, plus this times its density.
STUBBLE_MIX = (0.22, 0.3)
#: Each kind of facial hair: its part (and style key), layer and the points it follows. A beard
#: and stubble lie over the face under the mouth; a moustache over the upper lip, on top.
FACIAL = {"stubble": ("stubble", "face", "jaw"), "beard": ("beard", "face", "jaw"), "sideburns": ("beard", "face", "head"),
          "goatee": ("goatee", "face", "chin"), "moustache": ("moustache", "front", "upper-lip")}

#: Which points each kind of age mark follows: a smile's fold the nose's wings and the mouth's
#: corners, a bag the lower lid, a forehead line the brows (it rises as they do).
MARK_FOLLOW = {"fold": "cheeks", "bag": "cheeks", "forehead": "forehead"}
#: Fewest marks that make a face's age show: one line alone is more likely a shadow or a crease
#: of the moment than an age mark.
FEWEST_MARKS = 2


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



def hat_extras(hat: Hat, canvas: Canvas) -> list[dict[str, Any]]:
    """The hat over everything, held in the head's frame like the hair it covers."""
    return [extra("hat", "hat-crown", "hat", "fill", "front", "head", [canvas(p) for p in hat.outline])]


def hat_style(hat: Hat, style: Mapping[str, Any]) -> dict[str, Any]:
    """The cloth's colour, outlined darker at the hair's width."""
    return {"fill": hat.colour, "stroke": darker(hat.colour, 0.6), "width": style["hair"]["width"]}


def clothes_extras(found: Clothes, points: Mapping[str, Point], height: float) -> list[dict[str, Any]]:
    """The garment the photo shows, in the cut any model wears (:mod:`toonvec.model.wearables`): a
    shirt with its collar points and a tie or an open neck, a V neck's skin, or a high collar up the
    neck. The photo decides which and their colours; the shapes are the body's own, sized by its
    neckline and held level with it (the outlines traced a few pixels under the chin drew crumpled
    collar points and a tie as wide as the shirt)."""
    if found.kind == "high":  # a stand collar, a turtle neck: the garment up the neck to under the jaw
        half = 1.1 * NECK_WIDTH * (points["2.13"][0] - points["2.14"][0]) / 2.0
        cx, chin = (points["3.5"][0] + points["3.6"][0]) / 2.0, points["2.1"][1]
        top, bottom = chin - 0.1 * (height - chin), chin + (SHOULDER_LINE + 0.1) * (height - chin)
        return [extra("collar", "collar-high", "clothes", "fill", "body", "body",
                      [(cx - half, top), (cx + half, top), (cx + 1.15 * half, bottom), (cx - 1.15 * half, bottom)],
                      smooth=False)]
    if found.shirt:
        shapes = suit(points, height, tie=bool(found.tie), open_neck=True)
    elif found.v:
        shapes = v_neck(points, height)
    else:
        return []
    return [extra(e.part, e.name, e.style, e.kind, e.layer, e.follow, e.points, smooth=e.smooth) for e in shapes]


def clothes_style(found: Clothes, style: Mapping[str, Any]) -> dict[str, Any]:
    """The jacket's (or top's) colour for the built-in clothes; the shirt's for the shirt and its
    collar, the tie's for the tie, each outlined darker at the clothes' width."""
    width = style.get("clothes", {}).get("width", 2.5)
    out = {"clothes": {"fill": found.colour, "stroke": darker(found.colour, 0.5), "width": width}}
    if found.shirt and found.shirt_colour is not None:  # (a style key alone would dress the model in one)
        out["shirt"] = {"fill": found.shirt_colour, "stroke": None, "width": 0.0}
        out["collar"] = {"fill": found.shirt_colour, "stroke": darker(found.shirt_colour, 0.6), "width": 0.6 * width}
    if found.shirt and found.tie and found.tie_colour is not None:
        out["tie"] = {"fill": found.tie_colour, "stroke": darker(found.tie_colour, 0.6), "width": 0.6 * width}
    return out


def facial_hair_extras(parts: Mapping[str, tuple[Point, ...]], canvas: Canvas) -> list[dict[str, Any]]:
    """The facial hair's outlines as extras, each part's shapes together, in painting order."""
    out = []
    for kind, (part, layer, follow) in FACIAL.items():
        if kind in parts:
            name = part if kind == part else f"{part}-{kind}"
            out.append(extra(part, name, part, "fill", layer, follow, [canvas(p) for p in parts[kind]]))
    return out


def facial_hair_style(found: FacialHair, style: Mapping[str, Any]) -> dict[str, Any]:
    """The style keys of the facial hair found: its own colour, outlined darker; stubble is the
    skin shaded towards that colour by its density (a shadow of hair, not a mat)."""
    out: dict[str, Any] = {}
    width = style["hair"]["width"]
    for kind in found.parts:
        part = FACIAL[kind][0]
        if part == "stubble":
            share = STUBBLE_MIX[0] + STUBBLE_MIX[1] * found.density.get("stubble", 0.0)
            fill = _mixed(style["skin"]["fill"] or found.colour, found.colour, share)
            out[part] = {"fill": fill, "stroke": None, "width": 0.0}
        else:
            out[part] = {"fill": found.colour, "stroke": darker(found.colour, 0.6), "width": 0.6 * width}
    return out


def mark_extras(marks: AgeMarks, canvas: Canvas, *, smiling: bool) -> list[dict[str, Any]]:
    """The age marks as thin strokes over the face. A smiling photo's folds are the smile's, not the
    years' (the model's face is neutral): they are left out; and marks are drawn only when at least
    :data:`FEWEST_MARKS` are found (a child's face gives none)."""
    kept = {name: line for name, line in marks.strokes.items() if not (smiling and name.startswith("fold"))}
    if len(kept) < FEWEST_MARKS:
        return []
    return [extra("marks", f"marks-{name}", "marks", "line", "face", MARK_FOLLOW[name.split("-")[0]],
                  [canvas(p) for p in line]) for name, line in kept.items()]


def lid_extras(found: Lids, canvas: Canvas) -> list[dict[str, Any]]:
    """Each upper lid's fold (a crease, or a hood drawn low over the outer lid, as traced) as a thin
    stroke over the face, held between the eye's corners and the brow (it stays when the eye shuts)."""
    return [extra("lids", f"lids-{side}", "lids", "line", "face", "lids", [canvas(p) for p in fold.points])
            for side, fold in found.found().items()]


def glasses_extras(worn: Glasses, canvas: Canvas) -> list[dict[str, Any]]:
    """The lenses round the eyes and the bridge over the nose follow the eyes' corners; the
    temples reach back towards the ears."""
    out = [extra("glasses", f"glasses-{side}-lens", "glasses", "fill", "front", "eyes", [canvas(p) for p in lens])
           for side, lens in zip(("right", "left"), worn.lenses)]
    out.append(extra("glasses", "glasses-bridge", "glasses", "stroke", "front", "eyes", [canvas(p) for p in worn.bridge]))
    out += [extra("glasses", f"glasses-{side}-temple", "glasses", "stroke", "front", "temples",
                  [canvas(p) for p in temple]) for side, temple in zip(("right", "left"), worn.temples) if len(temple) >= 2]
    return out


def glasses_style(worn: Glasses, work_to_canvas: float) -> dict[str, Any]:
    """The rims' colour and thickness; tinted lenses filled with their tint (sunglasses hide the eyes)."""
    return {"fill": worn.tint, "stroke": worn.rim_colour, "width": round(max(worn.rim_width * work_to_canvas, MIN_RIM), 2)}


def _mixed(a: str, b: str, share: float) -> str:
    """``share`` of the way from colour ``a`` to ``b``."""
    rgb = [(1 - share) * int(a[i:i + 2], 16) + share * int(b[i:i + 2], 16) for i in (1, 3, 5)]
    return "#" + "".join(f"{round(v):02x}" for v in rgb)


def carried(extras: list[dict[str, Any]], before: Mapping[str, Point], after: Mapping[str, Point]
            ) -> list[dict[str, Any]]:
    """``extras`` moved from the points ``before`` to ``after``, each by the points it follows."""
    out = []
    for e in extras:
        names = FOLLOW[e["follow"]]
        weights, offsets = mls_weights(np.array(e["points"], float), np.array([before[n] for n in names], float))
        moved = weights @ np.array([after[n] for n in names], float).reshape(-1, 2) + offsets
        out.append(e | {"points": [[float(x), float(y)] for x, y in moved]})
    return out
