"""The palette, sampled from the photo: skin, hair, brows, lips and iris; outlines from the fills.

Each colour is a robust middle of the pixels of its part, so shadows, highlights and
neighbouring parts do not pull it: skin from the two cheek patches (the middle of their
lightness range), hair from the hair region, brows from the darker half of the brow band,
lips from the redder half of the lip band (never the teeth), the iris from the mid-dark
pixels around each pupil. Outline colours are their fill darkened (the same hue, so a grey
photo keeps a grey palette); the colours a photo does not give (eye white, pupil, mouth,
teeth) come from the base model, turned grey when the photo is.
"""

from __future__ import annotations

from collections.abc import Mapping

import cv2
import numpy as np

from ..contracts import Point
from .segment import WORK_EYES, Regions, cheek_patches, patch_pixels

#: Outline = fill times this, per part.
DARKEN = {"skin": 0.5, "hair": 0.5, "lips": 0.6, "nose": 0.57, "eye": 0.7}
#: The neck is the skin in shadow; the hair's sheen is its fill this share of the way to white.
NECK_SHADE, SHEEN = 0.9, 0.22


def hex_colour(bgr: np.ndarray) -> str:
    b, g, r = (int(round(float(min(max(v, 0.0), 255.0)))) for v in bgr)
    return f"#{r:02x}{g:02x}{b:02x}"


def _rgb(colour: str) -> np.ndarray:
    return np.array([int(colour[5:7], 16), int(colour[3:5], 16), int(colour[1:3], 16)], float)  # BGR


def darker(colour: str, factor: float) -> str:
    return hex_colour(_rgb(colour) * factor)


def lighter(colour: str, share: float) -> str:
    """``share`` of the way to white."""
    return hex_colour(_rgb(colour) + (255.0 - _rgb(colour)) * share)


def greyed(colour: str) -> str:
    b, g, r = _rgb(colour)
    y = 0.114 * b + 0.587 * g + 0.299 * r
    return hex_colour(np.array([y, y, y]))


def _middle(pixels: np.ndarray, key: np.ndarray, lo: float, hi: float) -> np.ndarray | None:
    """Mean colour of the pixels whose ``key`` lies between its ``lo`` and ``hi`` percentiles."""
    if len(pixels) < 4:
        return None
    a, b = np.percentile(key, [lo, hi])
    chosen = pixels[(key >= a) & (key <= b)]
    return (chosen if len(chosen) else pixels).mean(axis=0)


def _or(colour: np.ndarray | None, fallback: str) -> str:
    """A sampled colour, or (a part too small to sample) one derived from another part's."""
    return fallback if colour is None else hex_colour(colour)


def _polygon(shape: tuple[int, ...], points: list[Point]) -> np.ndarray:
    mask = np.zeros(shape[:2], np.uint8)
    cv2.fillPoly(mask, [np.round(points).astype(np.int32)], 1)
    return mask


def sample_palette(regions: Regions, hairline: Mapping[str, Point], *, bald: bool) -> dict[str, str]:
    """Fill colours of skin, hair, brow, lips and iris sampled from the work image."""
    img, pts = regions.image, regions.points
    lab = cv2.cvtColor(img, cv2.COLOR_BGR2LAB)
    u = WORK_EYES
    cheeks = patch_pixels(img, cheek_patches(pts))
    skin = _middle(cheeks, patch_pixels(lab, cheek_patches(pts))[:, 0].astype(float), 25, 90)
    palette = {"skin": hex_colour(skin)}
    # Hair from just above the hairline, where it surely is hair (the outline's edges may hold
    # background, and dark hair on a dark background may be missing from the hair region).
    front = np.zeros(img.shape[:2], np.uint8)
    top_y = hairline["11.1"][1]
    front[max(0, round(top_y - 0.6 * u)):max(0, round(top_y)),
          max(0, round(hairline["11.2a"][0])):max(0, round(hairline["11.3a"][0]))] = 1
    enough = 0.05 * u * u
    hair = img[(regions.hair > 0) & (front > 0)]
    if len(hair) < enough:  # the band holds no hair region: take what is not skin just above the hairline
        front[: max(0, round(top_y - 0.3 * u))] = 0
        hair = img[(regions.skin == 0) & (front > 0) & (regions.valid > 0)]
    if len(hair) < enough:
        hair = img[regions.hair > 0]
    palette["hair"] = palette["skin"] if bald or len(hair) < 20 else hex_colour(np.median(hair, axis=0))
    brow_mask = np.zeros(img.shape[:2], np.uint8)
    for names in (("4.2", "4.4", "4.4a", "4.6"), ("4.1", "4.3", "4.3a", "4.5")):
        top = [pts[n] for n in names]
        band = top + [(x, y + 0.12 * u) for x, y in reversed(top)]
        brow_mask |= _polygon(img.shape, band)
    brows = img[brow_mask > 0]
    palette["brow"] = _or(_middle(brows, lab[brow_mask > 0][:, 0].astype(float), 0, 45), darker(palette["hair"], 0.9))
    outer = _polygon(img.shape, [pts[n] for n in ("8.4", "8.9", "8.1", "8.10", "8.3", "8.2")])
    inner = _polygon(img.shape, [pts[n] for n in ("8.4", "2.2", "8.3", "2.3")])
    lips = (outer > 0) & (inner == 0)
    palette["lips"] = _or(_middle(img[lips], lab[lips][:, 1].astype(float), 50, 100), darker(palette["skin"], 0.8))
    iris = np.zeros(img.shape[:2], np.uint8)
    eye_hole = np.zeros(img.shape[:2], np.uint8)
    for pupil, outline in (("3.6", ("3.8", "3.2", "3.12", "3.4")), ("3.5", ("3.7", "3.1", "3.11", "3.3"))):
        cv2.circle(iris, tuple(int(round(v)) for v in pts[pupil]), max(1, round(0.1 * u)), 1, -1)
        eye_hole |= _polygon(img.shape, [pts[n] for n in outline])
    inside = (iris > 0) & (eye_hole > 0)
    if inside.sum() < 4:
        inside = iris > 0
    palette["iris"] = _or(_middle(img[inside], lab[inside][:, 0].astype(float), 20, 60), darker(palette["brow"], 0.8))
    body = np.zeros(img.shape[:2], np.uint8)  # below the chin and the neck, either side of it: the clothes
    top, mid_x = round(pts["2.1"][1] + 1.0 * u), pts["2.1"][0]
    for side in (-1, 1):
        x0, x1 = sorted((round(mid_x + side * 0.5 * u), round(mid_x + side * 1.3 * u)))
        body[top:top + round(0.8 * u), max(0, x0):max(0, x1)] = 1
    body &= regions.valid & (1 - regions.skin)
    if body.sum() > 0.2 * u * u:
        palette["clothes"] = hex_colour(np.median(img[body > 0], axis=0))
    return palette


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
