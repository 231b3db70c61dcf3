"""The palette, sampled from the photo as a person sees it: skin, hair, brows, lips, iris and clothes.

First the photo's cast is taken out (``balance.py``: gains found on the eye whites, the teeth
or the grey world), then each colour is a robust middle of its part's balanced pixels, so
shadows, highlights, the light and neighbouring parts do not pull it: skin from the lit
midtones of the cheeks and the forehead, hair from the hair region (its lit middle; the
temples' where the crown differs as a hat does), brows from the darker half of the brow band,
lips from the redder half of the lip band (never the teeth), the iris from the mid-dark pixels
around each pupil, clothes below the neck where the person is and the skin is not. Grey and
white hair keep a low chroma (a residual cast would tint them). Outline colours are their fill
darkened (the same hue, so a grey photo keeps a grey palette); the colours a photo does not
give (eye white, pupil, mouth, teeth) come from the base model, turned grey when the photo is.
"""

from __future__ import annotations

from collections.abc import Mapping

import cv2
import numpy as np

from ..contracts import Point
from .balance import (
    CLIPPED,
    Balance,
    in_photo,
    is_grey,
    lab,
    mask_pixels,
    to_linear,
    to_srgb,
    white_balance,
)
from .segment import WORK_EYES, Regions, cheek_patches

#: Outline = fill times this, per part.
DARKEN = {"skin": 0.5, "hair": 0.5, "lips": 0.6, "nose": 0.57, "eye": 0.7}
#: The neck is the skin in shadow; the hair's sheen is its fill this share of the way to white.
NECK_SHADE, SHEEN = 0.9, 0.22
#: The skin's lit midtones: these percentiles of its lightness (shadows below, highlights above).
SKIN_LIT = (35, 85)
#: The hair as it shows: its lit middle (the shadows between strands and the sheen left out).
HAIR_LIT = (40, 90)
#: Hair lighter than its backdrop by more than SKIN_LIKE: its strands are the light end of the region.
LIGHT_HAIR_LIT = (85, 100)
#: The skin locus (CIELAB hue angle in degrees, least chroma): skin of every shade lies in it, red-orange
#: to yellow. A balance that leaves a graded photo's skin outside it (mauve, grey-green) is met at its edge.
SKIN_HUE, SKIN_CHROMA = (28.0, 68.0), 15.0
#: Hair or clothes pixels this near the skin (Delta E) are skin the regions took in (a forehead, a chest).
SKIN_LIKE = 12.0
#: The temples' hair is taken over the crown's when they differ by this much (a hat over the hair).
HAT = 30.0
#: Hair below this chroma and above this lightness is grey or white, and is kept to GREY_CHROMA.
GREY_HAIR, GREY_HAIR_LIGHT, GREY_CHROMA = 13.0, 45.0, 5.0


def hex_colour(bgr: np.ndarray) -> str:
    b, g, r = (int(round(float(min(max(v, 0.0), 255.0)))) for v in bgr)
    return f"#{r:02x}{g:02x}{b:02x}"


def _rgb(colour: str) -> np.ndarray:
    return np.array([int(colour[5:7], 16), int(colour[3:5], 16), int(colour[1:3], 16)], float)  # BGR


def colour_lab(colour: str) -> np.ndarray:
    """CIELAB of a ``#rrggbb`` colour."""
    return lab(_rgb(colour)[None])[0]


def darker(colour: str, factor: float) -> str:
    return hex_colour(_rgb(colour) * factor)


def lighter(colour: str, share: float) -> str:
    """``share`` of the way to white."""
    return hex_colour(_rgb(colour) + (255.0 - _rgb(colour)) * share)


def greyed(colour: str) -> str:
    b, g, r = _rgb(colour)
    y = 0.114 * b + 0.587 * g + 0.299 * r
    return hex_colour(np.array([y, y, y]))


def hair_kind(colour: str) -> str:
    """What a person would call the hair colour: black, brown, blond, red, grey or white."""
    lightness, a, b = colour_lab(colour)
    chroma, hue = float(np.hypot(a, b)), float(np.degrees(np.arctan2(b, a)) % 360)
    if chroma < GREY_HAIR and lightness > GREY_HAIR_LIGHT:
        return "white" if lightness > 72 else "grey"
    if lightness < 22:
        return "black"
    if chroma >= 25 and 20 <= hue < 66 and lightness < 68:
        return "red"
    if lightness >= 52 and 55 <= hue < 105:
        return "blond"
    return "brown"


def _middle(pixels: np.ndarray, key: np.ndarray, lo: float, hi: float) -> np.ndarray | None:
    """Mean colour (in linear light) of the pixels whose ``key`` lies between its ``lo`` and ``hi`` percentiles."""
    if len(pixels) < 4:
        return None
    a, b = np.percentile(key, [lo, hi])
    chosen = pixels[(key >= a) & (key <= b)]
    return to_srgb(to_linear(chosen if len(chosen) else pixels).mean(axis=0))


def _or(colour: np.ndarray | None, fallback: str) -> str:
    """A sampled colour, or (a part too small to sample) one derived from another part's."""
    return fallback if colour is None else hex_colour(colour)


def _polygon(shape: tuple[int, ...], points: list[Point]) -> np.ndarray:
    mask = np.zeros(shape[:2], np.uint8)
    cv2.fillPoly(mask, [np.round(points).astype(np.int32)], 1)
    return mask


def _patches(shape: tuple[int, ...], patches: list[tuple[float, float, float]]) -> np.ndarray:
    mask = np.zeros(shape[:2], np.uint8)
    for cx, cy, r in patches:
        cv2.circle(mask, (round(cx), round(cy)), max(1, round(r)), 1, -1)
    return mask


def skin_patches(pts: Mapping[str, Point]) -> list[tuple[float, float, float]]:
    """The two cheek patches and the forehead's, over the brows' inner ends (work pixels)."""
    u = WORK_EYES
    x = (pts["4.2"][0] + pts["4.1"][0]) / 2.0
    y = min(pts["4.2"][1], pts["4.1"][1]) - 0.4 * u
    return [*cheek_patches(dict(pts)), (x, y, 0.2 * u)]


def _skin(img: np.ndarray, lab_img: np.ndarray, regions: Regions, *, locus: bool) -> np.ndarray:
    """The lit midtones of the cheeks and forehead (the skin region's part of them, when it has enough)."""
    u = WORK_EYES
    patch = _patches(img.shape, skin_patches(regions.points)) > 0
    chosen = patch & (regions.skin > 0) & (regions.hair == 0)
    if chosen.sum() < 0.1 * u * u:
        chosen = _patches(img.shape, cheek_patches(regions.points)) > 0
    unclipped = chosen & (regions.image.max(axis=2) < CLIPPED)  # a clipped channel is a highlight, not the skin's colour
    if unclipped.sum() >= 0.05 * u * u:
        chosen = unclipped
    skin = _middle(img[chosen], lab_img[chosen][:, 0], *SKIN_LIT)
    return in_skin_locus(skin) if locus else skin  # a grey photo's skin stays grey


def in_skin_locus(colour: np.ndarray) -> np.ndarray:
    """The colour with its hue and chroma brought to the skin locus' edge where they lie past it (lightness kept)."""
    lightness, a, b = lab(colour[None])[0]
    chroma, hue = float(np.hypot(a, b)), float(np.degrees(np.arctan2(b, a)))
    if hue < -90.0:
        hue += 360.0
    hue2 = min(max(hue, SKIN_HUE[0]), SKIN_HUE[1])
    chroma2 = max(chroma, SKIN_CHROMA * min(1.0, lightness / 40.0))  # the darkest skin is less saturated
    if hue2 == hue and chroma2 == chroma:
        return colour
    t = np.radians(hue2)
    return from_lab_one(lightness, chroma2 * np.cos(t), chroma2 * np.sin(t))


def from_lab_one(lightness: float, a: float, b: float) -> np.ndarray:
    return np.clip(cv2.cvtColor(np.float32([[[lightness, a, b]]]), cv2.COLOR_LAB2BGR)[0, 0].astype(float) * 255.0, 0, 255)


def _hair(img: np.ndarray, lab_img: np.ndarray, regions: Regions, hairline: Mapping[str, Point],
          skin: np.ndarray) -> np.ndarray | None:
    """The hair region's lit middle, without the skin it took in; the temples' when a hat covers the crown."""
    u, pts = WORK_EYES, regions.points
    skin_lab = lab(skin[None])[0]
    skin_like = np.linalg.norm(lab_img - skin_lab, axis=2) <= SKIN_LIKE
    if np.hypot(*skin_lab[1:]) >= GREY_HAIR:  # a coloured skin: what has no colour is not it (white or grey hair)
        skin_like &= np.hypot(lab_img[..., 1], lab_img[..., 2]) >= GREY_HAIR
    else:  # a grey photo's skin is known by the regions alone: white hair is as light as it
        skin_like[:] = False
    hair = (regions.hair > 0) & ~skin_like
    window = _hair_window(lab_img, regions, hair)
    rows = np.arange(img.shape[0])[:, None]
    brow_y = min(pts["4.4"][1], pts["4.3"][1])
    eye_y = (pts["3.6"][1] + pts["3.5"][1]) / 2.0
    cols = np.arange(img.shape[1])[None, :]
    crown = hair & (rows < brow_y - 0.8 * u)
    beside = (cols < pts["10.10"][0]) | (cols > pts["10.9"][0])  # beside the face, where a hat's brim is not
    temples = hair & beside & (rows >= brow_y - 0.4 * u) & (rows <= eye_y + 0.3 * u)
    enough = 0.05 * u * u
    if crown.sum() < enough:  # no hair region over the forehead: what is not skin just above the hairline
        top_y, front = hairline["11.1"][1], np.zeros(img.shape[:2], bool)
        front[max(0, round(top_y - 0.6 * u)):max(0, round(top_y - 0.1 * u)),
              max(0, round(hairline["11.2a"][0])):max(0, round(hairline["11.3a"][0]))] = True
        crown = front & (regions.skin == 0) & (regions.valid > 0)
    middle = {}
    for name, zone in (("crown", crown), ("temples", temples)):
        if zone.sum() >= enough:
            middle[name] = _middle(img[zone], lab_img[zone][:, 0], *window)
    if not middle:
        whole = hair if hair.sum() >= 20 else None
        return None if whole is None else _middle(img[whole], lab_img[whole][:, 0], *window)
    if len(middle) == 2:
        apart = float(np.linalg.norm(lab(middle["crown"][None])[0] - lab(middle["temples"][None])[0]))
        if apart <= HAT:
            both = crown | temples
            return _middle(img[both], lab_img[both][:, 0], *window)
        return middle["temples"]
    return next(iter(middle.values()))


def _hair_window(lab_img: np.ndarray, regions: Regions, hair: np.ndarray) -> tuple[float, float]:
    """The percentiles of lightness that are the hair itself: its lit middle, or, for hair lighter
    than the backdrop behind it (white wisps on a dark wall), its light end: there the pixels
    between the strands are the backdrop showing through, not shadow."""
    backdrop = (regions.person == 0) & (regions.valid > 0)
    backdrop[round(min(regions.points["3.6"][1], regions.points["3.5"][1])):] = False
    if hair.sum() < 20 or backdrop.sum() < 20:
        return HAIR_LIT
    apart = float(np.median(lab_img[hair][:, 0]) - np.median(lab_img[backdrop][:, 0]))
    return LIGHT_HAIR_LIT if apart > SKIN_LIKE else HAIR_LIT


def _kept_grey(colour: np.ndarray) -> np.ndarray:
    """Grey or white hair with its chroma held to GREY_CHROMA (the photo's residual cast would tint
    it), and none at all unless warm: grey hair yellows with age, it is never blue or green (that is
    the backdrop showing through it)."""
    lightness, a, b = lab(colour[None])[0]
    chroma = float(np.hypot(a, b))
    if chroma >= GREY_HAIR or lightness <= GREY_HAIR_LIGHT:
        return colour
    warm = SKIN_HUE[0] <= float(np.degrees(np.arctan2(b, a))) % 360 <= 110.0
    if warm and chroma <= GREY_CHROMA:
        return colour
    k = GREY_CHROMA / chroma if warm else 0.0
    return cv2.cvtColor(np.float32([[[lightness, a * k, b * k]]]), cv2.COLOR_LAB2BGR)[0, 0].astype(float) * 255.0


def _iris(image: np.ndarray, pts: Mapping[str, Point], unit: float, balance: Balance) -> np.ndarray | None:
    """The mid-dark pixels around each pupil, inside the lids (the pupil and the catchlight left out)."""
    found = []
    for pupil, outline in (("3.6", ("3.8", "3.2", "3.12", "3.4")), ("3.5", ("3.7", "3.1", "3.11", "3.3"))):
        cx, cy = pts[pupil]
        r = 0.1 * unit
        circle = [(cx + r * np.cos(t), cy + r * np.sin(t)) for t in np.linspace(0, 2 * np.pi, 24, endpoint=False)]
        inside = _clip_to(mask_pixels(image, circle), image, circle, [pts[n] for n in outline])
        found.append(inside)
    pixels = balance.apply(np.vstack(found)) if sum(len(f) for f in found) else np.zeros((0, 3))
    return _middle(pixels, lab(pixels)[:, 0], 20, 60) if len(pixels) >= 4 else None


def _clip_to(circle_pixels: np.ndarray, image: np.ndarray, circle: list[Point], lids: list[Point]) -> np.ndarray:
    """The circle's pixels inside the lids as well (all of the circle's when the lids hold almost none)."""
    inside = mask_pixels(image, _intersection(circle, lids))
    return inside if len(inside) >= 4 else circle_pixels


def _intersection(a: list[Point], b: list[Point]) -> list[Point]:
    """The overlap of two convex polygons (an empty list when they do not meet)."""
    area, points = cv2.intersectConvexConvex(np.float32(a), np.float32(b))
    return [] if area <= 0 or points is None else [tuple(p) for p in points.reshape(-1, 2)]


def sample_palette(regions: Regions, hairline: Mapping[str, Point], *, bald: bool,
                   photo: np.ndarray | None = None) -> dict[str, str]:
    """Fill colours of skin, hair, brow, lips, iris and clothes, with the photo's cast taken out.

    ``photo``: the image ``regions`` was cut from; the eye whites, teeth and irises are read
    from it at full size (the work frame's are a few blurred pixels), the rest from the work frame.
    """
    pts, u = regions.points, WORK_EYES
    raw_cheeks = regions.image[_patches(regions.image.shape, cheek_patches(pts)) > 0]
    balance = white_balance(regions, photo, skin_lightness=float(np.median(lab(raw_cheeks)[:, 0])))
    img = balance.apply(regions.image)
    lab_img = lab(img).reshape(img.shape)
    skin = _skin(img, lab_img, regions, locus=not is_grey(regions.image))
    palette = {"skin": hex_colour(skin)}
    hair = None if bald else _hair(img, lab_img, regions, hairline, skin)
    palette["hair"] = palette["skin"] if hair is None else hex_colour(_kept_grey(hair))
    brow_mask = np.zeros(img.shape[:2], np.uint8)
    for names in (("4.2", "4.4", "4.4a", "4.6"), ("4.1", "4.3", "4.3a", "4.5")):
        top = [pts[n] for n in names]
        brow_mask |= _polygon(img.shape, top + [(x, y + 0.12 * u) for x, y in reversed(top)])
    brows = brow_mask > 0
    palette["brow"] = _or(_middle(img[brows], lab_img[brows][:, 0], 0, 45), darker(palette["hair"], 0.9))
    outer = _polygon(img.shape, [pts[n] for n in ("8.4", "8.9", "8.1", "8.10", "8.3", "8.2")])
    inner = _polygon(img.shape, [pts[n] for n in ("8.4", "2.2", "8.3", "2.3")])
    lips = (outer > 0) & (inner == 0)
    palette["lips"] = _or(_middle(img[lips], lab_img[lips][:, 1], 50, 100), darker(palette["skin"], 0.8))
    palette["iris"] = _or(_iris(*in_photo(regions, photo), balance), darker(palette["brow"], 0.8))
    clothes = _clothes(img, lab_img, regions, skin)
    if clothes is not None:
        palette["clothes"] = hex_colour(clothes)
    return palette


def _clothes(img: np.ndarray, lab_img: np.ndarray, regions: Regions, skin: np.ndarray) -> np.ndarray | None:
    """Below the chin and the neck, either side of it, where the person is and the skin is not: the shirt or jacket."""
    pts, u = regions.points, WORK_EYES
    body = np.zeros(img.shape[:2], bool)
    top, mid_x = round(pts["2.1"][1] + 1.0 * u), pts["2.1"][0]
    for side in (-1, 1):
        x0, x1 = sorted((round(mid_x + side * 0.5 * u), round(mid_x + side * 1.3 * u)))
        body[top:top + round(0.8 * u), max(0, x0):max(0, x1)] = True
    body &= (regions.valid > 0) & (regions.skin == 0)
    body &= np.linalg.norm(lab_img - lab(skin[None])[0], axis=2) > SKIN_LIKE
    # Not limited to regions.person: GrabCut, seeded on the head, leaves a dark suit out of it and
    # keeps the white shirt between its lapels (obama2: the shirt's #f3faec for the suit's #252531).
    if body.sum() <= 0.2 * u * u:
        return None
    return from_median(lab_img[body])


def from_median(values: np.ndarray) -> np.ndarray:
    """BGR of the per-channel median of Lab values."""
    return cv2.cvtColor(np.float32([[np.median(values, axis=0)]]), cv2.COLOR_LAB2BGR)[0, 0].astype(float) * 255.0


def build_style(palette: Mapping[str, str], base: Mapping[str, Mapping[str, object]], *, grey: bool,
                bald: bool) -> dict[str, dict[str, object]]:
    """The model's style: the base model's widths and fixed colours, the photo's fills."""
    style = {key: dict(value) for key, value in base.items()}

    def tint(colour: object) -> object:
        return greyed(colour) if grey and isinstance(colour, str) else colour

    for key, part in style.items():
        part["fill"], part["stroke"] = tint(part["fill"]), tint(part["stroke"])
    style["skin"].update(fill=palette["skin"], stroke=darker(palette["skin"], DARKEN["skin"]))
    style["hair"].update(fill=palette["hair"], stroke=darker(palette["hair"], DARKEN["hair"]))
    style["nose"].update(stroke=darker(palette["skin"], DARKEN["nose"]))
    style["brow"].update(fill=palette["brow"], stroke=palette["brow"])
    style["eye"].update(stroke=darker(palette["brow"], DARKEN["eye"]))
    style["iris"].update(fill=palette["iris"])
    style["lips"].update(fill=palette["lips"], stroke=darker(palette["lips"], DARKEN["lips"]))
    # The built-ins' optional parts: a parting and a fringe are the artist's, not measured here.
    for key in ("parting", "fringe"):
        style.pop(key, None)
    if "neck" in style:  # in the jaw's shadow
        style["neck"].update(fill=darker(palette["skin"], NECK_SHADE), stroke=style["skin"]["stroke"])
    if "clothes" in style and "clothes" in palette:
        style["clothes"].update(fill=palette["clothes"], stroke=darker(palette["clothes"], DARKEN["hair"]))
    if "sheen" in style:
        if bald:
            style.pop("sheen")
        else:
            style["sheen"].update(stroke=lighter(palette["hair"], SHEEN))
    return style
