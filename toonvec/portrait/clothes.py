"""What the sitter wears under the chin: the neckline, a shirt between the lapels, a tie.

The built-in body is a plain top with a round neckline; a suit with a white shirt and a tie,
a V-neck or an open collar is what people are known by in a portrait. This reads the garment
layout from the work frame's rows under the chin, in the order a person sees it:

* the **neck**: the run of skin-coloured pixels round the chin's column, row by row; where it
  narrows under its width the garment begins at the neck's sides (the neckline), and skin
  that goes on down the middle is a V (an open collar or a V-neck);
* the **outer garment** (jacket, top): two colour clusters of the sides under the shoulders,
  so stripes and checks are one garment;
* an **inner layer**: pixels unlike both clusters and unlike the skin, joined to the neck's
  base: a shirt between the lapels, a T-shirt under an open shirt; it is a *collar* when it
  wraps the neck on both sides;
* a **tie**: a narrow band down the middle of the inner layer, shirt on both sides of it for
  at least :data:`TIE_LENGTH`, not skin (an open collar's V is skin, a placket is no shirt).

Everything is in work-frame pixels (``segment.WORK_EYES`` apart); the caller places it on the
model's body. None when the photo ends under the chin or too little of the torso shows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise

import cv2
import numpy as np

from ..contracts import Point
from .balance import Balance, is_grey, lab, palette_balance
from .segment import WORK_EYES, Regions

#: Least of the torso that must show: eye distances under the chin, and the share of the box
#: (1.2 eye distances either side of the chin, down to there) inside the photo.
TORSO_DEPTH, TORSO_SHOWN = 1.0, 0.7
#: The outer garment is read at the sides: this far from the chin's column (eye distances).
SIDES, SIDES_BELOW = (0.8, 1.4), 0.9
#: An inner layer differs from both of the outer garment's clusters by this much (Delta E, or
#: Delta L* in a grey photo) and covers at least this area (square eye distances).
INNER_DELTA, INNER_AREA = 20.0, 0.12
#: The inner layer is read this far either side of the chin's column (eye distances).
INNER_HALF = 0.75
#: A tie: the gap between the shirt's halves is this wide (eye distances), runs at least
#: TIE_LENGTH down and is at most TIE_SKIN skin.
TIE_WIDTH, TIE_LENGTH, TIE_SKIN = (0.07, 0.8), 0.35, 0.3
#: A V: skin going on down the middle at least this far under the neckline (eye distances).
V_DEPTH = 0.3
#: A high collar (turtle, stand, a suit's ring): the neck shows less than this under the chin.
HIGH = 0.12
#: Skin in shadow: its chroma between these shares of the face's, in the face's hue.
SHADOW = (0.35, 1.4)
#: The neck's width is read this far under the chin (eye distances).
NECK_TOP = 0.15


@dataclass(frozen=True, slots=True)
class Clothes:
    """The garment under the chin, in work-frame pixels.

    ``chin`` is 2.1, where the garment is placed from; ``neck`` the skin column's middle x, half width and the neckline's y (where the garment
    starts at the neck's sides); ``v`` the skin V under it (empty when none); ``shirt`` the
    inner layer's outline, ``collar`` its two points round the neck, ``tie`` the tie's outline.
    """

    kind: str
    colour: str
    chin: Point
    neck: tuple[float, float, float]
    v: tuple[Point, ...] = ()
    shirt: tuple[Point, ...] = ()
    shirt_colour: str | None = None
    collar: tuple[tuple[Point, ...], ...] = ()
    tie: tuple[Point, ...] = ()
    tie_colour: str | None = None

    @property
    def has_tie(self) -> bool:
        return bool(self.tie)


def detect_clothes(regions: Regions, *, photo: np.ndarray | None = None,
                   covered: Sequence[Sequence[Point]] = ()) -> Clothes | None:
    """The garment layout under the chin, or None when the torso is not in the photo.

    ``photo``: the image ``regions`` came from (the colours are white-balanced as the palette's);
    ``covered``: outlines in the work frame that hide the neck (a beard), left out of every mask.
    """
    u, pts = WORK_EYES, regions.points
    height, width = regions.image.shape[:2]
    cx, chin = pts["2.1"]
    shown = np.flatnonzero(regions.valid[:, min(width - 1, max(0, round(cx)))])
    bottom = float(shown.max()) + 1.0 if len(shown) else 0.0  # the photo's last row under the chin
    if bottom - chin < TORSO_DEPTH * u:
        return None
    box = _box(regions.valid, cx, chin + 0.2 * u, chin + TORSO_DEPTH * u + 0.6 * u, 1.2 * u)
    if box.size == 0 or box.mean() < TORSO_SHOWN:
        return None
    grey = is_grey(regions.image)
    lab_img = lab(cv2.GaussianBlur(regions.image, (0, 0), 1.0)).reshape(height, width, 3)
    if grey:
        lab_img[..., 1:] = 0.0
    usable = regions.valid > 0
    for outline in covered:
        hidden = np.zeros((height, width), np.uint8)
        cv2.fillPoly(hidden, [np.round(np.asarray(outline, float)).astype(np.int32)], 1)
        usable &= cv2.dilate(hidden, np.ones((5, 5), np.uint8)) == 0
    skin = _skin_like(lab_img, regions, grey) & usable
    neck = _neck(skin, pts)
    if neck is None:
        neck_x, half, neckline, v_rows = cx, 0.0, chin, {}
    else:
        neck_x, half, neckline, v_rows = neck
    rows = np.arange(height)[:, None]
    cols = np.arange(width)[None, :]
    garment = usable & ~skin & (regions.hair == 0)
    side = garment & (rows >= max(chin + SIDES_BELOW * u, bottom - 0.6 * u)) & (np.abs(cols - neck_x) >= SIDES[0] * u) & (
        np.abs(cols - neck_x) <= SIDES[1] * u)
    if (side & (regions.person > 0)).sum() >= 0.4 * side.sum():  # GrabCut leaves some tops out
        side &= regions.person > 0
    if side.sum() < 0.3 * u * u:
        return None
    centres = _clusters(lab_img[side])
    balance = palette_balance(regions, photo)
    colour = _colour(regions.image, balance, side & (_nearest(lab_img, centres) == 0))
    far = np.min([_delta(lab_img, c) for c in centres], axis=0) > INNER_DELTA
    # An inner layer is read only under a neck that shows: under a beard its lower fringe looked like one.
    inner = None if neck is None else _inner(garment & far, neck_x, neckline, u)
    v = _v_outline(v_rows, u)
    if neck is None:  # no skin under the chin: a turtle neck, or a beard or a deep shadow over a neckline
        kind = "round"  # not seen; the built-in's round neckline (a false high collar was worse than none)
    else:
        kind = "high" if neckline - chin < HIGH * u else ("v" if v else "round")
    if inner is None:
        return Clothes(kind, colour, (float(cx), float(chin)), (float(neck_x), float(half), float(neckline)), v)
    lateral = inner & (np.abs(cols - neck_x) >= 0.15 * u) & (rows <= neckline + 0.35 * u)
    shirt_lab = np.median(lab_img[lateral] if lateral.sum() > 8 else lab_img[inner], axis=0)
    shirt = inner & (_delta(lab_img, shirt_lab) < max(15.0, 0.5 * float(np.min([_delta(shirt_lab[None, None], c)
                                                                                  for c in centres]))))
    shirt_colour = _colour(regions.image, balance, shirt)
    tie_rows = _tie_rows(shirt, skin, usable, neck_x, u)
    if tie_rows:  # the knot: from under the collar (the neckline) down to where the band shows
        first = min(tie_rows)
        a, b = tie_rows[first]
        middle, knot = (a + b) / 2.0, 0.4 * (b - a + 1)
        tie_rows.update({y: (round(middle - knot), round(middle + knot)) for y in range(round(neckline), first)})
    tie = _band_outline(tie_rows) if tie_rows else ()
    tie_colour = None
    if tie:
        band = np.zeros((height, width), bool)
        for y, (x0, x1) in tie_rows.items():
            band[y, x0:x1 + 1] = True
        tie_colour = _colour(regions.image, balance, band & usable)
    spans = {y: r for y, r in _spans(shirt | _filled(tie_rows, shirt.shape), neck_x, u).items() if y >= neckline}
    wraps = _wraps(spans, neck_x, half, neckline, u)
    if tie or wraps:
        kind = "collar"
    collar = _collar(spans, neck_x, half, neckline, tie_rows, v_rows, u) if kind == "collar" else ()
    return Clothes(kind, colour, (float(cx), float(chin)), (float(neck_x), float(half), float(neckline)), v, _band_outline(spans), shirt_colour,
                   collar, tie, tie_colour)


def _box(mask: np.ndarray, cx: float, y0: float, y1: float, half: float) -> np.ndarray:
    x0 = max(0, round(cx - half))
    return mask[max(0, round(y0)):max(0, round(y1)), x0:max(x0, round(cx + half))]


def _skin_like(lab_img: np.ndarray, regions: Regions, grey: bool) -> np.ndarray:
    """Skin in the face's own colour, lighter or darker (a neck is in the chin's shadow)."""
    sample = lab_img[(regions.skin > 0) & (regions.face > 0)]
    if len(sample) < 20:
        return regions.skin > 0
    ref = np.median(sample, axis=0)
    spread = np.median(np.abs(sample - ref), axis=0) * 1.48 + 1.0
    light = lab_img[..., 0]
    if grey:
        near = (light > ref[0] - max(15.0, 3.0 * spread[0])) & (light < ref[0] + max(12.0, 2.5 * spread[0]))
    else:
        # Skin in shadow keeps its hue and loses chroma with lightness: along the face's (a*, b*)
        # direction, between SHADOW and LIT of its length, and little across it.
        tone = ref[1:]
        length = max(float(np.hypot(*tone)), 1e-6)
        along = (lab_img[..., 1] * tone[0] + lab_img[..., 2] * tone[1]) / length ** 2
        across = np.abs(lab_img[..., 1] * tone[1] - lab_img[..., 2] * tone[0]) / length
        near = ((along > SHADOW[0]) & (along < SHADOW[1]) & (across < max(4.0, 0.4 * length))
                & (light > ref[0] - 50.0) & (light < ref[0] + 15.0))
    return (cv2.morphologyEx(near.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8)) > 0) | (regions.skin > 0)


def _neck(skin: np.ndarray, pts: dict[str, Point]) -> tuple[float, float, float, dict[int, tuple[int, int]]] | None:
    """The neck's middle and half width (its skin's run just under the chin), the neckline (where
    the garment starts at the neck's sides) and the skin's runs down the middle under it (a V).

    The garment's top edge is read column by column across the neck: the first row where its
    skin ends. Round, V and high necklines are that edge's shapes."""
    u = WORK_EYES
    cx, chin = pts["2.1"]
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9))  # a chin's crease, a shadow's edge
    closed = cv2.morphologyEx(skin.astype(np.uint8), cv2.MORPH_CLOSE, disc) > 0
    y0 = round(chin + NECK_TOP * u)
    if y0 >= skin.shape[0]:
        return None
    run = _run(closed[y0], round(cx), round(0.25 * u))
    if run is None or run[1] - run[0] < 0.3 * u:
        return None
    a, b = run
    edge = []
    for x in range(a, b + 1):
        stops = np.flatnonzero(~closed[y0:, x])
        edge.append(y0 + (int(stops[0]) if len(stops) else skin.shape[0] - y0))
    edge_arr = np.asarray(edge, float)
    sides = max(1, round(0.2 * len(edge)))
    neckline = float(np.median(np.concatenate([edge_arr[:sides], edge_arr[-sides:]])))
    v_rows: dict[int, tuple[int, int]] = {}
    for y in range(round(neckline), int(edge_arr.max())):
        inside = np.flatnonzero(edge_arr > y)
        if len(inside):
            v_rows[y] = (a + int(inside[0]), a + int(inside[-1]))
    return (a + b) / 2.0, (b - a + 1) / 2.0, neckline, v_rows


def _run(row: np.ndarray, x: int, reach: int) -> tuple[int, int] | None:
    """The run of set pixels in ``row`` nearest column ``x`` (within ``reach``), gaps of 1 closed."""
    xs = np.flatnonzero(row[max(0, x - reach):x + reach + 1]) + max(0, x - reach)
    if len(xs) == 0:
        return None
    start = int(xs[np.argmin(np.abs(xs - x))])
    a = b = start
    while a - 1 >= 0 and (row[a - 1] or (a - 2 >= 0 and row[a - 2])):
        a -= 1
    while b + 1 < len(row) and (row[b + 1] or (b + 2 < len(row) and row[b + 2])):
        b += 1
    return a, b


def _clusters(values: np.ndarray) -> list[np.ndarray]:
    """One or two colour centres of the outer garment (a stripe, a check), largest first."""
    if len(values) < 20:
        return [np.median(values, axis=0)]
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.5)
    cv2.setRNGSeed(0)
    _, labels, centres = cv2.kmeans(values.astype(np.float32), 2, None, criteria, 3, cv2.KMEANS_PP_CENTERS)
    counts = np.bincount(labels.ravel(), minlength=2)
    order = np.argsort(-counts)
    if counts[order[1]] < 0.2 * len(values) or np.linalg.norm(centres[0] - centres[1]) < 10.0:
        return [np.median(values, axis=0)]
    return [np.median(values[labels.ravel() == i], axis=0) for i in order]


def _delta(lab_img: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.linalg.norm(lab_img - np.asarray(ref, float), axis=-1)


def _nearest(lab_img: np.ndarray, centres: list[np.ndarray]) -> np.ndarray:
    return np.argmin([_delta(lab_img, c) for c in centres], axis=0)


def _colour(image: np.ndarray, balance: Balance, mask: np.ndarray) -> str:
    """The balanced median colour of the pixels in ``mask``, as #rrggbb."""
    pixels = balance.apply(image[mask]) if mask.any() else np.zeros((1, 3))
    b, g, r = (round(min(max(float(v), 0.0), 255.0)) for v in np.median(pixels, axis=0))
    return f"#{r:02x}{g:02x}{b:02x}"


def _inner(candidate: np.ndarray, cx: float, neckline: float, u: float) -> np.ndarray | None:
    """The candidate pixels joined to the neck's base, between the lapels."""
    height, width = candidate.shape
    cols = np.arange(width)[None, :]
    rows = np.arange(height)[:, None]
    mask = candidate & (np.abs(cols - cx) <= INNER_HALF * u) & (rows >= neckline - 0.15 * u)
    mask = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    _, labels = cv2.connectedComponents(mask, connectivity=8)
    seed = (np.abs(cols - cx) <= 0.5 * u) & (rows >= neckline - 0.2 * u) & (rows <= neckline + 0.5 * u)
    keep = np.unique(labels[seed & (mask > 0)])
    keep = keep[keep > 0]
    inner = np.isin(labels, keep)
    return inner if inner.sum() >= INNER_AREA * u * u else None


def _tie_rows(shirt: np.ndarray, skin: np.ndarray, usable: np.ndarray, cx: float, u: float
              ) -> dict[int, tuple[int, int]]:
    """Rows where a band that is neither shirt nor skin parts the shirt's two halves at the middle."""
    lo, hi = TIE_WIDTH[0] * u, TIE_WIDTH[1] * u
    reach = round(0.6 * u)
    found: dict[int, tuple[int, int]] = {}
    x0 = max(0, round(cx) - reach)
    centre = cx
    for y in range(shirt.shape[0]):
        row = shirt[y, x0:round(cx) + reach + 1]
        runs = [(x0 + i, x0 + j) for i, j in _gaps(row) if lo <= j - i + 1 <= hi]
        if not runs:
            continue
        a, b = min(runs, key=lambda r: abs((r[0] + r[1]) / 2.0 - centre))
        if abs((a + b) / 2.0 - cx) > 0.45 * u:
            continue
        if skin[y, a:b + 1].mean() > TIE_SKIN or not usable[y, a:b + 1].all():
            continue
        found[y] = (a, b)
        centre = (a + b) / 2.0
    if not found:
        return {}
    ys = sorted(found)
    best, run = [ys[0]], [ys[0]]  # the longest run of rows, gaps of 2 rows closed
    for y in ys[1:]:
        run = run + [y] if y - run[-1] <= 3 else [y]
        if len(run) > len(best):
            best = run
    if best[-1] - best[0] < TIE_LENGTH * u:
        return {}
    return {y: found[y] for y in best}


def _gaps(row: np.ndarray) -> list[tuple[int, int]]:
    """Runs of unset pixels with set pixels on both sides (first, last index)."""
    on = np.flatnonzero(row)
    return [(int(p) + 1, int(q) - 1) for p, q in pairwise(on) if q - p > 1]


def _filled(rows: dict[int, tuple[int, int]], shape: tuple[int, ...]) -> np.ndarray:
    mask = np.zeros(shape[:2], bool)
    for y, (a, b) in rows.items():
        mask[y, a:b + 1] = True
    return mask


def _spans(mask: np.ndarray, cx: float, u: float) -> dict[int, tuple[int, int]]:
    """Each row's run of set pixels round the middle (followed down from the neck), within
    INNER_HALF of it: the shirt between the lapels, not a light patch beside them."""
    closed = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, np.ones((1, 5), np.uint8)) > 0
    out = {}
    lo, hi = round(cx - INNER_HALF * u), round(cx + INNER_HALF * u)
    x = round(cx)
    for y in range(mask.shape[0]):
        run = _run(closed[y], x, round(0.3 * u))
        if run is None or run[1] - run[0] < 2:
            continue
        a, b = max(run[0], lo), min(run[1], hi)
        if b > a:
            out[y] = (a, b)
            x = (a + b) // 2
    return out


def _wraps(spans: dict[int, tuple[int, int]], neck_x: float, half: float, neckline: float, u: float) -> bool:
    """The inner layer reaches both sides of the neck at the neckline: a collar round it."""
    if half <= 0:
        return False
    near = [s for y, s in spans.items() if neckline - 0.1 * u <= y <= neckline + 0.4 * u]
    return bool(near) and min(a for a, _ in near) <= neck_x - 0.8 * half and max(b for _, b in near) >= neck_x + 0.8 * half


def _band_outline(rows: dict[int, tuple[int, int]], samples: int = 7) -> tuple[Point, ...]:
    """A closed outline down the left edges and up the right edges of rows' spans."""
    if len(rows) < 3:
        return ()
    ys = sorted(rows)
    picks = [ys[round(i)] for i in np.linspace(0, len(ys) - 1, min(samples, len(ys)))]
    left = [(float(rows[y][0]), float(y)) for y in picks]
    right = [(float(rows[y][1] + 1), float(y)) for y in reversed(picks)]
    return tuple(left + right)


def _v_outline(rows: dict[int, tuple[int, int]], u: float) -> tuple[Point, ...]:
    if not rows or max(rows) - min(rows) < V_DEPTH * u:
        return ()
    return _band_outline(rows, 5)


def _collar(spans: dict[int, tuple[int, int]], neck_x: float, half: float, neckline: float,
            tie: dict[int, tuple[int, int]], v: dict[int, tuple[int, int]], u: float) -> tuple[tuple[Point, ...], ...]:
    """The collar's two points: from the neck's side at the neckline out to the shirt's edge and
    down to a tip beside the tie's knot (or the open collar's V)."""
    top = neckline - 0.12 * u
    near = [s for y, s in spans.items() if neckline <= y <= neckline + 0.25 * u]
    if not near:
        return ()
    outer_l = max(min(a for a, _ in near), neck_x - 1.3 * half)
    outer_r = min(max(b for _, b in near), neck_x + 1.3 * half)
    depth = neckline + 0.45 * u
    inner_l = inner_r = neck_x
    if tie:
        y = min(tie, key=lambda r: abs(r - depth))
        inner_l, inner_r = tie[y]
    elif v:
        bottom = max(v)
        depth = min(depth, bottom + 0.1 * u) if bottom > neckline + 0.2 * u else depth
        inner_l = inner_r = (v[min(v)][0] + v[min(v)][1]) / 2.0
    right = ((neck_x - half, top), (float(outer_l), neckline + 0.2 * u), (float(inner_l), depth))
    left = ((neck_x + half, top), (float(outer_r), neckline + 0.2 * u), (float(inner_r), depth))
    return (right, left)
