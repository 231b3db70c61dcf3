"""The hair's own outline, traced from the person's silhouette: volume, spikes, curls, a bun,
long hair on the shoulders, a bald crown.

The 23 hair points of the model are a template's: an outline over the skull that every head
shares. Here the hair is what the photo shows, in the work frame:

* the **head** is the person above the ear lobes (hair, skin, a hat), with the hair region
  wherever it reaches below them (long hair beside the neck and on the shoulders), joined to
  the face (which is painted over the hair, so the outline's lower edge hides under it);
* its boundary is traced, smoothed a little (a pixel's noise is not a curl) and resampled by
  arc length, a point every :data:`SPACING` eye distances: as many points as the shape needs;
* on a **bald** head the crown is skin: the head's outline is the scalp, painted in the skin's
  colour, and only the hair the photo shows at the sides is hair.

Everything returned is in work pixels; ``portrait.extras`` takes it to the model's canvas.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..contracts import Point
from .segment import WORK_EYES, Regions

#: What covers the head above a line: the line's two ends and the cover's outline (a hat's brim and crown).
Cover = tuple[tuple[Point, Point], tuple[Point, ...]]

#: Distance between outline points, in eye distances.
SPACING = 0.09
#: Fewest and most points an outline gets.
FEWEST, MOST = 24, 160
#: Gaussian smoothing along the traced boundary, in eye distances.
SMOOTH = 0.035
#: Smallest patch of side hair (on a bald head) that is drawn, in squared eye distances.
SIDE_HAIR = 0.06
#: The envelope hair is looked for in: half its width and its height over the eyes (eye distances).
REACH, CROWN = 1.75, 2.4
#: The dome over a head the photo cuts: its height as a share of its half width.
DOME = 0.45
#: Half the neck's width under the chin (eye distances), where hair never is.
NECK = 0.45
#: How far the face is shrunk before it is joined to the head (eye distances), so the hair's
#: lower edge stays under the painted face.
UNDER_FACE = 0.1


#: Strands: how many are sought, their step and most steps (eye distances), the points each is
#: drawn through, and the least coherence of the hair's texture (0 none, 1 parallel lines) and
#: length (eye distances) a strand must have to be drawn.
STRANDS, STRAND_STEP, STRAND_STEPS, STRAND_POINTS = 7, 0.07, 12, 5
COHERENT, STRAND_LENGTH = 0.25, 0.45


@dataclass(frozen=True, slots=True)
class HairShape:
    """The traced head: its outline, on a bald head the side hair's outlines, and a few strands
    that follow the hair's direction (work pixels)."""

    outline: tuple[Point, ...]
    sides: tuple[tuple[Point, ...], ...]
    bald: bool
    strands: tuple[tuple[Point, ...], ...] = ()


def trace_hair(regions: Regions, *, bald: bool, cover: Cover | None = None) -> HairShape | None:
    """The head's outline (and side hair when ``bald``), or None when nothing usable was found.
    Under a ``cover`` (a hat) the head above its line is the cover's outline: what the photo
    shows there is cloth, and a badge or the backdrop it took in is no hair."""
    pts, u = regions.points, WORK_EYES
    joined = head_region(regions)
    if cover is not None:
        joined = _under(joined, cover)
    outline = ring(joined, _seed(pts))
    if outline is None:
        return None
    inner = cv2.erode(regions.face, np.ones((3, 3), np.uint8), iterations=max(1, round(UNDER_FACE * u)))
    sides: list[tuple[Point, ...]] = []
    if bald:
        side_hair = _clean(regions.hair & (1 - cv2.dilate(inner, np.ones((3, 3), np.uint8))), round(0.04 * u))
        count, labels, stats, _ = cv2.connectedComponentsWithStats(side_hair, connectivity=8)
        for k in np.argsort(-stats[1:, cv2.CC_STAT_AREA])[:2] + 1:
            if stats[k, cv2.CC_STAT_AREA] < SIDE_HAIR * u * u:
                continue
            # joined to the face, so the patch's inner edge hides under it like the outline's
            patch = _clean(((labels == k).astype(np.uint8) | inner), round(0.03 * u))
            traced = ring(patch, _seed(pts))
            if traced is not None:
                sides.append(traced)
        sides.sort(key=lambda o: float(np.mean([x for x, _ in o])))
    bare = cv2.dilate(regions.skin | regions.face, np.ones((3, 3), np.uint8), iterations=max(1, round(0.06 * u)))
    strands = () if bald else hair_strands(regions, joined & (1 - bare))
    return HairShape(outline, tuple(sides), bald, strands)


def head_region(regions: Regions) -> np.ndarray:
    """The head as drawn (uint8 0/1): the person above the ear lobes, long hair below them, the
    face shrunk under it, inside the envelope, cleaned, and continued past a photo's edge."""
    pts, u = regions.points, WORK_EYES
    lobes = max(pts["9.15"][1], min(pts["2.14"][1], pts["2.13"][1]) - 0.1 * u)
    head = regions.person.copy()
    head[round(lobes):, :] = 0
    hair = regions.hair.copy()
    hair[: round(pts["3.8"][1]), :] = 0  # above the eyes the person is the head already
    # under the chin is the neck, which shows between long hair's two sides
    chin_x, chin_y = pts["2.1"]
    hair[round(chin_y):, max(0, round(chin_x - NECK * u)):max(0, round(chin_x + NECK * u))] = 0
    inner = cv2.erode(regions.face, np.ones((3, 3), np.uint8), iterations=max(1, round(UNDER_FACE * u)))
    joined = ((head | hair) & _envelope(pts, head.shape) | inner) & regions.valid | inner
    return _clean(joined | _past_the_edge(joined, regions.valid, pts), round(0.06 * u))


def hair_strands(regions: Regions, hair: np.ndarray) -> tuple[tuple[Point, ...], ...]:
    """Lines along the hair's own direction (a fringe's fall, a sweep, a parting's spread), traced
    through the texture's orientation (the structure tensor: strands run across the grey level's
    gradient) from seeds spread over the crown, inside ``hair``; only where the texture is
    coherent enough to show a direction."""
    u = WORK_EYES
    grey = cv2.cvtColor(regions.image, cv2.COLOR_BGR2GRAY).astype(np.float32)
    gx, gy = cv2.Sobel(grey, cv2.CV_32F, 1, 0, ksize=3), cv2.Sobel(grey, cv2.CV_32F, 0, 1, ksize=3)
    sigma = 0.06 * u
    jxx, jyy, jxy = (cv2.GaussianBlur(a, (0, 0), sigma) for a in (gx * gx, gy * gy, gx * gy))
    # the strand's direction: the tensor's eigenvector of the smaller eigenvalue
    angle = 0.5 * np.arctan2(2 * jxy, jxx - jyy) + np.pi / 2
    root = np.sqrt((jxx - jyy) ** 2 + 4 * jxy ** 2)
    coherence = root / np.maximum(jxx + jyy, 1e-6)
    inside = cv2.erode(hair, np.ones((3, 3), np.uint8), iterations=max(1, round(0.08 * u)))
    pts = regions.points
    mid = np.mean([pts[n] for n in ("3.8", "3.12", "3.7", "3.11")], axis=0)
    centre = mid + (0.0, 0.4 * u)  # strands fall away from the crown, towards the face
    out = []
    for k in range(STRANDS):
        a = np.pi + np.pi * (k + 1) / (STRANDS + 1)
        seed = _deepest(inside, mid, np.array([np.cos(a), np.sin(a)]))
        if seed is None or coherence[round(seed[1]), round(seed[0])] < COHERENT:
            continue
        line = _follow(seed, angle, coherence, inside, centre, STRAND_STEP * u)
        if line is not None and _length(line) >= STRAND_LENGTH * u:
            out.append(_resampled(line, STRAND_POINTS))
    return tuple(out)


def _deepest(mask: np.ndarray, start: np.ndarray, direction: np.ndarray) -> np.ndarray | None:
    """The point a third of the way into the mask's stretch along a ray from ``start``: within the
    hair, near its outer edge, where a strand starts."""
    hits = []
    for step in range(1, round(3.0 * WORK_EYES)):
        p = start + direction * step
        x, y = round(p[0]), round(p[1])
        if not (0 <= y < mask.shape[0] and 0 <= x < mask.shape[1]):
            break
        if mask[y, x]:
            hits.append(step)
    if len(hits) < 0.2 * WORK_EYES:
        return None
    return start + direction * (hits[0] + (hits[-1] - hits[0]) / 4.0)


def _follow(seed: np.ndarray, angle: np.ndarray, coherence: np.ndarray, inside: np.ndarray, centre: np.ndarray,
            step: float) -> list[np.ndarray] | None:
    """Steps along the orientation field from ``seed``, heading away from the crown (towards
    ``centre``'s side), while the texture stays coherent and the line inside the hair."""
    line = [seed]
    heading = None
    for _ in range(STRAND_STEPS):
        x, y = round(line[-1][0]), round(line[-1][1])
        d = np.array([np.cos(angle[y, x]), np.sin(angle[y, x])])
        want = (centre - line[-1]) if heading is None else heading
        if float(d @ want) < 0:
            d = -d
        nxt = line[-1] + d * step
        nx, ny = round(nxt[0]), round(nxt[1])
        if not (0 <= ny < inside.shape[0] and 0 <= nx < inside.shape[1]) or not inside[ny, nx]:
            break
        if coherence[ny, nx] < COHERENT:
            break
        heading = d
        line.append(nxt)
    return line if len(line) >= 3 else None


def _length(line: list[np.ndarray]) -> float:
    return float(sum(np.hypot(*(b - a)) for a, b in zip(line, line[1:])))


def _resampled(line: list[np.ndarray], n: int) -> tuple[Point, ...]:
    arr = np.array(line)
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(arr, axis=0).T))])
    at = np.linspace(0.0, along[-1], n)
    return tuple((float(np.interp(t, along, arr[:, 0])), float(np.interp(t, along, arr[:, 1]))) for t in at)


def _envelope(pts: dict[str, Point], shape: tuple[int, ...]) -> np.ndarray:
    """Where a head's hair can be: an ellipse over the skull (:data:`REACH` eye distances each side
    of the face's middle, :data:`CROWN` above the eyes) and, below the eyes, a band as wide that long
    hair may fall in. A hand, a neighbour's hair or the background GrabCut took for the person
    lies outside it."""
    u = WORK_EYES
    mid_x = (pts["10.10"][0] + pts["10.9"][0]) / 2.0
    eye_y = (pts["3.8"][1] + pts["3.7"][1]) / 2.0
    rows, cols = np.mgrid[0:shape[0], 0:shape[1]].astype(float)
    skull = ((cols - mid_x) / (REACH * u)) ** 2 + ((rows - eye_y) / (CROWN * u)) ** 2 <= 1.0
    band = (rows >= eye_y) & (np.abs(cols - mid_x) <= REACH * u)
    return (skull | band).astype(np.uint8)


def _past_the_edge(head: np.ndarray, valid: np.ndarray, pts: dict[str, Point]) -> np.ndarray:
    """Where the head runs off the photo above the eyes, a dome over the cut (as wide as the cut,
    :data:`DOME` of that high): the photo does not show the crown, and a head drawn flat along
    the photo's edge is no head. Empty where the head stays inside the photo."""
    eye_y = (pts["3.8"][1] + pts["3.7"][1]) / 2.0
    outside = (valid == 0).astype(np.uint8)
    touching = cv2.dilate(head.astype(np.uint8), np.ones((3, 3), np.uint8)) & outside
    touching[round(eye_y):, :] = 0
    ys, xs = np.nonzero(touching)
    if len(xs) < 0.2 * WORK_EYES:
        return np.zeros_like(outside)
    half = (float(xs.max()) - float(xs.min())) / 2.0
    dome = np.zeros_like(outside)
    centre = (round((float(xs.max()) + float(xs.min())) / 2.0), round(float(np.median(ys))))
    cv2.ellipse(dome, centre, (max(1, round(half)), max(1, round(DOME * half))), 0, 0, 360, 1, -1)
    dome[round(eye_y):, :] = 0
    return dome & outside


def _under(head: np.ndarray, cover: Cover) -> np.ndarray:
    """``head`` with what lies above the cover's line replaced by the cover's own outline."""
    ((x0, y0), (x1, y1)), outline = cover
    slope = (y1 - y0) / max(x1 - x0, 1e-6)
    rows, cols = np.mgrid[0:head.shape[0], 0:head.shape[1]]
    above = rows < y0 + slope * (cols - x0)
    cloth = np.zeros_like(head)
    cv2.fillPoly(cloth, [np.round(np.asarray(outline)).astype(np.int32)], 1)
    return np.where(above, cloth, head).astype(np.uint8)


def _seed(pts: dict[str, Point]) -> tuple[int, int]:
    """A pixel surely inside the head: the nose's bridge."""
    return round(pts["9.3"][0]), round(pts["9.3"][1])


def _clean(mask: np.ndarray, radius: int) -> np.ndarray:
    """Closed and opened by a disc, then the threshold of a blur: round curls stay, pixel noise goes."""
    size = 2 * max(1, radius) + 1
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
    out = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, disc)
    out = cv2.morphologyEx(out, cv2.MORPH_OPEN, disc)
    blurred = cv2.GaussianBlur(out.astype(np.float32), (0, 0), max(1.0, radius / 2.0))
    return (blurred > 0.5).astype(np.uint8)


def ring(mask: np.ndarray, seed: tuple[int, int]) -> tuple[Point, ...] | None:
    """The outer boundary of the component at ``seed`` (holes filled), resampled by arc length,
    clockwise on screen from its lowest point on the image's left."""
    count, labels = cv2.connectedComponents(mask, connectivity=8)
    x, y = seed
    if not (0 <= y < mask.shape[0] and 0 <= x < mask.shape[1]) or labels[y, x] == 0:
        return None
    part = (labels == labels[y, x]).astype(np.uint8)
    contours, _ = cv2.findContours(part, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        return None
    c = max(contours, key=cv2.contourArea).reshape(-1, 2).astype(float)
    if len(c) < 8:
        return None
    c = _smoothed(c, SMOOTH * WORK_EYES)
    step = np.hypot(*np.diff(np.vstack([c, c[:1]]), axis=0).T)
    perimeter = float(step.sum())
    n = int(min(max(round(perimeter / (SPACING * WORK_EYES)), FEWEST), MOST))
    along = np.concatenate([[0.0], np.cumsum(step)])
    closed = np.vstack([c, c[:1]])
    at = np.linspace(0.0, perimeter, n, endpoint=False)
    xs, ys = np.interp(at, along, closed[:, 0]), np.interp(at, along, closed[:, 1])
    ring = np.stack([xs, ys], axis=1)
    # a clockwise ring on screen (y down) has a positive shoelace sum
    area = 0.5 * float(np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1]))
    if area < 0:
        ring = ring[::-1]
    start = int(np.argmax(ring[:, 1] - 0.5 * ring[:, 0]))  # low on the image's left
    ring = np.roll(ring, -start, axis=0)
    return tuple((float(px), float(py)) for px, py in ring)


def _smoothed(c: np.ndarray, sigma: float) -> np.ndarray:
    """A closed pixel chain convolved with a Gaussian along its length (``sigma`` in pixels)."""
    radius = max(1, round(3 * sigma))
    k = np.exp(-0.5 * (np.arange(-radius, radius + 1) / max(sigma, 1e-6)) ** 2)
    k /= k.sum()
    padded = np.vstack([c[-radius:], c, c[:radius]])
    return np.stack([np.convolve(padded[:, i], k, mode="valid") for i in range(2)], axis=1)
