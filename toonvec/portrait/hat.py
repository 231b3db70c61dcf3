"""A hat or cap on the head: told from hair by its brim, its cloth and its colour.

The segmentation calls a cap "hair" as it does a fringe (both are the person and not skin over
the forehead). Three cues must agree before it is a hat, each one alone fires on some bare head:

* a **brim**: the forehead's skin ends, across the whole width between the brows' outer ends, on
  a straight line (a fringe's edge is ragged, a hairline curved); measured as the RMS distance of
  that edge from its fitted line and the share of columns within :data:`BRIM_NEAR` of it;
* **cloth**: the band over that line is smoother than the hair at the temples (hair is speckled
  with strands; felt, cotton or a cap's crown are not): the structure tensor's texture;
* **another colour** than the hair that shows at the temples under it (Lab distance).

With no hair at the temples there is nothing to compare the cap with: no hat is reported (a bald
head under a cap is drawn as hair). The hat is the drawn head above the brim line.
Everything is in work pixels; ``portrait.extras`` takes it to the canvas.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..contracts import Point
from .balance import palette_balance
from .colours import hex_colour
from .facial_hair import texture
from .segment import WORK_EYES, Regions
from .silhouette import head_region, ring

#: The brim: RMS of the skin's upper edge about its line, most (eye distances), and the least
#: share of columns within BRIM_NEAR of the line. Measured on the portrait set: Grace Hopper's
#: cap 0.036 / 0.89; the straightest fringe (the astronaut's) 0.057 / 0.72, every other head
#: 0.11 or more / 0.47 or less.
BRIM_RMS, BRIM_NEAR, BRIM_SHARE = 0.05, 0.05, 0.8
#: The band over the brim that is the hat's cloth: from and to this far above the line (eye distances).
BAND = (0.1, 0.4)
#: Cloth is smoother than the temples' hair by this factor at least (the cap 0.15; the straight
#: fringe 1.25, all heads 0.18-1.3).
SMOOTHER = 0.4
#: And farther from the temples' hair in colour than this (Lab, OpenCV's 0-255 scale; the cap 61).
OTHER_COLOUR = 25.0
#: The least hair at the temples that is compared (squared eye distances).
TEMPLE_HAIR = 0.15
#: The forehead's skin edge is looked for up to this far over the brows (eye distances), and a
#: run of this much non-skin ends it.
SEARCH, RUN = 1.5, 0.1
#: The hat's lower edge is drawn this far below the brim line (eye distances): the brim's own thickness.
BRIM_DEPTH = 0.04

#: The crown is opened by a disc of this radius (eye distances): a cap has no spikes.
OPEN = 0.15

BROWS = ("4.6", "4.4", "4.2", "4.1", "4.3", "4.5")


@dataclass(frozen=True, slots=True)
class Hat:
    """The hat's outline, its brim's two ends and its cloth's colour (work pixels, ``#rrggbb``)."""

    outline: tuple[Point, ...]
    brim: tuple[Point, Point]
    colour: str


@dataclass(frozen=True, slots=True)
class BrimMeasures:
    """What the detector measured (for the benchmark and the tests): the edge's RMS and share near
    its line, the band's texture over the temples', and their colour distance."""

    rms: float
    near: float
    smoother: float
    colour_distance: float

    @property
    def is_hat(self) -> bool:
        return (self.rms < BRIM_RMS and self.near >= BRIM_SHARE and self.smoother < SMOOTHER
                and self.colour_distance > OTHER_COLOUR)


def detect_hat(regions: Regions, *, photo: np.ndarray | None = None) -> Hat | None:
    """The hat the sitter wears, or None (a bare head, hair of any cut, or no way to tell)."""
    found = measure_brim(regions)
    if found is None:
        return None
    measures, line, band = found
    if not measures.is_hat:
        return None
    slope, offset = line
    height, width = regions.person.shape
    rows, cols = np.mgrid[0:height, 0:width]
    above = rows < slope * cols + offset + BRIM_DEPTH * WORK_EYES
    crown = head_region(regions) & above.astype(np.uint8)
    # a cap's crown is round: what sticks out of it (a badge's tip, a star of the flag behind) is not
    size = 2 * round(OPEN * WORK_EYES) + 1
    crown = cv2.morphologyEx(crown, cv2.MORPH_OPEN, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size)))
    xs = np.flatnonzero(band.any(axis=0))
    middle = float(xs.mean())
    seed = (round(middle), round(slope * middle + offset - 0.5 * (BAND[0] + BAND[1]) * WORK_EYES))
    outline = ring(crown, seed)
    if outline is None:
        return None
    ends = tuple((float(x), float(slope * x + offset)) for x in (float(xs.min()), float(xs.max())))
    colour = hex_colour(np.median(palette_balance(regions, photo).apply(regions.image)[band > 0], axis=0))
    return Hat(outline, (ends[0], ends[1]), colour)


def measure_brim(regions: Regions) -> tuple[BrimMeasures, tuple[float, float], np.ndarray] | None:
    """The three cues, the brim line (y = slope * x + offset) and the cloth's band; None when the
    forehead's edge or the temples' hair cannot be found."""
    pts, u = regions.points, WORK_EYES
    skin = cv2.morphologyEx(regions.skin | regions.face, cv2.MORPH_CLOSE, np.ones((5, 5), np.uint8))
    brows = np.array([pts[n] for n in BROWS])
    x0, x1 = round(pts["4.6"][0]), round(pts["4.5"][0])
    xs, ys = [], []
    for x in range(max(0, x0), min(skin.shape[1], x1 + 1)):
        y = _skin_top(skin, regions.valid, x, float(np.interp(x, brows[:, 0], brows[:, 1])) - 0.08 * u)
        if y is not None:
            xs.append(float(x))
            ys.append(float(y))
    if len(xs) < 0.8 * max(1, x1 - x0 + 1):
        return None
    slope, offset = np.polyfit(xs, ys, 1)
    residual = np.asarray(ys) - (slope * np.asarray(xs) + offset)
    rms = float(np.sqrt(np.mean(residual ** 2))) / u
    near = float(np.mean(np.abs(residual) < BRIM_NEAR * u))
    band = np.zeros(skin.shape, np.uint8)
    for x in xs:
        y = slope * x + offset
        band[max(0, round(y - BAND[1] * u)):max(0, round(y - BAND[0] * u)), round(x)] = 1
    band &= regions.person & regions.valid
    temples = _temple_hair(regions, float(slope * np.mean(xs) + offset))
    if band.sum() < 0.05 * u * u or temples.sum() < TEMPLE_HAIR * u * u:
        return None
    lab = cv2.cvtColor(regions.image, cv2.COLOR_BGR2LAB).astype(np.float32)
    speckle = texture(lab[..., 0])
    smoother = float(np.median(speckle[band > 0])) / max(float(np.median(speckle[temples > 0])), 1e-6)
    distance = float(np.linalg.norm(np.median(lab[band > 0], axis=0) - np.median(lab[temples > 0], axis=0)))
    return BrimMeasures(rms, near, smoother, distance), (float(slope), float(offset)), band


def _skin_top(skin: np.ndarray, valid: np.ndarray, x: int, start: float) -> int | None:
    """Going up column ``x`` from ``start``, the top of the forehead's skin: the last skin pixel
    before a run of :data:`RUN` eye distances of something else."""
    run, limit = 0, RUN * WORK_EYES
    for y in range(round(start), round(start - SEARCH * WORK_EYES), -1):
        if y < 0 or not valid[y, x]:
            return None
        if skin[y, x]:
            run = 0
            continue
        run += 1
        if run >= limit:
            return y + run - 1
    return None


def _temple_hair(regions: Regions, brim_y: float) -> np.ndarray:
    """The hair beside the face, up to half an eye distance out, from under the brim to below the eyes."""
    pts, u = regions.points, WORK_EYES
    eye_y = (pts["3.8"][1] + pts["3.7"][1]) / 2.0
    out = np.zeros(regions.hair.shape, np.uint8)
    top, bottom = max(0, round(brim_y + 0.15 * u)), round(eye_y + 0.4 * u)
    right, left = pts["10.10"][0], pts["10.9"][0]
    out[top:bottom, max(0, round(right - 0.5 * u)):max(0, round(right))] = 1
    out[top:bottom, max(0, round(left)):max(0, round(left + 0.5 * u))] = 1
    return out & regions.hair & regions.valid & (1 - regions.face)
