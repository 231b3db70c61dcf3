"""Beard, moustache, goatee, stubble and sideburns, from the lower face's texture and colour.

Facial hair is darker than the same side's upper cheek and carries more fine texture than it.
Texture here is the structure tensor's smaller eigenvalue (its root): a speckle of hairs has
it high, while an edge, a fold or a shadow's border (one direction only) has it near zero, so
a smile's folds, the lips' outline and the shade under the nose or the chin do not count as hair.
Lightness is compared with a reference that runs from the right cheek to the left one, so a
face lit from one side is not half "bearded". A kind is found when enough of its zone is hair:

* **moustache**: between the nose bottom (9.15) and the upper lip (8.1), out to the corners;
* **goatee**: below the lower lip (8.2) down to the chin (2.1);
* **beard**: the goatee's zone and both lower cheeks, along the jaw (2.13-2.1-2.14) up towards
  10.9/10.10, reaching below the chin when the hair goes on;
* **stubble**: no beard, but the whole lower face is darker and less red than the cheeks;
* **sideburns**: short hair going on down in front of both ears.

A smiling or open mouth squeezes the moustache's zone against the teeth and the lips' edges:
there a moustache alone needs a beard or goatee beside it. Everything is in work pixels.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import cv2
import numpy as np

from ..contracts import Point
from .checks import OPEN_MOUTH, mouth_gap, smile_lift
from .colours import hex_colour
from .segment import WORK_EYES, Regions, cheek_patches, patch_pixels

KINDS = ("beard", "moustache", "goatee", "stubble", "sideburns")
#: A pixel is hair with this much more texture than the cheeks (and at least TEXTURE_FLOOR)...
HAIR_TEXTURE, TEXTURE_FLOOR = 2.0, 1.0
#: ...and this much darker (Lab lightness, 0-255) than the cheek on its side.
HAIR_DARK = 12.0
#: Share of a zone that is hair for its kind: beard (the chin, and the two cheeks on average: one
#: may be lit flat), goatee, moustache beside a beard or goatee, and a moustache alone (a closed,
#: unsmiling mouth only). Measured: bare faces reach 0.28 on the chin, 0.25 on the cheeks.
BEARD_SHARE, CHEEKS_SHARE, GOATEE_SHARE, MOUSTACHE_SHARE, LONE_MOUSTACHE = 0.35, 0.25, 0.45, 0.5, 0.7
#: An open mouth (a tongue, the chin's stretched shade: 0.53 on Einstein's tongue-out photo, no beard)
#: asks this share of the chin and the cheeks' mean for a beard or a goatee.
OPEN_SHARE = 0.7
#: Stubble: every zone's middle less red (Lab a) than the cheeks by this much, and the moustache's
#: and chin's darker (measured: 10-13 on a shaved dark beard, at most 4 somewhere on bare faces).
STUBBLE_RED, STUBBLE_DARK = 6.0, 8.0
#: Sideburns: share of hair in the band before each ear.
SIDEBURN_SHARE = 0.45
#: A hair region grows into pixels with this share of the texture and darkness (its thinner edge).
WEAK = 0.6
#: How far below the chin a beard is followed, in eye distances, while its colour stays within
#: SAME_HAIR of the hair's inside the face (Lab distance of a and b alone: a beard is much darker
#: where it hangs in its own shade, a grey shirt or the neck's skin has another hue).
BELOW_CHIN, SAME_HAIR = 1.0, 10.0
#: An outline's points: one per this many eye distances of its length, within OUTLINE_POINTS.
OUTLINE_STEP, OUTLINE_POINTS = 0.12, (12, 32)


@dataclass(frozen=True, slots=True)
class FacialHair:
    """Facial hair found in the work frame: each kind's closed outline, the hair's colour, its density."""

    parts: Mapping[str, tuple[Point, ...]] = field(default_factory=lambda: MappingProxyType({}))
    colour: str = "#000000"
    density: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))


def polygon_mask(shape: tuple[int, ...], points: Sequence[Point]) -> np.ndarray:
    mask = np.zeros(shape[:2], np.uint8)
    cv2.fillPoly(mask, [np.round(np.asarray(points, float)).astype(np.int32)], 1)
    return mask


def _lerp(a: Point, b: Point, t: float, down: float = 0.0) -> Point:
    """The point ``t`` of the way from ``a`` to ``b``, moved ``down`` pixels."""
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t + down)


def texture(lightness: np.ndarray, sigma: float = 1.2) -> np.ndarray:
    """Root of the structure tensor's smaller eigenvalue: high on speckle, near zero on a lone edge."""
    soft = cv2.GaussianBlur(lightness, (0, 0), 0.5)
    gx = cv2.Sobel(soft, cv2.CV_32F, 1, 0, ksize=3) / 8.0
    gy = cv2.Sobel(soft, cv2.CV_32F, 0, 1, ksize=3) / 8.0
    xx, yy, xy = (cv2.GaussianBlur(g, (0, 0), sigma) for g in (gx * gx, gy * gy, gx * gy))
    half = (xx + yy) / 2.0
    return np.sqrt(np.maximum(half - np.sqrt(np.maximum(half * half - (xx * yy - xy * xy), 0.0)), 0.0))


def cheek_reference(regions: Regions, lab: np.ndarray) -> np.ndarray:
    """Per column, the cheeks' lightness: the right cheek's, the left's, and a straight run between."""
    patches = cheek_patches(regions.points)
    xs = [p[0] for p in patches]
    values = []
    for patch in patches:
        light = patch_pixels(lab[..., :1], [patch])[:, 0]
        lo, hi = np.percentile(light, [15, 90])
        values.append(float(np.median(light[(light >= lo) & (light <= hi)])))
    x = np.arange(lab.shape[1], dtype=np.float32)
    t = np.clip((x - xs[0]) / max(xs[1] - xs[0], 1e-6), -0.3, 1.3)
    return (values[0] + (values[1] - values[0]) * t)[None, :]


def _zones(regions: Regions) -> dict[str, np.ndarray]:
    """The masks each kind is looked for in (lips and the mouth left out), and the beard's reach."""
    p, shape, u = regions.points, regions.image.shape, WORK_EYES
    width = p["8.3"][0] - p["8.4"][0]
    nose, chin = p["9.15"], p["2.1"]
    lips = polygon_mask(shape, [p[n] for n in ("8.4", "8.9", "8.1", "8.10", "8.3", "8.2")])
    lips = cv2.dilate(lips, np.ones((3, 3), np.uint8), iterations=max(1, round(0.05 * u)))
    top = nose[1] + 0.25 * (p["8.1"][1] - nose[1])
    low = chin[1] - 0.12 * u
    zones = {
        "moustache": polygon_mask(shape, [(p["8.4"][0] - 0.05 * width, p["8.4"][1]), (p["8.4"][0] + 0.05 * width, top),
                                          (p["8.3"][0] - 0.05 * width, top), (p["8.3"][0] + 0.05 * width, p["8.3"][1]),
                                          p["8.10"], p["8.1"], p["8.9"]]),
        "goatee": polygon_mask(shape, [p["8.4"], p["8.2"], p["8.3"], (p["8.3"][0] - 0.1 * width, low),
                                       (p["8.4"][0] + 0.1 * width, low)]),
    }
    for side, cheek, jaw, corner, s in (("right", "10.10", "2.14", "8.4", -1), ("left", "10.9", "2.13", "8.3", 1)):
        edge = _lerp(p[cheek], p[jaw], (nose[1] - p[cheek][1]) / max(p[jaw][1] - p[cheek][1], 1e-6))
        zones[side] = polygon_mask(shape, [
            (edge[0] - s * 0.12 * u, edge[1]), (p[corner][0] + s * 0.12 * width, nose[1] + 0.1 * u),
            (p[corner][0] + s * 0.08 * width, low), (chin[0] + s * 0.3 * width, low + 0.02 * u),
            _lerp(chin, p[jaw], 0.55), (p[jaw][0] - s * 0.1 * u, p[jaw][1])])
    # The beard's reach: the lower face from the cheeks' outer edge, a little past the jaw and below the chin.
    out = 0.1 * u
    zones["reach"] = polygon_mask(shape, [
        (p["8.4"][0], nose[1]), _lerp(p["10.10"], p["2.14"], 0.2), (p["2.14"][0] - out, p["2.14"][1]),
        (p["2.14"][0] - out, p["2.14"][1] + 0.3 * u), _lerp(chin, p["2.14"], 0.7, BELOW_CHIN * u),
        _lerp(chin, p["2.13"], 0.7, BELOW_CHIN * u), (p["2.13"][0] + out, p["2.13"][1] + 0.3 * u),
        (p["2.13"][0] + out, p["2.13"][1]), _lerp(p["10.9"], p["2.13"], 0.2), (p["8.3"][0], nose[1])])
    keep = (1 - lips) & regions.valid
    return {k: m & keep for k, m in zones.items()}


def _hair_mask(regions: Regions, lab: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hair pixels (texture and darkness), weaker ones that may border them, and each pixel's
    darkness against its cheek."""
    light = lab[..., 0]
    tex = texture(light)
    patches = cheek_patches(regions.points)
    reference = max(min(float(np.median(patch_pixels(tex[..., None], [c]))) for c in patches), TEXTURE_FLOOR)
    dark = cheek_reference(regions, lab) - cv2.GaussianBlur(light, (0, 0), 1.0)
    strong = (tex > HAIR_TEXTURE * reference) & (dark > HAIR_DARK)
    weak = (tex > WEAK * HAIR_TEXTURE * reference) & (dark > WEAK * HAIR_DARK)
    return strong.astype(np.uint8), weak.astype(np.uint8), dark


def _share(mask: np.ndarray, zone: np.ndarray) -> float:
    count = int(zone.sum())
    return float((mask & zone).sum()) / count if count else 0.0


def detect_facial_hair(regions: Regions) -> FacialHair:
    """The facial hair the photo shows (``parts`` empty on a bare face)."""
    lab = cv2.cvtColor(regions.image, cv2.COLOR_BGR2LAB).astype(np.float32)
    zones = _zones(regions)
    hair, weak, dark = _hair_mask(regions, lab)
    shares = {k: _share(hair, zones[k]) for k in ("moustache", "goatee", "right", "left")}
    p = regions.points
    found: dict[str, np.ndarray] = {}
    density: dict[str, float] = {}
    closed = _region(hair, weak, regions, zones)
    lower = zones["right"] | zones["left"] | zones["goatee"] | zones["reach"]
    cheeks = (shares["right"] + shares["left"]) / 2.0
    if mouth_gap(p) > OPEN_MOUTH:
        beard = min(cheeks, shares["goatee"]) >= OPEN_SHARE
        goatee = shares["goatee"] >= OPEN_SHARE
    else:
        beard = cheeks >= CHEEKS_SHARE and shares["goatee"] >= BEARD_SHARE
        goatee = shares["goatee"] >= GOATEE_SHARE
    if beard:
        found["beard"] = _grown(closed & lower & (1 - zones["moustache"]), zones["goatee"])
        density["beard"] = float(np.mean([shares["right"], shares["left"], shares["goatee"]]))
    elif goatee:
        chin_reach = cv2.dilate(zones["goatee"], np.ones((3, 3), np.uint8), iterations=round(0.1 * WORK_EYES)) | (
            zones["reach"] & (np.abs(np.arange(hair.shape[1]) - p["2.1"][0]) < 0.4 * (p["8.3"][0] - p["8.4"][0]))[None, :])
        found["goatee"] = _grown(closed & chin_reach, zones["goatee"])
        density["goatee"] = shares["goatee"]
    calm = smile_lift(p) <= 0.05 and mouth_gap(p) <= 0.03
    if shares["moustache"] >= (MOUSTACHE_SHARE if found else LONE_MOUSTACHE) and (found or calm):
        around = cv2.dilate(zones["moustache"], np.ones((3, 3), np.uint8), iterations=max(1, round(0.04 * WORK_EYES)))
        found["moustache"] = _grown(closed & around, zones["moustache"])
        density["moustache"] = shares["moustache"]
    if not found:
        stubble = _stubble(lab, dark, zones, regions)
        if stubble is not None:
            found["stubble"], density["stubble"] = stubble
    sides = _sideburns(regions, hair) if found else None  # alone, hair before the ears is the head's
    if sides is not None:
        found["sideburns"], density["sideburns"] = sides
    parts = {k: outline(m) for k, m in found.items() if m.any()}
    parts = {k: v for k, v in parts.items() if v}
    if not parts:
        return FacialHair()
    own = np.zeros_like(hair)
    for k in parts:
        own |= found[k] if k == "stubble" else found[k] & hair
    chosen = own > 0
    light = lab[..., 0][chosen]
    colour = hex_colour(np.median(regions.image[chosen][light <= np.median(light)], axis=0)) if light.size else "#000000"
    return FacialHair(MappingProxyType(parts), colour,
                      MappingProxyType({k: round(min(max(density[k], 0.0), 1.0), 3) for k in parts}))


def _region(hair: np.ndarray, weak: np.ndarray, regions: Regions, zones: Mapping[str, np.ndarray]) -> np.ndarray:
    """Hair as regions: hairs a few pixels apart joined, grown into the weaker hair connected to
    them, and below the face only where the colour is the hair's own (not a shirt or the neck's shade)."""
    size = 2 * round(0.06 * WORK_EYES) + 1
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
    joined = cv2.morphologyEx(hair | (weak & cv2.dilate(hair, disc)), cv2.MORPH_CLOSE, disc) & regions.valid
    face = cv2.dilate(regions.face, np.ones((3, 3), np.uint8), iterations=2)
    inside = joined & face & hair
    if inside.sum() > 20:
        lab = cv2.cvtColor(regions.image, cv2.COLOR_BGR2LAB).astype(np.float32)
        own = np.median(lab[inside > 0], axis=0)
        diff = (cv2.GaussianBlur(lab, (0, 0), 1.5) - own) * np.array([0.0, 1.0, 1.0], np.float32)
        near = (np.linalg.norm(diff, axis=2) < SAME_HAIR).astype(np.uint8)
        joined &= face | near
    return cv2.morphologyEx(joined, cv2.MORPH_OPEN, disc)


def _grown(mask: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """The hair connected to the kind's own zone, holes filled (the mouth inside a beard)."""
    _count, labels = cv2.connectedComponents(mask, connectivity=8)
    keep = np.unique(labels[(seed > 0) & (mask > 0)])
    out = np.isin(labels, keep[keep > 0]).astype(np.uint8)
    contours, _ = cv2.findContours(out, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    filled = np.zeros_like(out)
    cv2.drawContours(filled, contours, -1, 1, -1)
    return filled


def _stubble(lab: np.ndarray, dark: np.ndarray, zones: Mapping[str, np.ndarray],
             regions: Regions) -> tuple[np.ndarray, float] | None:
    """Shaved hair: every zone of the lower face less red and darker than the cheeks, in its middle."""
    patches = cheek_patches(regions.points)
    red = float(np.median(patch_pixels(lab[..., 1:2], patches)))
    names = ("moustache", "goatee", "right", "left")
    drops = [red - float(np.median(lab[..., 1][zones[k] > 0])) for k in names if zones[k].any()]
    darks = [float(np.median(dark[zones[k] > 0])) for k in names if zones[k].any()]
    # Darker in the middle (moustache and chin): the cheeks beside them may be lit from the side.
    if len(drops) < len(names) or min(drops) < STUBBLE_RED or min(darks[:2]) < STUBBLE_DARK:
        return None
    area = zones["moustache"] | zones["goatee"] | zones["right"] | zones["left"]
    area = cv2.morphologyEx(area, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9)))
    return _grown(area, zones["goatee"]), float(min(1.0, min(drops) / (4 * STUBBLE_RED)))


def _sideburns(regions: Regions, hair: np.ndarray) -> tuple[np.ndarray, float] | None:
    """Short hair going on down in front of both ears: hair in a band beside the face from the eyes
    to the nose, while the head's hair stops above the mouth (long hair there is not a sideburn)."""
    p, u = regions.points, WORK_EYES
    grown = cv2.dilate(regions.hair, np.ones((3, 3), np.uint8), iterations=1)
    bands, shares = np.zeros_like(hair), []
    for cheek, jaw, s in (("10.10", "2.14", -1), ("10.9", "2.13", 1)):
        x, y0 = p[cheek]
        y1 = p["9.15"][1]
        band = polygon_mask(hair.shape, [(x - s * 0.05 * u, y0), (x + s * 0.22 * u, y0), (x + s * 0.2 * u, y1),
                                         (x - s * 0.05 * u, y1)]) & regions.valid
        long_hair = regions.hair[round(p[jaw][1]):round(p[jaw][1] + 0.3 * u)]
        side = slice(0, round(x)) if s < 0 else slice(round(x), None)
        if long_hair[:, side].sum() > 0.02 * u * u:
            return None
        shares.append(_share(grown, band))
        bands |= band & grown
    if min(shares) < SIDEBURN_SHARE:
        return None
    return bands, float(np.mean(shares))


def outline(mask: np.ndarray) -> tuple[Point, ...]:
    """A mask's largest region as a smooth closed outline (12-32 points), clockwise on screen
    from the point nearest the image's left; empty when the region is too small to draw."""
    soft = cv2.GaussianBlur(mask.astype(np.float32), (0, 0), 0.04 * WORK_EYES)
    contours, _ = cv2.findContours((soft > 0.5).astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return ()
    contour = max(contours, key=cv2.contourArea)[:, 0, :].astype(float)
    if cv2.contourArea(contour.astype(np.float32)) < 0.02 * WORK_EYES ** 2:
        return ()
    ring = np.vstack([contour, contour[:1]])
    lengths = np.r_[0.0, np.cumsum(np.hypot(*np.diff(ring, axis=0).T))]
    count = int(np.clip(round(lengths[-1] / (OUTLINE_STEP * WORK_EYES)), *OUTLINE_POINTS))
    at = np.linspace(0.0, lengths[-1], 4 * count, endpoint=False)
    dense = np.column_stack([np.interp(at, lengths, ring[:, 0]), np.interp(at, lengths, ring[:, 1])])
    kernel = np.ones(5) / 5.0  # a closed moving average: no pixel steps, same shape
    dense = np.column_stack([np.convolve(np.r_[dense[-2:, i], dense[:, i], dense[:2, i]], kernel, "valid") for i in (0, 1)])
    points = dense[:: 4]
    x, y = points[:, 0], points[:, 1]
    if float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) < 0:  # y down: positive is clockwise on screen
        points = points[::-1]
    points = np.roll(points, -int(np.argmin(points[:, 0])), axis=0)
    return tuple((round(float(a), 2), round(float(b), 2)) for a, b in points)

