"""The upper lid's fold: the crease a cartoonist draws over the eye, or the hood that droops over it.

A viewer knows a face by its eyes first, and what sets eyes apart beyond the lid's almond is the
skin over the lid: a crease part way up to the brow, a heavy hood lying on the lid, or a child's
smooth lid with nothing. The fold is a dark line (a valley of lightness, :func:`marks.valleys` at
the crease's width) running along the lid between the lid's own edge and the brow. The lid's edge
is a dark line too (lashes, the lid's shadow), so the fold must be a *second* line: at each column
the search starts above the lash line's valley, past the gap where the response falls away, and
stops under the brow's dark region. A Viterbi path through the columns (one row a step) follows one
line, and the fold is there when that line is strong over at least :data:`SPAN` of the eye's width.

The work frame is too coarse for this (48 px between the eyes puts the whole lid in 15 px), so the
search runs on the photo itself, warped into the work frame's pose at :data:`FINE` times its scale.
Glasses' rims lie across exactly this band and are the strongest dark lines there. Masking the traced
lenses' outlines does not do: on beard-glasses the top rim lies 0.1 eye distances above the traced
lens and the path ran along it. So behind glasses no fold is reported, and none under a hand on the
face (the brows' points are then guessed).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np

from ..contracts import Point
from .glasses import Glasses
from .marks import strongest_path, valleys
from .occlusion import hand_on_face
from .segment import WORK_EYES, Regions

#: The search's scale over the work frame's (144 px between the eyes).
FINE = 3.0
#: The fold's width (Hessian scale) and the lightness' smoothing before it, in eye distances.
SIGMA = 0.015
#: Columns across the eye, from this share of its width past the inner corner to this share past
#: the outer one (a hood reaches past the outer corner).
COLUMNS, FROM, TO = 40, 0.1, 1.1
#: Rows (fine pixels) the fold may climb or fall from one column to the next.
REACH = 2
#: The lid's own dark line is looked for this far (eye distances) either side of the landmarks' lid;
#: above it the fold starts where the response has fallen to this share of the lash line's.
LASH_BAND, GAP = 0.06, 0.4
#: The fold stays this far (eye distances) under the brow's dark region, and under this share of
#: the lid-to-brow distance.
UNDER_BROW, HIGHEST = 0.05, 0.75
#: A fold's valley response (scale-normalised, Lab lightness 0-255) along at least SPAN of the eye.
STRONG, SPAN = 10.0, 0.45
#: A fold lower than this share of the lid-to-brow distance over the outer third, or coming down
#: over the lid there by more than COVERED of its height in the middle, is a hood.
HOOD_HEIGHT, COVERED = 0.16, 0.5
#: Points per fold, inner to outer.
POINTS = 6

EYES = {"right": ("3.12", "3.2", "3.8", ("4.2", "4.4", "4.4a", "4.6")),
        "left": ("3.11", "3.1", "3.7", ("4.1", "4.3", "4.3a", "4.5"))}


@dataclass(frozen=True, slots=True)
class Fold:
    """One upper lid's fold in work-frame pixels, inner corner to outer."""

    points: tuple[Point, ...]
    kind: str  # "crease" (a line part way to the brow) or "hooded" (a fold lying low over the outer lid)
    #: Its height over the lid as a share of the lid-to-brow distance (median along it).
    height: float
    #: How far it comes down over the lid at the outer third: 0 parallel to the lid, 1 on the lid.
    cover: float
    #: The valley response along it (median) and the share of the eye's width it is strong over.
    strength: float
    span: float


@dataclass(frozen=True, slots=True)
class Lids:
    """The subject's right (image left) and left eye's folds; None where the lid shows none."""

    right: Fold | None
    left: Fold | None

    def found(self) -> dict[str, Fold]:
        return {side: fold for side, fold in (("right", self.right), ("left", self.left)) if fold is not None}


def detect_lids(regions: Regions, *, photo: np.ndarray | None = None, glasses: Glasses | None = None) -> Lids:
    """Each upper lid's fold. ``photo`` (the full photo ``regions.matrix`` maps from) gives the fine
    frame; without it the work frame is enlarged. Behind ``glasses`` (as detected) no fold is
    reported: their rims run through this very band."""
    if glasses is not None or hand_on_face(regions):
        return Lids(None, None)
    p = regions.points
    u = WORK_EYES * FINE
    x0 = min(p["3.8"][0], p["4.6"][0]) - 0.5 * WORK_EYES
    y0 = min(p[n][1] for n in ("4.2", "4.4", "4.4a", "4.6", "4.1", "4.3", "4.3a", "4.5")) - 0.3 * WORK_EYES
    x1 = max(p["3.7"][0], p["4.5"][0]) + 0.5 * WORK_EYES
    y1 = max(p["3.4"][1], p["3.3"][1]) + 0.3 * WORK_EYES
    size = (round((x1 - x0) * FINE), round((y1 - y0) * FINE))
    fine, valid = _fine(regions, photo, (x0, y0), size)
    light = cv2.cvtColor(fine, cv2.COLOR_BGR2LAB)[..., 0].astype(np.float32)
    response = valleys(light, SIGMA * u)
    response[valid == 0] = 0.0
    dark = cv2.GaussianBlur(light, (0, 0), 0.01 * u)

    def to_fine(q: Point) -> Point:
        return ((q[0] - x0) * FINE, (q[1] - y0) * FINE)

    def to_work(q: Point) -> Point:
        return (round(q[0] / FINE + x0, 2), round(q[1] / FINE + y0, 2))

    folds = []
    for inner, top, outer, brow in EYES.values():
        fold = _fold(response, dark, [to_fine(p[n]) for n in (inner, top, outer)], [to_fine(p[n]) for n in brow], u)
        folds.append(None if fold is None else replace(fold, points=tuple(to_work(q) for q in fold.points)))
    return Lids(*folds)


def both_eyes(lids: Lids, points: dict[str, Point]) -> Lids:
    """The folds to draw: where one eye's fold is found and the other's is not clear, the found one
    mirrored onto the other eye (about the eyes' midpoint, at that eye's own lid height). A fold
    found on one side is a shape the face has; a cartoon with a crease over one eye only reads as a
    wink, not as the person."""
    if (lids.right is None) == (lids.left is None):
        return lids
    found, lid, other = (lids.right, "3.2", "3.1") if lids.right is not None else (lids.left, "3.1", "3.2")
    mid = float(np.mean([points[n][0] for n in ("3.8", "3.12", "3.7", "3.11")]))
    drop = points[other][1] - points[lid][1]
    mirrored = replace(found, points=tuple((round(2 * mid - x, 2), round(y + drop, 2)) for x, y in found.points))
    return Lids(found, mirrored) if lids.right is not None else Lids(mirrored, found)


def _fine(regions: Regions, photo: np.ndarray | None, origin: Point, size: tuple[int, int]
          ) -> tuple[np.ndarray, np.ndarray]:
    """The eyes' band at FINE times the work frame's scale, from the photo when there is one."""
    shift = np.array([[FINE, 0.0, -FINE * origin[0]], [0.0, FINE, -FINE * origin[1]]])
    if photo is None:
        source, matrix = regions.image, shift
    else:
        source = photo if photo.ndim == 3 else cv2.cvtColor(photo, cv2.COLOR_GRAY2BGR)
        matrix = np.vstack([shift, [0.0, 0.0, 1.0]])[:2] @ np.vstack([regions.matrix, [0.0, 0.0, 1.0]])
    flags = cv2.INTER_AREA if abs(np.linalg.det(matrix[:, :2])) < 1.0 else cv2.INTER_CUBIC
    image = cv2.warpAffine(source, matrix, size, flags=flags, borderMode=cv2.BORDER_REPLICATE)
    valid = cv2.warpAffine(np.ones(source.shape[:2], np.uint8), matrix, size, flags=cv2.INTER_NEAREST)
    return image, valid


def _fold(response: np.ndarray, dark: np.ndarray, lid: list[Point], brow: list[Point], u: float) -> Fold | None:
    """One eye's fold in the fine frame (``lid``: inner corner, top, outer corner; ``brow``: its points)."""
    (ix, iy), (tx, ty), (ox, oy) = lid
    curve = np.polyfit([ix, tx, ox], [iy, ty, oy], 2)
    share = np.linspace(FROM, TO, COLUMNS)
    xs = ix + share * (ox - ix)
    lid_y = np.where(share <= 1.0, np.polyval(curve, xs), oy)
    bx, by = np.array([q[0] for q in brow]), np.array([q[1] for q in brow])
    order = np.argsort(bx)
    brow_y = np.interp(xs, bx[order], by[order])
    reach = lid_y - brow_y  # the lid-to-brow distance, per column
    if np.any(reach < 0.08 * u):
        return None
    step = 1.0
    rows = np.arange(-LASH_BAND * u, float(np.max(reach)) + step, step)  # pixels above the lid
    grid_x = np.broadcast_to(xs[:, None], (COLUMNS, rows.size)).astype(np.float32)
    grid_y = (lid_y[:, None] - rows[None, :]).astype(np.float32)
    values = cv2.remap(response, grid_x, grid_y, cv2.INTER_LINEAR, borderValue=0.0)
    shade = cv2.remap(dark, grid_x, grid_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    allowed = np.zeros_like(values, bool)
    for i in range(COLUMNS):
        low = _above_lash(values[i], rows, u)
        high = min(HIGHEST * reach[i], _brow_edge(shade[i], rows, reach[i]) - UNDER_BROW * u)
        allowed[i] = (rows > low) & (rows < high)
    score = np.where(allowed, values, 0.0)
    path = strongest_path(np.minimum(score, np.percentile(score[allowed], 98) if allowed.any() else 0.0), REACH)
    along = score[np.arange(COLUMNS), path]
    eye = share <= 1.0
    strong = along >= STRONG
    span = float(_longest(strong[eye]) / eye.sum())
    if span < SPAN:
        return None
    height = rows[path] / reach
    middle = float(np.median(height[(share > 0.35) & (share < 0.65)]))
    outer = float(np.median(height[(share > 0.67) & eye]))
    cover = float(np.clip(1.0 - outer / middle, 0.0, 1.0)) if middle > 0 else 0.0
    kind = "hooded" if outer < HOOD_HEIGHT or cover > COVERED else "crease"
    run = _run(strong)
    at = np.linspace(share[run[0]], share[run[1]], POINTS)
    fx, fy = xs, lid_y - rows[path]
    smooth = np.convolve(np.r_[fy[:1], fy, fy[-1:]], np.ones(3) / 3.0, "valid")
    points = tuple((float(np.interp(a, share, fx)), float(np.interp(a, share, smooth))) for a in at)
    return Fold(points, kind, round(float(np.median(height[eye])), 3), round(cover, 3),
                round(float(np.median(along[eye])), 2), round(span, 3))


def _above_lash(values: np.ndarray, rows: np.ndarray, u: float) -> float:
    """The height over which a fold may lie: past the lid's own dark line and the gap above it."""
    near = np.abs(rows) <= LASH_BAND * u
    lash = int(np.flatnonzero(near)[np.argmax(values[near])])
    peak = values[lash]
    for j in range(lash + 1, rows.size):
        if values[j] <= GAP * peak or (j + 1 < rows.size and values[j] < values[j + 1] and values[j] < values[j - 1]):
            return float(rows[j])
    return float(rows[-1])


def _brow_edge(shade: np.ndarray, rows: np.ndarray, reach: float) -> float:
    """The brow's dark region's lower edge: from half way up, the first row darker than half way
    from the lid's skin to the brow's darkest."""
    skin = float(np.median(shade[(rows > 0.1 * reach) & (rows < 0.45 * reach)]))
    brow = float(np.percentile(shade[(rows > 0.5 * reach) & (rows <= reach)], 10))
    if skin - brow < 8.0:
        return reach
    below = (rows >= 0.45 * reach) & (shade < (skin + brow) / 2.0)
    return float(rows[np.argmax(below)]) if below.any() else reach


def _run(flags: np.ndarray) -> tuple[int, int]:
    """The longest stretch of True in ``flags`` (gaps of one column bridged): first and last index."""
    bridged = flags.copy()
    bridged[1:-1] |= flags[:-2] & flags[2:]
    best, start, out = 0, None, (0, 0)
    for i, f in enumerate(np.r_[bridged, False]):
        if f and start is None:
            start = i
        elif not f and start is not None:
            if i - start > best:
                best, out = i - start, (start, i - 1)
            start = None
    return out


def _longest(flags: np.ndarray) -> int:
    first, last = _run(flags)
    return last - first + 1 if flags.any() else 0
