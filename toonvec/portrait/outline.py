"""The head's outline from the regions: hairline (11.x), the 23 hair points and the ears.

All in the work frame (eyes level, :data:`~toonvec.portrait.segment.WORK_EYES` apart):

* **Hairline**: from the eyes' midpoint along the directions the base model's 11.x points
  lie in, the first step past the landmark face where the skin ends (at hair, a cap or,
  on a bald head, the background).
* **Hair, outer edge** (hair.1-16, drawing order from the subject's right): 12 rays over
  the skull from a point above the eyes, each to the farthest pixel of the head (hair, skin
  or face, crossing gaps under :data:`GAP`), and on each side two rows down to the lowest
  hair beside the face, each to its outermost head pixel. Long hair reaches the shoulders,
  a bald head stays at the skin.
* **Hair, inner edge** (hair.17-23): made on the model's canvas, hidden under the face
  (``assemble.inner_hair``).
* **Ears**: the skin beyond the face contour between the eyes' and the nose's height; when
  hair covers it, the base model's ear, scaled.

When the head cannot be told from the background (rays that run out of the photo or the
crop, a head taller than :data:`TALLEST_HEAD`), the base model's hair is used, fitted to the
face, and a warning says so.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from ..contracts import Point
from ..geometry import fit_similarity
from .segment import WORK_EYES, Regions

HAIRLINE = ("11.2", "11.2a", "11.1", "11.3a", "11.3")
#: Largest gap (eye distances) a ray crosses inside the head (a parting, a highlight).
GAP = 0.12
#: Head top farther than this above the eyes (eye distances) means the background leaked in.
TALLEST_HEAD = 2.3
#: A ray that leaves the photo in the head within this many times the template head's reach is
#: a head the photo cuts; farther, background taken for the head.
CUT_REACH = 1.15
#: Share of hair pixels in the head's outline region below which the head is bald.
BALD_SHARE = 0.04
#: How far past the landmark face (eye distances) the hairline search starts: the brows' upper edge.
BROW_EDGE = 0.12
#: Shortest stretch of skin (eye distances) along a ray that counts as forehead, not a highlight.
SKIN_PATCH = 0.15
#: The hairline's middle reaches at most this much farther (relative to the base model) than its neighbours.
PEAK = 1.1
#: A bald crown's skin reaches at least this far above the eyes (eye distances; a skull's top
#: is about 1.9 above them, a hairline about 1.0).
BALD_SKULL = 1.6
#: The crown patch a bare scalp is looked for in: its centre's height over the brows and its half
#: height (eye distances); a bare scalp is within SCALP_HUE (Lab a, b) of the cheeks, SCALP_LIGHTNESS
#: of their lightness (Lab's 0-255 scale: a lit scalp is brighter), and smoother than SCALP_SMOOTH
#: times the skin's texture. Measured on the portrait set: the two bald men 8-11 and 1 apart in hue,
#: +47 and -24 in lightness, 0.42 and 1.2 in texture; every haired head is out on at least one.
CROWN_PATCH = (1.25, 0.25)
SCALP_HUE, SCALP_LIGHTNESS, SCALP_SMOOTH = 14.0, (-30.0, 60.0), 1.3
#: Face points the base model's hair is fitted on when the photo's hair is uncertain.
ANCHORS = ("3.8", "3.12", "3.7", "3.11", "4.6", "4.2", "4.1", "4.5", "10.10", "10.9", "2.1")


@dataclass(frozen=True, slots=True)
class Outline:
    """What the head's outline gives the model, in work pixels."""

    hairline: Mapping[str, Point]
    hair: tuple[Point, ...]  # hair.1-16, the outer edge
    ears: Mapping[str, Point]
    ear_offset: float
    bald: bool
    notes: tuple[str, ...]
    #: The head could not be told from the background: the hair is the base model's, fitted.
    uncertain: bool = False


def head_outline(regions: Regions, base: Mapping[str, Point], base_unit: float) -> Outline:
    """Hairline, hair and ears of the photo's head; ``base`` is the base model's points."""
    pts = regions.points
    u = WORK_EYES
    mid = np.mean([pts[n] for n in ("3.8", "3.12", "3.7", "3.11")], axis=0)
    head = (regions.hair | regions.skin | regions.face) & regions.person
    size = max(3, round(0.1 * u) | 1)
    head = cv2.morphologyEx(head, cv2.MORPH_CLOSE, np.ones((size, size), np.uint8))
    notes: list[str] = []
    hairline = _hairline(regions, mid, base, base_unit)
    fit = fit_similarity(np.array([base[n] for n in ANCHORS]), np.array([pts[n] for n in ANCHORS]))
    fitted = tuple(fit.apply(base[f"hair.{i}"]) for i in range(1, 17))
    hair, certain, cut = _hair(regions, head, mid, fitted)
    if cut and certain:
        notes.append("the head leaves the photo (the hair past its edge is guessed)")
    hair_share = float(regions.hair.sum()) / max(float(head[: round(mid[1])].sum()), 1.0)
    skull = mid[1] - min(y for _, y in hair[2:14])  # the head's top above the eyes
    bald = certain and (hair_share < BALD_SHARE or bare_scalp(regions))
    if bald and skull < BALD_SKULL * u:
        # Skin that ends this low is a forehead under hair the segmentation lost (dark hair on a
        # dark background), not a bald crown.
        bald, certain = False, False
    if not certain:
        notes.append("hair region uncertain (a default outline was fitted)")
        hair = fitted
    ears, offset, hidden = _ears(regions, mid, base, base_unit)
    if hidden:
        notes.append("ears hidden (drawn as the base model's)")
    return Outline(hairline, hair, ears, offset, bald, tuple(notes), not certain)


def bare_scalp(regions: Regions) -> bool:
    """Whether the crown is skin: a patch near the skull's top (where hair, if any, surely is) in the
    cheeks' hue, not much darker than them, and as smooth as skin (hair is speckled; a scalp's
    highlight is not). For a bald head the segmentation may still call a lit scalp hair."""
    from .facial_hair import texture
    from .segment import cheek_patches, patch_pixels

    pts, u = regions.points, WORK_EYES
    lab = cv2.cvtColor(regions.image, cv2.COLOR_BGR2LAB).astype(np.float32)
    brow = min(pts["4.4"][1], pts["4.3"][1])
    mid_x, half = (pts["10.10"][0] + pts["10.9"][0]) / 2.0, (pts["10.9"][0] - pts["10.10"][0]) / 2.0
    crown = np.zeros(regions.person.shape, np.uint8)
    cv2.ellipse(crown, (round(mid_x), round(brow - CROWN_PATCH[0] * u)), (round(0.5 * half), round(CROWN_PATCH[1] * u)),
                0, 0, 360, 1, -1)
    crown &= regions.person & regions.valid
    if crown.sum() < 0.05 * u * u or not regions.skin.any():
        return False
    skin = np.median(patch_pixels(lab, cheek_patches(pts)), axis=0)
    top = np.median(lab[crown > 0], axis=0)
    speckle = texture(lab[..., 0])
    smooth = float(np.median(speckle[crown > 0])) < SCALP_SMOOTH * float(np.median(speckle[regions.skin > 0]))
    hue = float(np.hypot(*(top[1:] - skin[1:])))
    lightness = float(top[0] - skin[0])
    return smooth and hue < SCALP_HUE and SCALP_LIGHTNESS[0] < lightness < SCALP_LIGHTNESS[1]


def _inside(mask: np.ndarray, p: np.ndarray) -> bool:
    x, y = int(round(p[0])), int(round(p[1]))
    return 0 <= y < mask.shape[0] and 0 <= x < mask.shape[1] and bool(mask[y, x])


def _hairline(regions: Regions, mid: np.ndarray, base: Mapping[str, Point], base_unit: float) -> dict[str, Point]:
    """Each 11.x point: along the base model's direction, the first non-skin step past the face."""
    base_mid = np.mean([base[n] for n in ("3.8", "3.12", "3.7", "3.11")], axis=0)
    # The skin ends where hair or the background begins: a highlight or shadow on the forehead
    # that is neither skin nor hair is no hairline.
    size = round(0.16 * WORK_EYES) | 1
    skin = cv2.morphologyEx(regions.skin | regions.face, cv2.MORPH_CLOSE, np.ones((size, size), np.uint8)) > 0
    beyond = ((regions.hair > 0) | (regions.person == 0)) & ~skin
    found_at: dict[str, float] = {}
    directions: dict[str, np.ndarray] = {}
    patch = SKIN_PATCH * WORK_EYES
    for name in HAIRLINE:
        v = (np.asarray(base[name]) - base_mid) * (WORK_EYES / base_unit)
        length = float(np.hypot(*v))
        direction = v / length
        # The end of the last stretch of skin (a patch of skin, not a highlight) before the ray
        # leaves the head: a shadowed temple read as hair is not yet the hairline.
        found, skin_run, left_face, first = None, 0, None, True
        for step in range(1, round(1.9 * length)):
            p = mid + direction * step
            if left_face is None:
                left_face = None if _inside(regions.face, p) else float(step)
                continue
            if step < left_face + BROW_EDGE * WORK_EYES:
                continue  # the brow's upper edge lies above its landmarks
            if not _inside(regions.person, p):
                break
            skin_run = 0 if _inside(beyond, p) else skin_run + 1
            first = first and skin_run > 0  # still on the forehead the ray left the face onto
            if first or skin_run >= patch:
                found = float(step)
        found_at[name] = min(max(found or 0.0, 0.6 * length), 1.9 * length) / length
        directions[name] = direction * length
    # Mirrored points meet halfway: a hairline is nearly symmetric, misread hair or skin is not.
    for a, b in (("11.2", "11.3"), ("11.2a", "11.3a")):
        found_at[a] = found_at[b] = (found_at[a] + found_at[b]) / 2.0
    # The middle no higher than its neighbours allow: a widow's peak is rare, a misread strand is not.
    found_at["11.1"] = min(found_at["11.1"], PEAK * found_at["11.2a"])
    return {name: (float(mid[0] + directions[name][0] * found_at[name]), float(mid[1] + directions[name][1] * found_at[name]))
            for name in HAIRLINE}


def _ray(head: np.ndarray, valid: np.ndarray, start: np.ndarray, direction: np.ndarray, reach: float
         ) -> tuple[float, str]:
    """Distance to the farthest head pixel along a ray (gaps under GAP crossed), and where it
    ended while still in the head: "frame" (off the work frame: taller than any head), "photo"
    (off the photo: the head leaves it), or "" (the head ended)."""
    gap = GAP * WORK_EYES
    last, missing = 0.0, 0.0
    for step in range(1, round(reach)):
        p = start + direction * step
        x, y = int(round(p[0])), int(round(p[1]))
        if not (0 <= y < head.shape[0] and 0 <= x < head.shape[1]):
            return last, "frame" if missing < gap else ""
        if not valid[y, x]:
            return last, "photo" if missing < gap else ""
        if head[y, x]:
            last, missing = float(step), 0.0
        else:
            missing += 1.0
            if missing > gap:
                break
    return last, ""


def _distance_to(ring: Sequence[Point], start: np.ndarray, direction: np.ndarray) -> float:
    """How far along a ray from ``start`` (inside ``ring``) the closed polygon ``ring`` is crossed
    last: the template head's reach in that direction."""
    best = 0.0
    closed = [*ring, ring[0]]
    for a, b in zip(closed, closed[1:]):
        e = np.subtract(b, a)
        det = direction[0] * -e[1] + e[0] * direction[1]
        if abs(det) < 1e-9:
            continue
        rel = np.subtract(a, start)
        t = (rel[0] * -e[1] + e[0] * rel[1]) / det
        s = (direction[0] * rel[1] - direction[1] * rel[0]) / det
        if t > 0 and 0 <= s <= 1:
            best = max(best, float(t))
    return best


def _row_extent(head: np.ndarray, y: float, x_from: float, side: int) -> float:
    """Outermost head pixel's x in row ``y``, walking outwards from ``x_from`` (side -1 left, +1 right)."""
    row = int(min(max(round(y), 0), head.shape[0] - 1))
    gap = GAP * WORK_EYES
    x, last, missing = float(x_from), float(x_from), 0.0
    while 0 <= x + side < head.shape[1]:
        x += side
        if head[row, int(x)]:
            last, missing = x, 0.0
        else:
            missing += 1
            if missing > gap:
                break
    return last


def _contour_x(pts: Mapping[str, Point], y: float, side: int) -> float:
    """The face contour's x at height ``y`` on one side (image left -1 / right +1); above the
    ear-height point it goes straight up, below the jaw's corner straight down (the line long hair
    hangs outside of: walking out from the chin's x, a row under the chin met the shirt first and
    stopped there, closing long hair under the chin like a hood)."""
    chain = ("10.10", "2.14") if side < 0 else ("10.9", "2.13")
    ys = [pts[n][1] for n in chain]
    xs = [pts[n][0] for n in chain]
    return float(np.interp(y, ys, xs))


def _hair(regions: Regions, head: np.ndarray, mid: np.ndarray, fitted: Sequence[Point]
          ) -> tuple[tuple[Point, ...], bool, bool]:
    """hair.1-16, whether they can be trusted, and whether the head leaves the photo. A ray that
    runs off the photo in the head before the template head ``fitted`` ends is a head the photo
    cuts: it reaches at least as far as the template's; one that runs off past
    :data:`CUT_REACH` times the template's, or off the work frame, is background taken for the head."""
    pts = regions.points
    u = WORK_EYES
    centre = mid - (0, 0.35 * u)
    directions = [np.array([math.cos(a), math.sin(a)]) for a in (math.pi + math.pi * k / 11.0 for k in range(12))]
    # hair.3 (image left, level) over the top to hair.14 (image right, level)
    rays = [_ray(head, regions.valid, centre, d, 3.0 * u) for d in directions]
    templates = [_distance_to(fitted, centre, d) for d in directions]
    # The template head, grown or shrunk to the rays that ended in the photo (a child's head is
    # larger for its eyes than the base model's).
    seen = [r / t for (r, off), t in zip(rays, templates) if not off and t > 0 and r > 0]
    grown = float(np.median(seen)) if seen else 1.0
    edge_hits, cut = 0, [False] * 12
    distances = []
    for k, ((distance, off), template) in enumerate(zip(rays, templates)):
        if off == "photo" and distance <= CUT_REACH * grown * template:
            distance, off, cut[k] = max(distance, grown * template), "", True
        distances.append(max(distance, 0.9 * u))
        edge_hits += bool(off)
    # One ray stopped short by a strand the segmentation missed is a notch, not the head's shape.
    steady = [distances[0]] + [float(np.median(distances[k - 1:k + 2])) for k in range(1, 11)] + [distances[11]]
    top = [(float(q[0]), float(q[1])) for q in (centre + d * r for d, r in zip(directions, steady))]
    # how tall the head is where the photo shows its top (a guessed top is no leak)
    head_top = centre[1] - min((p[1] for p, guessed in zip(top, cut) if not guessed), default=centre[1])
    certain = edge_hits <= 2 and head_top + 0.35 * u <= TALLEST_HEAD * u
    sides: dict[int, list[Point]] = {}
    hair_y, hair_x = np.nonzero(regions.hair)
    for side in (-1, 1):
        beside = (side * (hair_x - np.array([_contour_x(pts, y, side) for y in hair_y])) > 0) & (hair_y > centre[1])
        lowest = float(np.percentile(hair_y[beside], 98)) if beside.sum() > 0.02 * u * u else centre[1] + 0.3 * u
        bottom = min(max(lowest, centre[1] + 0.3 * u), regions.hair.shape[0] - 2.0)
        rows = (bottom, (bottom + centre[1]) / 2.0)
        sides[side] = [(_row_extent(head, y, _contour_x(pts, y, side), side), y) for y in rows]
    return tuple(sides[-1] + top + sides[1][::-1]), certain, any(cut)  # hair.1 .. hair.16


def _ears(regions: Regions, mid: np.ndarray, base: Mapping[str, Point], base_unit: float
          ) -> tuple[dict[str, Point], float, bool]:
    """Ear tops 10.1/10.2 and lobes 10.7/10.8, W_ear, and whether an ear was hidden."""
    pts = regions.points
    u = WORK_EYES
    skin = regions.skin & regions.person
    rows = np.arange(round(mid[1]), round(pts["9.15"][1]))
    scale = WORK_EYES / base_unit
    hidden = False
    ears: dict[str, Point] = {}
    offsets = []
    for side, top, lobe in ((-1, "10.2", "10.8"), (1, "10.1", "10.7")):
        widths = []
        for y in rows:
            x0 = _contour_x(pts, float(y), side)
            widths.append(abs(_row_extent(skin, float(y), x0, side) - x0))
        width = float(np.percentile(widths, 80)) if len(widths) else 0.0
        contour = _contour_x(pts, float(mid[1]), side)
        if width < 0.1 * u or width > 0.6 * u:
            hidden = True
            width = abs(base[top][0] - base["10.10" if side < 0 else "10.9"][0]) * scale
        lobe_y = float(mid[1] + 0.7 * u)
        ears[top] = (contour + side * width, float(mid[1] - 0.05 * u))
        ears[lobe] = (_contour_x(pts, lobe_y, side) - side * 0.04 * u, lobe_y)
        offsets.append(abs(contour - mid[0]) - 0.2 * u)
    return ears, float(np.mean(offsets)), hidden


def hair_points(points: Sequence[Point]) -> dict[str, Point]:
    """Points in drawing order as ``hair.1``, ``hair.2`` ..."""
    return {f"hair.{i + 1}": p for i, p in enumerate(points)}
