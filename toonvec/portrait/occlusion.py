"""What hides part of the face in a photo: sunglasses, a hat or hair over the brows, a hand. Each is a warning (the model is still built; the hidden features are guessed), worded
like the expression checks so ``--strict`` can refuse the photo for it.

The measures are shares of skin in places that are skin on a bare face, in the work frame's units
(:data:`~toonvec.portrait.segment.WORK_EYES`), so they do not depend on the photo's size.
"""

from __future__ import annotations

import cv2
import numpy as np

from .glasses import Glasses
from .segment import FACE_OUTLINE, WORK_EYES, Regions

#: Share of the band over the brows that is not skin, above which something covers the brows.
BROWS_COVERED = 0.7
#: Skin beside the head (eye distances squared), past the face's side by :data:`BESIDE`: a hand or an arm.
HAND_AREA, BESIDE = 0.3, 0.3

BROW_LINE = ("4.6", "4.4a", "4.4", "4.2", "4.1", "4.3", "4.3a", "4.5")


def occlusion_warnings(regions: Regions, glasses: Glasses | None = None) -> list[str]:
    """The ways the face is partly hidden, as warning texts."""
    out = []
    if glasses is not None and glasses.sunglasses:
        out.append("sunglasses (the eyes are hidden: the lids and pupils were guessed)")
    if brows_covered(regions):
        # The segmentation calls a cap's band hair as it does a fringe: the text names both.
        out.append("a hat or hair over the brows (the brows may be off)")
    if hand_on_face(regions):
        out.append("a hand on the face (the face's outline may be off)")
    return out


def brow_band(regions: Regions) -> np.ndarray:
    """A mask of the band just over the brows, 0.08-0.3 eye distances above the brow line."""
    u, p = WORK_EYES, regions.points
    line = np.asarray([p[n] for n in BROW_LINE])
    top = np.concatenate([line - (0, 0.3 * u), (line - (0, 0.08 * u))[::-1]])
    mask = np.zeros(regions.skin.shape, np.uint8)
    cv2.fillPoly(mask, [np.round(top * 4).astype(np.int32)], 1, cv2.LINE_8, 2)
    return mask & regions.valid


def brows_covered(regions: Regions) -> bool:
    """Whether the band over the brows is mostly not skin (a cap's brim, a fringe)."""
    band = brow_band(regions) > 0
    return bool(band.sum() >= 10 and (band & (regions.skin == 0)).sum() >= BROWS_COVERED * band.sum())


def skin_beside(regions: Regions) -> float:
    """Skin beside the head (eye distances squared): past the face's sides by :data:`BESIDE` in the
    rows above the eyes and below the nose (the ears lie between), down to the chin."""
    u, p = WORK_EYES, regions.points
    face = np.zeros(regions.skin.shape, np.uint8)
    cv2.fillPoly(face, [np.round([p[n] for n in FACE_OUTLINE]).astype(np.int32)], 1)
    height, width = face.shape
    eye_y = (p["3.8"][1] + p["3.7"][1]) / 2.0
    rows = np.arange(max(0, round(eye_y - 1.4 * u)), min(height, round(p["2.1"][1])))
    rows = rows[(rows < eye_y - 0.1 * u) | (rows > p["9.15"][1] + 0.1 * u)]
    # Only skin joined to the face's own: another sitter's face beside the head is not a hand.
    _count, labels = cv2.connectedComponents(regions.skin & regions.person, connectivity=8)
    joined = np.isin(labels, np.unique(labels[(cv2.erode(face, np.ones((3, 3), np.uint8), iterations=2) > 0)
                                              & (labels > 0)])).astype(np.uint8)
    count = 0
    cols = np.arange(width)
    for y in rows:
        inside = np.flatnonzero(face[y])
        lo, hi = (inside[0], inside[-1]) if inside.size else (p["10.10"][0], p["10.9"][0])
        beside = (cols < lo - BESIDE * u) | (cols > hi + BESIDE * u)
        count += int(np.count_nonzero(joined[y] & beside))
    return count / (u * u)


def hand_on_face(regions: Regions) -> bool:
    return skin_beside(regions) > HAND_AREA
