"""The rig from the art's geometry: the face model's 72 points and parameters, found on load.

Where the geometry says it plainly, a point is measured: eye corners are the
eye white's leftmost and rightmost points, the lids where a vertical line
through the pupil crosses it, the pupil the centre of the pupil (or iris);
mouth corners are the mouth's extreme points, lips where the vertical line
through its middle crosses them (the inner lips from the mouth's inside, or
the lips' facing edges), the upper lip's peaks at the share of the width the
reference model has them; brow tips are the brow's ends and its points the
top edge at the reference's shares. Every other point (contour, ears, nose,
hair) is the reference model's point, placed by the similarity that best
maps its measured points onto the art's, then moved to the nearest point of
the art's own outline of that part. Parts that were not drawn keep the
placed reference points, so the transformer always has its 72 points.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from ..contracts import Op, Point, Recording
from ..draw.curves import Segment, flatten_cubic
from ..model.facemodel import (
    CONTOUR_POINTS,
    HAIR_POINTS,
    NOSE_POINTS,
    FaceModel,
    ModelParameters,
)
from .parts import Member

EYES = {  # part: (outer, upper, inner, lower, pupil); the left eye's outer corner is on the image's right
    "left-eye": ("3.7", "3.1", "3.11", "3.3", "3.5"),
    "right-eye": ("3.8", "3.2", "3.12", "3.4", "3.6"),
}
BROWS = {"left-eyebrow": ("4.1", "4.3", "4.3a", "4.5"), "right-eyebrow": ("4.2", "4.4", "4.4a", "4.6")}
SNAPPED = {"face": CONTOUR_POINTS, "hair": HAIR_POINTS, "nose": NOSE_POINTS,
           "left-ear": ("10.1", "10.7"), "right-ear": ("10.2", "10.8")}


def outline(recordings: Iterable[Recording], steps: int = 24) -> np.ndarray:
    """Every recording flattened into one (N, 2) array of polyline points, contours concatenated."""
    pts: list[np.ndarray] = []
    for rec in recordings:
        last = np.zeros(2)
        for op in rec:
            if op.op in (Op.MOVE_TO, Op.LINE_TO):
                last = np.asarray(op.points[0], dtype=float)
                pts.append(last[None])
            elif op.op is Op.CURVE_TO:
                pts.append(flatten_cubic(_segment(last, op.points), steps))
                last = np.asarray(op.points[2], dtype=float)
    return np.vstack(pts) if pts else np.zeros((0, 2))


def _segment(start: np.ndarray, points: Sequence[Point]) -> Segment:
    """A cubic from ``start`` through a ``curve_to``'s two handles and end."""
    return ((float(start[0]), float(start[1])), points[0], points[1], points[2])


def contours(rec: Recording, steps: int = 24) -> list[np.ndarray]:
    """Each contour of a recording as a closed polyline (for crossings)."""
    out: list[list[np.ndarray]] = []
    last = np.zeros(2)
    for op in rec:
        if op.op is Op.MOVE_TO:
            last = np.asarray(op.points[0], dtype=float)
            out.append([last[None]])
        elif op.op is Op.LINE_TO and out:
            last = np.asarray(op.points[0], dtype=float)
            out[-1].append(last[None])
        elif op.op is Op.CURVE_TO and out:
            out[-1].append(flatten_cubic(_segment(last, op.points), steps))
            last = np.asarray(op.points[2], dtype=float)
    return [np.vstack(c) for c in out]


def crossings(recordings: Iterable[Recording], x: float) -> list[float]:
    """Where the vertical line at ``x`` crosses the recordings' contours (closed), as y values."""
    ys: list[float] = []
    for rec in recordings:
        for poly in contours(rec):
            a, b = poly, np.roll(poly, -1, axis=0)
            hit = (a[:, 0] - x) * (b[:, 0] - x) <= 0
            hit &= a[:, 0] != b[:, 0]
            t = (x - a[hit, 0]) / (b[hit, 0] - a[hit, 0])
            ys.extend((a[hit, 1] + t * (b[hit, 1] - a[hit, 1])).tolist())
    return ys


def area(rec: Recording) -> float:
    """Unsigned area enclosed by a recording's contours (shoelace on the flattened polylines)."""
    total = 0.0
    for poly in contours(rec):
        x, y = poly[:, 0], poly[:, 1]
        total += abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))) / 2.0
    return total


def _extremes(points: np.ndarray) -> tuple[Point, Point]:
    """The leftmost and rightmost points (the middle of a flat end's extent)."""
    out = []
    for pick in (points[:, 0].min(), points[:, 0].max()):
        near = points[np.abs(points[:, 0] - pick) <= 1e-6 + 1e-3 * np.ptp(points[:, 0])]
        out.append((float(pick), float(near[:, 1].mean())))
    return out[0], out[1]


def _probe(recs: Sequence[Recording], x: float, fallback: tuple[float, float]) -> tuple[float, float]:
    """Top and bottom crossing at ``x`` (``fallback`` when the line misses)."""
    ys = crossings(recs, x)
    return (min(ys), max(ys)) if ys else fallback


def _centre(recs: Sequence[Recording]) -> Point:
    pts = outline(recs)
    return (float((pts[:, 0].min() + pts[:, 0].max()) / 2), float((pts[:, 1].min() + pts[:, 1].max()) / 2))


def _of(members: Sequence[Member], part: str, *roles: str) -> list[Recording]:
    return [m.shape.path for m in members if m.part == part and (not roles or m.role in roles)]


def eye_points(members: Sequence[Member], part: str) -> dict[str, Point]:
    """Corners, lid middles and pupil of one eye, from its white (else its largest shape)."""
    names = EYES[part]
    candidates = [m for m in members if m.part == part and m.role in ("white", "other")]
    if not candidates:
        return {}
    whites = [m.shape.path for m in candidates if m.role == "white"] or [max(candidates, key=lambda m: area(m.shape.path)).shape.path]
    pts = outline(whites)
    left, right = _extremes(pts)
    outer, inner = (right, left) if part == "left-eye" else (left, right)
    dark = _of(members, part, "pupil") or _of(members, part, "iris")
    centre = _centre(dark) if dark else ((left[0] + right[0]) / 2, (left[1] + right[1]) / 2)
    x = centre[0] if left[0] < centre[0] < right[0] else (left[0] + right[0]) / 2
    top, bottom = _probe(whites, x, (centre[1], centre[1]))
    return {names[0]: outer, names[1]: (x, top), names[2]: inner, names[3]: (x, bottom), names[4]: centre}


def mouth_points(members: Sequence[Member], reference: FaceModel) -> dict[str, Point]:
    """Corners, lip middles, upper-lip peaks and inner lips of the mouth (its neutral shape)."""
    mouth = [m for m in members if m.part == "mouth" and not m.role.startswith("viseme:")]
    if not mouth:
        visemes = [m for m in members if m.part == "mouth"]
        if not visemes:
            return {}
        mouth = [m for m in visemes if m.role == neutral_viseme(visemes)]
    recs = [m.shape.path for m in mouth]
    left, right = _extremes(outline(recs))
    mid = (left[0] + right[0]) / 2
    centre_y = (left[1] + right[1]) / 2
    top, bottom = _probe(recs, mid, (centre_y, centre_y))
    inside = [m.shape.path for m in mouth if m.role == "inside"]
    upper, lower = [m.shape.path for m in mouth if m.role == "upper-lip"], [m.shape.path for m in mouth if m.role == "lower-lip"]
    if inside:
        inner_top, inner_bottom = _probe(inside, mid, (centre_y, centre_y))
    elif upper and lower:
        inner_top, inner_bottom = _probe(upper, mid, (centre_y, centre_y))[1], _probe(lower, mid, (centre_y, centre_y))[0]
    else:
        inner_top = inner_bottom = (top + bottom) / 2
    r = reference.points
    width = right[0] - left[0]
    out = {"8.4": left, "8.3": right, "8.1": (mid, top), "8.2": (mid, bottom), "2.2": (mid, inner_top),
           "2.3": (mid, max(inner_bottom, inner_top))}
    for name in ("8.9", "8.10"):
        share = (r[name][0] - r["8.4"][0]) / max(r["8.3"][0] - r["8.4"][0], 1e-9)
        x = left[0] + share * width
        out[name] = (x, _probe(recs, x, (top, top))[0])
    return out


def brow_points(members: Sequence[Member], part: str, reference: FaceModel) -> dict[str, Point]:
    recs = _of(members, part)
    if not recs:
        return {}
    inner, middle, outer_mid, outer = BROWS[part]
    left, right = _extremes(outline(recs))
    tip_in, tip_out = (left, right) if part == "left-eyebrow" else (right, left)
    r = reference.points
    out = {inner: tip_in, outer: tip_out}
    for name in (middle, outer_mid):
        share = (r[name][0] - r[inner][0]) / (r[outer][0] - r[inner][0])
        x = tip_in[0] + share * (tip_out[0] - tip_in[0])
        out[name] = (x, _probe(recs, x, (tip_in[1], tip_in[1]))[0])
    return out


def neutral_viseme(visemes: Sequence[Member]) -> str:
    """The mouth shape drawn as the rest pose: ``Neutral`` (or ``X``, ``M``), else the flattest."""
    roles = {m.role for m in visemes}
    for name in ("viseme:neutral", "viseme:x", "viseme:m"):
        if name in roles:
            return name
    return min(roles, key=lambda role: viseme_measure([m for m in visemes if m.role == role])[0])


def viseme_measure(shapes: Sequence[Member]) -> tuple[float, float]:
    """(height over width, width) of a mouth shape's drawing."""
    pts = outline([m.shape.path for m in shapes])
    w, h = float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1]))
    return h / max(w, 1e-9), w


def similarity_fit(source: Mapping[str, Point], target: Mapping[str, Point]) -> tuple[float, np.ndarray]:
    """Scale and translation (no rotation) taking ``source`` points onto ``target`` ones, least squares."""
    names = [n for n in target if n in source]
    a = np.array([source[n] for n in names], dtype=float)
    b = np.array([target[n] for n in names], dtype=float)
    ca, cb = a.mean(0), b.mean(0)
    spread = float(((a - ca) ** 2).sum())
    scale = float(((a - ca) * (b - cb)).sum() / spread) if spread > 1e-9 else 1.0
    return scale, cb - scale * ca


def fitted_points(members: Sequence[Member], reference: FaceModel) -> tuple[dict[str, Point], float]:
    """All 72 points for the art (measured where drawn, placed reference points elsewhere) and the placing scale."""
    measured: dict[str, Point] = {}
    for part in EYES:
        measured.update(eye_points(members, part))
    measured.update(mouth_points(members, reference))
    for part in BROWS:
        measured.update(brow_points(members, part, reference))
    ref = reference.points
    if len(measured) >= 2:
        scale, shift = similarity_fit(ref, measured)
    else:  # no eye or mouth: the whole drawing stands for the reference's head
        drawn = outline([m.shape.path for m in members if m.part is not None])
        base = np.array([ref[n] for n in HAIR_POINTS + CONTOUR_POINTS])
        scale = float(np.ptp(drawn[:, 1]) / max(np.ptp(base[:, 1]), 1e-9))
        shift = (drawn.min(0) + drawn.max(0)) / 2 - scale * (base.min(0) + base.max(0)) / 2
    points = {n: (float(scale * x + shift[0]), float(scale * y + shift[1])) for n, (x, y) in ref.items()}
    points.update(measured)
    for part, names in SNAPPED.items():
        pts = outline(_of(members, part, "other") or _of(members, part))
        if len(pts):
            for n in names:
                d = ((pts - points[n]) ** 2).sum(1)
                points[n] = (float(pts[d.argmin(), 0]), float(pts[d.argmin(), 1]))
    return points, scale


def fitted_parameters(points: Mapping[str, Point], members: Sequence[Member], reference: FaceModel,
                      scale: float) -> ModelParameters:
    """The model side of the ratio principle, measured on the fitted points (as the calibration measures the image)."""
    p, r = points, reference.parameters
    eye_height = (math.dist(p["3.1"], p["3.3"]) + math.dist(p["3.2"], p["3.4"])) / 2
    mouth_point = ((p["8.3"][0] + p["8.4"][0]) / 2, (p["2.2"][1] + p["2.3"][1]) / 2)
    upper = mouth_point[1] - (p["8.9"][1] + p["8.10"][1]) / 2
    lower = p["8.2"][1] - mouth_point[1]

    def radius(role: str, default: float) -> float:
        widths = [float(np.ptp(outline(recs)[:, 0])) for eye in EYES if (recs := _of(members, eye, role))]
        return sum(widths) / len(widths) / 2 if widths else default

    return ModelParameters(
        eye_height=max(eye_height, 1e-3), mouth_width=max(p["8.3"][0] - p["8.4"][0], 1e-3),
        mouth_height=max(upper + lower, 1e-3), upper_lip_height=upper, lower_lip_height=lower,
        brow_height=r.brow_height * scale, brow_height_outer=r.brow_height_outer * scale,
        ear_offset=r.ear_offset * scale, mouth_point=mouth_point,
        iris_radius=radius("iris", r.iris_radius * scale), pupil_radius=radius("pupil", r.pupil_radius * scale),
        hair_smoothing=r.hair_smoothing, max_turn=r.max_turn * scale,
    )
