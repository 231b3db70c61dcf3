"""White balance on the face's own neutrals, so the palette is the person's, not the light's.

A photo's light and its background tint every pixel: a warm room draws a pale man brown, a
blue studio wall a woman lavender. A viewer discounts that cast by what they know is near
white in a face, and so does this: the **sclera** (the eye whites between the lids, outside
the iris), the **teeth** when the mouth is open, and only where both fail the **grey world**
of the work image's less coloured pixels, trusted half way. Each gives a per-channel gain in
linear RGB (von Kries) that takes that neutral to its own natural colour (a sclera and teeth
are a little warm, not paper white); the gains keep the luminance, so only the cast changes.

The neutrals are read from the photo itself where it is given (a sclera is a few dozen pixels
even there; the work frame's 48-pixel eye distance leaves it a dozen, blurred into the lids).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..contracts import Point
from .checks import OPEN_MOUTH, mouth_gap
from .segment import WORK_EYES, Regions, cheek_patches, patch_pixels

#: The natural (a*, b*) of each neutral in CIELAB under daylight: an adult sclera and natural teeth are
#: a little yellow (dental shade guides measure b* 10-20), so neither is taken to paper white.
TARGETS = {"sclera": (2.0, 8.0), "teeth": (1.0, 12.0), "grey-world": (0.0, 0.0)}
#: A neutral is refused when its chroma (C*ab) exceeds this (tinted glasses, lids, lips)
#: or its lightness falls under this share of the skin's (an eye in deep shadow).
MAX_CHROMA, MIN_LIGHTNESS = 34.0, 0.6
#: Gains are kept within this factor either way; the grey world moves this share of the way.
MAX_GAIN, GREY_WORLD_SHARE = 1.9, 0.5
#: Iris radius in eye distances (an iris is ~12 mm across, the eyes ~63 mm apart), with room for the pupil's error.
IRIS = 0.12
#: A pixel with a channel at or over this has been clipped by the camera.
CLIPPED = 250
#: Luminance weights of linear sRGB, in BGR order.
LUMA = np.array([0.0722, 0.7152, 0.2126])


@dataclass(frozen=True, slots=True)
class Balance:
    """Per-channel gains (B, G, R) in linear light and the neutral they came from."""

    gains: tuple[float, float, float]
    source: str

    def apply(self, image: np.ndarray) -> np.ndarray:
        """The image (uint8 or float BGR, 0-255) corrected, as float 0-255."""
        if self.source == "none":
            return image.astype(np.float64)
        return to_srgb(to_linear(image) * np.array(self.gains))


def to_linear(bgr: np.ndarray) -> np.ndarray:
    v = np.asarray(bgr, np.float64) / 255.0
    return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)


def to_srgb(linear: np.ndarray) -> np.ndarray:
    v = np.clip(linear, 0.0, 1.0)
    return 255.0 * np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)


def lab(bgr: np.ndarray) -> np.ndarray:
    """CIELAB (L* 0-100, a*, b*) of BGR colours (n, 3) in 0-255, through OpenCV's float path."""
    pixels = np.asarray(bgr, np.float32).reshape(-1, 1, 3) / 255.0
    return cv2.cvtColor(pixels, cv2.COLOR_BGR2LAB).reshape(-1, 3).astype(np.float64)


def from_lab(values: np.ndarray) -> np.ndarray:
    """BGR 0-255 (n, 3) of CIELAB colours (unclipped then clipped to the sRGB cube)."""
    pixels = np.asarray(values, np.float32).reshape(-1, 1, 3)
    return np.clip(cv2.cvtColor(pixels, cv2.COLOR_LAB2BGR).reshape(-1, 3).astype(np.float64) * 255.0, 0, 255)


def is_grey(image: np.ndarray) -> bool:
    """No colour to balance (channels equal within JPEG noise), the rule of ``Sitting.grey``."""
    small = image[:: max(1, image.shape[0] // 200), :: max(1, image.shape[1] // 200)].astype(int)
    return bool(np.percentile(small.max(axis=2) - small.min(axis=2), 99) <= 6)


def in_photo(regions: Regions, photo: np.ndarray | None) -> tuple[np.ndarray, dict[str, Point], float]:
    """The image to read small parts from, the points and the eye distance in its pixels:
    the photo's where it is given, else the work frame's."""
    if photo is None:
        return regions.image, regions.points, WORK_EYES
    back = cv2.invertAffineTransform(regions.matrix)
    pts = {n: (float(back[0, 0] * x + back[0, 1] * y + back[0, 2]), float(back[1, 0] * x + back[1, 1] * y + back[1, 2]))
           for n, (x, y) in regions.points.items()}
    return photo, pts, WORK_EYES * float(np.sqrt(abs(np.linalg.det(back[:, :2]))))


def _whitest(pixels: np.ndarray, share: float, least: int) -> np.ndarray | None:
    """The ``share`` of pixels most like a white (light and colourless), or None when too few."""
    pixels = pixels[pixels.max(axis=1) < CLIPPED]  # a clipped channel no longer tells the light's colour
    if len(pixels) < least:
        return None
    values = lab(pixels)
    whiteness = values[:, 0] - 2.0 * np.hypot(values[:, 1], values[:, 2])
    keep = max(least, round(share * len(pixels)))
    return pixels[np.argsort(whiteness)[-keep:]]


def mask_pixels(image: np.ndarray, polygon: list[Point], hole: tuple[Point, float] | None = None) -> np.ndarray:
    """The pixels (n, 3) inside ``polygon`` and outside the circle ``hole``, read from a crop only."""
    pts = np.asarray(polygon, np.float64).reshape(-1, 2)
    if len(pts) < 3:
        return np.zeros((0, 3))
    x0, y0 = np.floor(pts.min(axis=0)).astype(int) - 1
    x1, y1 = np.ceil(pts.max(axis=0)).astype(int) + 2
    x0, y0 = max(x0, 0), max(y0, 0)
    x1, y1 = min(x1, image.shape[1]), min(y1, image.shape[0])
    if x1 <= x0 or y1 <= y0:
        return np.zeros((0, 3))
    mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
    cv2.fillPoly(mask, [np.round(pts - (x0, y0)).astype(np.int32)], 1)
    if hole is not None:
        (cx, cy), r = hole
        cv2.circle(mask, (round(cx - x0), round(cy - y0)), max(1, round(r)), 0, -1)
    return image[y0:y1, x0:x1][mask > 0].astype(np.float64)


def _neutrals(image: np.ndarray, pts: dict[str, Point], unit: float) -> dict[str, np.ndarray]:
    """The sclera's and (mouth open) the teeth's whitest pixels, by name."""
    out = {}
    eyes = []
    for pupil, outline in (("3.6", ("3.8", "3.2", "3.12", "3.4")), ("3.5", ("3.7", "3.1", "3.11", "3.3"))):
        white = _whitest(mask_pixels(image, [pts[n] for n in outline], (pts[pupil], IRIS * unit)), 0.4, 4)
        if white is not None:
            eyes.append(white)
    if eyes and sum(len(e) for e in eyes) >= 16:  # fewer are a blur of lids and lashes (a work frame's sclera)
        out["sclera"] = np.vstack(eyes)
    if mouth_gap(pts) > OPEN_MOUTH:
        teeth = _whitest(mask_pixels(image, [pts[n] for n in ("8.4", "2.2", "8.3", "2.3")]), 0.4, 8)
        if teeth is not None:
            out["teeth"] = teeth
    return out


def _gains(measured: np.ndarray, target_ab: tuple[float, float], share: float = 1.0) -> np.ndarray:
    """Von Kries gains taking the linear colour ``measured`` to its lightness at ``target_ab``, luminance kept."""
    lightness = lab(to_srgb(measured)[None])[0, 0]
    target = to_linear(from_lab(np.array([[lightness, *target_ab]])))[0]
    gains = np.maximum(target, 1e-6) / np.maximum(measured, 1e-6)
    gains = gains ** share
    gains /= float(LUMA @ (gains * measured)) / max(float(LUMA @ measured), 1e-9)
    return np.clip(gains, 1.0 / MAX_GAIN, MAX_GAIN)


def white_balance(regions: Regions, photo: np.ndarray | None = None, *, skin_lightness: float | None = None) -> Balance:
    """The gains that make this photo's face neutrals neutral (see the module's docstring).

    ``photo`` is the image ``regions`` was cut from (its neutrals are read at full size);
    ``skin_lightness`` (L*) lets a neutral darker than the skin's share be refused.
    """
    if is_grey(regions.image):
        return Balance((1.0, 1.0, 1.0), "none")
    image, pts, unit = in_photo(regions, photo)
    found = []
    for name, pixels in _neutrals(image, pts, unit).items():
        mean = to_linear(pixels).mean(axis=0)
        values = lab(to_srgb(mean)[None])[0]
        too_dark = skin_lightness is not None and values[0] < MIN_LIGHTNESS * skin_lightness
        if np.hypot(values[1], values[2]) <= MAX_CHROMA and not too_dark:
            found.append((name, _gains(mean, TARGETS[name])))
    if found:
        gains = np.exp(np.mean([np.log(g) for _, g in found], axis=0))
        return Balance(tuple(float(g) for g in gains), "+".join(name for name, _ in found))
    return _grey_world(regions)


def palette_balance(regions: Regions, photo: np.ndarray | None = None) -> Balance:
    """The balance every colour of a photo model is taken through (the palette's, the clothes',
    the hat's): :func:`white_balance` with the skin's lightness read from the raw cheeks."""
    cheeks = patch_pixels(regions.image, cheek_patches(regions.points))
    return white_balance(regions, photo, skin_lightness=float(np.median(lab(cheeks)[:, 0])))


def _grey_world(regions: Regions) -> Balance:
    """The work image's mean in linear light, over its less coloured half (a wall or a flag would pull the whole's)."""
    pixels = regions.image[regions.valid > 0].astype(np.float64)
    if len(pixels) < 16:
        return Balance((1.0, 1.0, 1.0), "none")
    values = lab(pixels)
    chroma = np.hypot(values[:, 1], values[:, 2])
    calm = pixels[chroma <= np.percentile(chroma, 50)]
    gains = _gains(to_linear(calm).mean(axis=0), TARGETS["grey-world"], GREY_WORLD_SHARE)
    return Balance(tuple(float(g) for g in gains), "grey-world")
