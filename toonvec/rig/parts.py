"""Which face part each shape of the art belongs to, from the names around it.

Names are toonvec's own part names (what ``toonvec draw`` writes as layers)
and the layer names of Adobe Character Animator puppets. They are matched
case-insensitively, with a leading ``+`` (Character Animator's "independent"
mark), Illustrator's id escapes (``_x2B_``, ``_x20_``) and its numeric
suffixes for repeated names (``Left_Eye_2_``) ignored, in ``inkscape:label``,
``id`` or ``data-name``. The innermost recognised name decides, so a path
named ``left-eye-outline`` inside the layer ``left-eye`` is part of that eye.
Left and right are the character's own (its left eye is on the image's right).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

from .parse import ArtShape

EYE_ROLES = {
    "white": ("eye-white", "eyeball", "eye-ball", "pupil-range", "sclera", "eye-white-fill"),
    "iris": ("eye-iris", "iris"),
    "pupil": ("eye-pupil", "pupil"),
    "blink": ("blink", "eye-blink", "eye-closed", "closed-eye"),
    "shine": ("eye-catchlight", "catchlight", "eye-highlight", "highlight", "eye-shine"),
}
MOUTH_ROLES = {"upper-lip": "upper-lip", "lower-lip": "lower-lip", "mouth-inside": "inside", "teeth": "teeth"}
#: Character Animator's visemes and Rhubarb Lip Sync's mouth shapes, as drawn inside ``Mouth``.
VISEMES = ("neutral", "ah", "aa", "d", "ee", "f", "l", "m", "oh", "r", "s", "uh", "w-oo", "woo", "smile",
           "surprised", "a", "b", "c", "e", "g", "h", "x")
PARTS = ("body", "hair", "face", "left-ear", "right-ear", "nose", "left-eyebrow", "right-eyebrow", "left-eye",
         "right-eye", "mouth", "glasses", "beard", "moustache", "goatee", "stubble", "hat", "marks", "lids")
#: Parts a face is expected to have; a missing one is warned about.
EXPECTED = ("face", "left-eye", "right-eye", "left-eyebrow", "right-eyebrow", "nose", "mouth")
#: Names of what belongs to no part and stays put (``art`` is the group toonvec writes such shapes in).
STAY = ("art", "background", "backdrop", "static")
SYNONYMS = {"face-contour": "face", "neck": "body", "clothes": "body", "torso": "body", "left-brow": "left-eyebrow", "right-brow": "right-eyebrow",
            "hairs": "hair", "shirt": "body", "tie": "body", "collar": "body", "neckline": "body"}


@dataclass(frozen=True, slots=True)
class Member:
    """A shape of the art with the part it animates with (``None``: stays put) and its role there."""

    shape: ArtShape
    part: str | None
    role: str = "other"


def normalise(name: str) -> str:
    """Lower case, words joined by ``-``, without ``+`` or Illustrator's escapes and suffixes."""
    text = name.replace("_x2B_", "+").replace("_x20_", " ").replace("_x5F_", "_").replace("_x2D_", "-")
    text = re.sub(r"[\s_]+", "-", text.strip().lower()).strip("-")
    text = re.sub(r"-\d+$", "", text)
    return text.lstrip("+").strip("-")


def _lookup(name: str) -> tuple[str, str] | None:
    """(part, role) for one normalised name, or None."""
    n = SYNONYMS.get(name, name)
    if n == "head":  # Character Animator's top group (and toonvec's roll group): what is loose in it is the face
        return "face", "head"
    if n in PARTS:
        return n, "other"
    for side in ("left", "right"):
        if not n.startswith(side + "-"):
            continue
        rest = n[len(side) + 1 :]
        for role, names in EYE_ROLES.items():
            if rest in names:
                return f"{side}-eye", role
        if rest in ("eyebrow", "brow"):
            return f"{side}-eyebrow", "other"
    if n in MOUTH_ROLES:
        return "mouth", MOUTH_ROLES[n]
    return None


def classify(shape: ArtShape) -> Member:
    """The innermost recognised name around ``shape`` decides its part."""
    levels = [[normalise(n) for n in level] for level in shape.names]
    for depth, level in enumerate(levels):
        for name in level:
            if name in VISEMES and any("mouth" in outer for outer in levels[depth + 1 : depth + 2]):
                return Member(shape, "mouth", f"viseme:{name}")
            if name in STAY:
                return Member(shape, None, "stay")
            found = _lookup(name)
            if found is not None:
                return Member(shape, *found)
    return Member(shape, None)


def looked_for() -> str:
    """The names toonvec recognises, for the error of a file with none of them."""
    toonvec = ", ".join(PARTS)
    animator = "Head, Left Eye, Right Eye, Left Pupil, Left Eyebrow, Mouth, Left Blink (and Right ...)"
    return f"toonvec's part names ({toonvec}) or Character Animator's ({animator})"


def named_parts(names: Iterable[str]) -> list[str]:
    """The names among ``names`` that name a face part (each once, as written)."""
    return list(dict.fromkeys(n for n in names if _lookup(normalise(n)) is not None))


def present(members: Iterable[Member]) -> set[str]:
    return {m.part for m in members if m.part is not None}
