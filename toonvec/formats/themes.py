"""The colours a person would want to change, as Lottie slots, and the themes that set them.

A slot is one colour the player may replace at run time: every fill or stroke that carries
its ``sid`` takes the slot's value. Which paint gets which slot is decided from the shape's
part, name and paint (skin, outline, hair, brows, iris, lips, clothes...), in painting order, so
the same model always gives the same slots. A slot holds exactly one default colour (the
model's own), so a player that ignores slots (rlottie) and one that applies them (lottie-web,
dotlottie-web) draw the same picture: when one role meets a second colour in the same region
(a hair sheen lighter than the hair) that colour becomes ``hair-2``, and a paint whose colour
already has a slot in its region (a parting drawn in the hair's line colour) shares it. Every
flat colour gets a slot (so a greyscale theme leaves no colour behind); gradients keep theirs.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

#: Regions a slot is shared within (a paint reuses a slot of the same colour only in its region).
REGIONS: Mapping[str, str] = MappingProxyType({
    "face": "head", "left-ear": "head", "right-ear": "head", "body": "head", "hair": "hair", "fringe": "hair",
    "left-eyebrow": "brows", "right-eyebrow": "brows", "left-eye": "eyes", "right-eye": "eyes",
    "mouth": "mouth", "nose": "nose", "neckline": "head",
})
#: The lines that bound the figure against the page.
SILHOUETTE_LINES = frozenset({"outline", "hair-line", "clothes-line", "hat-line"})
#: The dark masses a dark page would swallow: lifted by the dark-background theme.
DARK_MASSES = frozenset({"hair", "clothes", "hat"})
#: The themes every .lottie carries, with the names a page may show.
THEME_NAMES: Mapping[str, str] = MappingProxyType({
    "model": "The model's own palette",
    "greyscale": "Greyscale (the same lightness)",
    "dark-background": "For a dark background (a light outline, dark hair and clothes lifted)",
})


@dataclass(frozen=True, slots=True)
class Slot:
    """One recolourable colour: its id (the ``sid``), its role and its default ``#rrggbb``."""

    id: str
    role: str
    colour: str


@dataclass(frozen=True, slots=True)
class SlotPlan:
    """The slots of an animation, and which paint of which shape carries which slot."""

    slots: tuple[Slot, ...]
    #: (shape name, "fill" | "stroke") -> slot id
    paints: Mapping[tuple[str, str], str]


def role(part: str, name: str, paint: str) -> str:
    """The slot role of a shape's fill or stroke: the names a person looks for (skin, outline, hair,
    brows, iris, lips, clothes), then the rest by their part (eye-white, teeth, glasses...)."""
    fill = paint == "fill"
    if part in ("face", "left-ear", "right-ear"):
        return "skin" if fill else "outline"
    if part == "neckline":  # a V neck's or an open collar's skin: the neck's own colour
        return "neck" if fill else "outline"
    if part == "body":
        if "neck" in name:
            return "neck" if fill else "outline"
        return "clothes" if fill else "clothes-line"
    if part in ("hair", "fringe"):
        return "hair" if fill else "hair-line"
    if part.endswith("eyebrow"):
        return "brows"
    if part.endswith("eye"):
        if "iris" in name and fill:
            return "iris"
        if not fill or "lid" in name:
            return "eye-line"
        lowered = name.lower()
        if "pupil" in lowered:
            return "eye-pupil"
        if any(word in lowered for word in ("white", "eyeball", "sclera")):
            return "eye-white"
        return "eye-" + name.removeprefix(part + "-")
    if part == "mouth":
        if "lip" in name:
            return "lips" if fill else "lip-line"
        return ("teeth" if "teeth" in name else "mouth-inside") if fill else "mouth-line"
    if part == "nose":
        return "nose"
    return part if fill else f"{part}-line"


def plan_slots(shapes: Iterable[tuple[str, str, str | None, str | None]]) -> SlotPlan:
    """Slots for ``(part, name, fill, stroke)`` in painting order (colours ``#rrggbb`` or None;
    a gradient paint is given as None)."""
    slots: list[Slot] = []
    by_colour: dict[tuple[str, str], str] = {}  # (region, colour) -> slot id
    paints: dict[tuple[str, str], str] = {}
    for part, name, fill, stroke in shapes:
        region = REGIONS.get(part, part)
        for paint, colour in (("fill", fill), ("stroke", stroke)):
            if colour is None:
                continue
            kind = role(part, name, paint)
            colour = colour.lower()
            slot_id = by_colour.get((region, colour))
            if slot_id is None:
                taken = sum(1 for s in slots if s.role == kind)
                slot_id = kind if not taken else f"{kind}-{taken + 1}"
                slots.append(Slot(slot_id, kind, colour))
                by_colour[(region, colour)] = slot_id
            paints[(name, paint)] = slot_id
    return SlotPlan(tuple(slots), paints)


def rgb(hex_colour: str) -> tuple[float, float, float]:
    """``#rrggbb`` as 0..1 channels."""
    return tuple(int(hex_colour[i : i + 2], 16) / 255.0 for i in (1, 3, 5))  # type: ignore[return-value]


def hex_colour(channels: Iterable[float]) -> str:
    return "#" + "".join(f"{round(min(1.0, max(0.0, c)) * 255):02x}" for c in channels)


def _linear(c: float) -> float:
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def _encoded(c: float) -> float:
    return c * 12.92 if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055


def luminance(hex_colour_: str) -> float:
    """Relative luminance (Rec. 709 weights, in linear light)."""
    r, g, b = (_linear(c) for c in rgb(hex_colour_))
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def grey(hex_colour_: str) -> str:
    """The grey of the same luminance."""
    return hex_colour([_encoded(luminance(hex_colour_))] * 3)


def towards_white(hex_colour_: str, share: float) -> str:
    return hex_colour(c + (1.0 - c) * share for c in rgb(hex_colour_))


def for_dark_background(slot: Slot) -> str:
    """The silhouette's lines made light and its dark masses lifted (a dark outline, dark hair, a
    dark hat or a dark suit vanish on a dark page); what is drawn over the skin (nose, eyes, lips, brows) is kept."""
    if slot.role in SILHOUETTE_LINES:
        return towards_white(slot.colour, 0.8)
    if slot.role in DARK_MASSES and luminance(slot.colour) < 0.1:
        return towards_white(slot.colour, 0.3)
    return slot.colour


def themes(slots: Iterable[Slot]) -> dict[str, dict[str, str]]:
    """Theme id -> slot id -> ``#rrggbb``: the model's palette, a greyscale one, one for a dark page."""
    slots = tuple(slots)
    return {
        "model": {s.id: s.colour for s in slots},
        "greyscale": {s.id: grey(s.colour) for s in slots},
        "dark-background": {s.id: for_dark_background(s) for s in slots},
    }
