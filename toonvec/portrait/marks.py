"""Age marks (the smile's folds, bags under the eyes, forehead lines) and the brows' dark region.

A fold or a line is a valley of lightness: across it the lightness' second derivative is
positive and large, along it small. The Hessian's larger eigenvalue at the mark's width
(:data:`SCALE`, scale-normalised) is that valley measure; where the eigenvalues are alike (a
spot, a pore, a speckle of hair) it is damped by the smaller one. Each mark is looked for
along the curve it takes on a face: the search steps along the curve and, at each step, takes
the strongest valley across it within a band; the mark is there when the valleys are strong
(:data:`STRONG`, in lightness units, the same on any photo since the work frame has one size),
run through most of the curve (:data:`LONG`) and line up (no jumps across the band). A young
face's skin has no such valleys, so it gets no marks. Everything is in work pixels.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType

import cv2
import numpy as np

from ..contracts import Point
from .checks import glasses_suspected
from .facial_hair import FacialHair, detect_facial_hair, outline, polygon_mask
from .segment import WORK_EYES, Regions

#: The Hessian's scale (work pixels) for folds and bags, and for the thinner forehead lines.
SCALE, LINE_SCALE = 2.0, 1.2
#: A valley this strong (scale-normalised second derivative, Lab lightness 0-255) is a mark's...
STRONG = {"fold": 20.0, "bag": 25.0, "forehead": 4.5}
#: ...on ON of the steps of a stretch LONG of its curve; the trace moves at most JUMP pixels
#: across the curve a step.
LONG, ON, JUMP = 0.7, 0.75, 1.0
#: Behind glasses a valley under the eye this strong is the frame's rim, not a bag (measured: 65 on
#: a rim, 31-36 on grace_hopper's bags seen through her lenses).
RIM = 50.0
#: Forehead lines: at most this many, at least this far apart (eye distances).
FOREHEAD_LINES, LINE_GAP = 3, 0.12


@dataclass(frozen=True, slots=True)
class AgeMarks:
    """Age marks found in the work frame: name -> open polyline (3-5 points)."""

    strokes: Mapping[str, tuple[Point, ...]] = field(default_factory=lambda: MappingProxyType({}))
    strength: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))


def valleys(lightness: np.ndarray, sigma: float) -> np.ndarray:
    """Dark-line strength per pixel: the Hessian's larger eigenvalue less the smaller one's size."""
    soft = cv2.GaussianBlur(lightness, (0, 0), sigma)
    xx = cv2.Sobel(soft, cv2.CV_32F, 2, 0, ksize=3)
    yy = cv2.Sobel(soft, cv2.CV_32F, 0, 2, ksize=3)
    xy = cv2.Sobel(soft, cv2.CV_32F, 1, 1, ksize=3) / 4.0
    half, root = (xx + yy) / 2.0, np.sqrt(((xx - yy) / 2.0) ** 2 + xy * xy)
    big, small = half + root, half - root
    return np.maximum(big - np.abs(small), 0.0) * sigma * sigma


def _resample(points: np.ndarray, count: int) -> np.ndarray:
    lengths = np.r_[0.0, np.cumsum(np.hypot(*np.diff(points, axis=0).T))]
    at = np.linspace(0.0, lengths[-1], count)
    return np.column_stack([np.interp(at, lengths, points[:, 0]), np.interp(at, lengths, points[:, 1])])


def trace(response: np.ndarray, guide: Sequence[Point], band: float,
          allowed: np.ndarray | None = None) -> tuple[tuple[Point, ...], float]:
    """The valley along ``guide`` (searched ``band`` pixels either side): its 5-point polyline and
    its strength: the response met on :data:`ON` of the strongest stretch of :data:`LONG` of the guide."""
    guide_a = np.asarray(guide, float)
    path = _resample(guide_a, max(8, int(np.sum(np.hypot(*np.diff(guide_a, axis=0).T)) / 2)))
    tangent = np.gradient(path, axis=0)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]]) / np.maximum(np.hypot(*tangent.T), 1e-6)[:, None]
    offsets = np.arange(-band, band + 0.5, 1.0)
    h, w = response.shape
    xy = path[:, None, :] + offsets[None, :, None] * normal[:, None, :]  # (steps, offsets, 2)
    inside = (xy[..., 0] >= 0) & (xy[..., 0] <= w - 1) & (xy[..., 1] >= 0) & (xy[..., 1] <= h - 1)
    ix, iy = np.round(xy[..., 0]).clip(0, w - 1).astype(int), np.round(xy[..., 1]).clip(0, h - 1).astype(int)
    values = np.where(inside, response[iy, ix], 0.0)
    if allowed is not None:
        values = np.where(allowed[iy, ix] > 0, values, 0.0)
    steps = np.arange(len(path))
    chosen = _smoothest(np.minimum(values, np.percentile(values, 95)))
    along = values[steps, chosen]
    span = max(2, int(np.ceil(LONG * len(path))))
    weakest = np.array([np.percentile(along[i:i + span], 100 * (1 - ON)) for i in range(len(path) - span + 1)])
    start = int(np.argmax(weakest))
    run = xy[steps, chosen][start:start + span]
    smooth = np.column_stack([np.convolve(np.r_[c[:1], c, c[-1:]], np.ones(3) / 3, "valid") for c in run.T])
    stroke = _resample(smooth, 5)
    return tuple((round(float(x), 2), round(float(y), 2)) for x, y in stroke), float(weakest[start])


def _smoothest(values: np.ndarray) -> np.ndarray:
    """The offset at each step of the strongest path across ``values`` (steps x offsets) that moves
    at most :data:`JUMP` offsets a step, each offset moved costing a little, so the trace follows
    one valley, not the strongest pixel of each step."""
    return strongest_path(values, int(JUMP), 0.25 * float(values.max(initial=1.0)) / max(len(values), 1))


def strongest_path(values: np.ndarray, reach: int, step_cost: float = 0.0) -> np.ndarray:
    """The offset at each step (row) of the path across ``values`` (steps x offsets) with the
    greatest sum, moving at most ``reach`` offsets a step, each offset moved costing ``step_cost``
    (Viterbi): one line through a band, not the strongest pixel of each step."""
    count, width = values.shape
    score = values[0].copy()
    back = np.zeros((count, width), int)
    for i in range(1, count):
        shifted = np.full((2 * reach + 1, width), -np.inf)
        for j, d in enumerate(range(-reach, reach + 1)):
            lo, hi = max(0, d), min(width, width + d)
            shifted[j, lo:hi] = score[lo - d:hi - d] - abs(d) * step_cost
        pick = np.argmax(shifted, axis=0)
        back[i] = np.arange(width) - (pick - reach)
        score = shifted[pick, np.arange(width)] + values[i]
    out = np.zeros(count, int)
    out[-1] = int(np.argmax(score))
    for i in range(count - 1, 0, -1):
        out[i - 1] = back[i, out[i]]
    return out


def detect_age_marks(regions: Regions, *, facial: FacialHair | None = None, glasses: bool | None = None) -> AgeMarks:
    """The smile's folds, the bags under the eyes and the forehead lines the photo shows.

    ``facial`` (the facial hair found) and ``glasses`` (whether glasses were found) are detected
    here when not given; a caller that has them already passes them instead of detecting twice."""
    p, u = regions.points, WORK_EYES
    light = cv2.cvtColor(regions.image, cv2.COLOR_BGR2LAB)[..., 0].astype(np.float32)
    broad = valleys(light, SCALE)
    skin = regions.skin & regions.valid
    hair = np.zeros_like(skin)  # a fold under a beard or a moustache's edge is not a mark
    for kind, part in (facial if facial is not None else detect_facial_hair(regions)).parts.items():
        if kind in ("beard", "moustache", "goatee"):  # stubble and sideburns hide no fold
            hair |= polygon_mask(hair.shape, part)
    bare = (1 - cv2.dilate(hair, np.ones((3, 3), np.uint8), iterations=2)) & regions.valid
    strokes: dict[str, tuple[Point, ...]] = {}
    strength: dict[str, float] = {}

    def keep(name: str, found: tuple[tuple[Point, ...], float], strong: float, most: float = np.inf) -> None:
        if strong <= found[1] <= most:
            strokes[name], strength[name] = found[0], round(found[1], 2)

    for side, wing, corner, s in (("right", "9.2", "8.4", -1), ("left", "9.1", "8.3", 1)):
        top = (p[wing][0] + s * 0.06 * u, p[wing][1] + 0.02 * u)
        end = (p[corner][0] + s * 0.14 * u, p[corner][1] + 0.12 * u)
        bow = ((top[0] + end[0]) / 2 + s * 0.06 * u, (top[1] + end[1]) / 2)
        keep(f"fold-{side}", trace(broad, [top, bow, end], 0.12 * u, bare), STRONG["fold"])
    worn = glasses_suspected(regions) if glasses is None else glasses
    rim = RIM if worn else np.inf
    for side, outer, inner, lid in (("right", "3.8", "3.12", "3.4"), ("left", "3.7", "3.11", "3.3")):
        depth = p[lid][1] - (p[outer][1] + p[inner][1]) / 2.0
        guide = [(p[inner][0], p[inner][1] + 0.2 * u), (p[lid][0], p[lid][1] + 0.22 * u),
                 (p[outer][0], p[outer][1] + max(depth, 0.0) * 0.3 + 0.16 * u)]
        keep(f"bag-{side}", trace(broad, guide, 0.07 * u, skin & bare), STRONG["bag"], rim)
    for i, line in enumerate(_forehead(regions, light, skin)):
        strokes[f"forehead-{i + 1}"], strength[f"forehead-{i + 1}"] = line[0], round(line[1], 2)
    return AgeMarks(MappingProxyType(strokes), MappingProxyType(strength))


def _forehead(regions: Regions, light: np.ndarray, skin: np.ndarray) -> list[tuple[tuple[Point, ...], float]]:
    """Up to :data:`FOREHEAD_LINES` long horizontal valleys over the brows, on bare skin."""
    p, u = regions.points, WORK_EYES
    thin = valleys(light, LINE_SCALE)
    brow = min(p[n][1] for n in ("4.2", "4.4", "4.1", "4.3"))
    x0, x1 = p["4.4"][0], p["4.3"][0]
    found: list[tuple[tuple[Point, ...], float]] = []
    y = brow - 0.25 * u
    while y > brow - 1.2 * u and len(found) < FOREHEAD_LINES:
        row = [(x, y) for x in np.linspace(x0, x1, 5)]
        line = trace(thin, row, 0.05 * u, skin)
        if line[1] >= STRONG["forehead"] and abs(np.mean([q[1] for q in line[0]]) - y) < 0.05 * u:
            found.append(line)
            y = min(q[1] for q in line[0]) - LINE_GAP * u
        else:
            y -= 0.05 * u
    return sorted(found, key=lambda f: -np.mean([q[1] for q in f[0]]))


def brow_region(regions: Regions, side: str) -> tuple[Point, ...]:
    """The brow's dark region (for its thickness and arch): 12 points clockwise on screen from the
    leftmost, in work pixels; empty when the brow is not darker than the skin about it."""
    names = {"right": ("4.2", "4.4", "4.4a", "4.6"), "left": ("4.1", "4.3", "4.3a", "4.5")}
    if side not in names:
        raise ValueError(f"side must be 'right' or 'left', not {side!r}")
    p, u = regions.points, WORK_EYES
    top = [p[n] for n in names[side]]
    band = np.zeros(regions.image.shape[:2], np.uint8)
    above = [(x, y - 0.1 * u) for x, y in top]
    below = [(x, y + 0.16 * u) for x, y in reversed(top)]
    cv2.fillPoly(band, [np.round(above + below).astype(np.int32)], 1)
    band &= regions.valid
    light = cv2.GaussianBlur(cv2.cvtColor(regions.image, cv2.COLOR_BGR2LAB)[..., 0].astype(np.float32), (0, 0), 0.8)
    values = light[band > 0]
    if values.size < 10:
        return ()
    dark, bright = np.percentile(values, [10, 90])
    if bright - dark < 12:
        return ()
    brow = ((light < (dark + bright) / 2.0) & (band > 0)).astype(np.uint8)
    # A thin or light brow breaks into pieces along its length: join them along the brow.
    reach = max(3, round(0.3 * u)) | 1
    brow = cv2.morphologyEx(brow, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_RECT, (reach, 3))) & band
    ring = outline(brow)
    if len(ring) < 3:
        return ()
    return _even(ring, 12)


def _even(ring: Sequence[Point], count: int) -> tuple[Point, ...]:
    """A closed outline resampled to ``count`` points evenly along it, from the leftmost."""
    closed = np.vstack([np.asarray(ring, float), np.asarray(ring[:1], float)])
    lengths = np.r_[0.0, np.cumsum(np.hypot(*np.diff(closed, axis=0).T))]
    at = np.linspace(0.0, lengths[-1], count, endpoint=False)
    points = np.column_stack([np.interp(at, lengths, closed[:, 0]), np.interp(at, lengths, closed[:, 1])])
    points = np.roll(points, -int(np.argmin(points[:, 0])), axis=0)
    return tuple((round(float(x), 2), round(float(y), 2)) for x, y in points)
