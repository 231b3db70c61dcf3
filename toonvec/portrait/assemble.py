"""A face model from one photo: the seed's Section 2.2 put together.

The photo's points are carried into the model's canvas by one similarity (eyes level,
their distance and midpoint those of the base model, so a person's proportions show
against the built-ins'); the points dlib does not give come from the photo's regions
(hairline, hair, ears) or, for the nose bones 9.6/9.13/9.14, from the base model through
an affine map fitted on the nose and eye corners. The neutral pose is made as far as the
photo allows: the pupils centred between the lids (the transformer centres the lids on the
model's pupils), an open mouth closed (the jaw following by the transformer's share), closed
eyes opened to the base model's proportion. The ratio measures (H'eye, W'mouth, H'mouth,
lip and brow heights, W_ear) are those of the photo, the way ``transform/calibration.py``
measures a clip's neutral frame, so a clip drives this face by the ratio principle.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..contracts import Point
from ..errors import OptionError, UsageError
from ..geometry import fit_similarity
from ..model import FaceModel, builtin_names, load_model, model_from_dict, model_to_dict
from .checks import SMILE_LIFT, brow_thickness, expression_warnings, lid_gap, mouth_gap, smile_lift
from .clothes import detect_clothes
from .colours import build_style, darker, sample_palette
from .extras import (carried, clothes_extras, clothes_style, facial_hair_extras, facial_hair_style, glasses_extras,
                     glasses_style, hair_extras, hat_extras, hat_style, lid_extras, mark_extras)
from .facial_hair import detect_facial_hair
from .glasses import detect_glasses
from .hat import detect_hat
from .lids import both_eyes, detect_lids
from .marks import detect_age_marks
from .occlusion import occlusion_warnings
from .outline import HAIRLINE, hair_points, head_outline
from .photo import WARN_YAW, find_face
from .segment import WORK_EYES, eye_centres, segment
from .silhouette import trace_hair

#: Nearest a point may come to the canvas edge, as a share of the canvas.
MARGIN = 0.02
#: The face is shrunk at most this much to keep the head on the canvas; long hair past it is cut.
MIN_FIT = 0.72
#: The jaw's share of a mouth opening (as in the transformer): the chin rises by it when the mouth is closed.
JAW_SHARE = 0.65
#: The mean face a caricature exaggerates away from: the two adult built-ins' average.
MEAN_FACE = ("male", "female")
#: The hair's inner edge lies this share of the way from the forehead's outline to the face's middle,
#: and beside the neck this many eye distances from the chin's middle.
SHRINK, NECK = 0.25, 0.45
#: Hair strands: their colour (the hair's, darker by this factor) and width for a 96-unit eye distance.
STRAND_SHADE, STRAND_WIDTH = 0.62, 2.2
#: Age marks: the skin's colour darkened by this factor, and their width for a 96-unit eye distance.
MARK_SHADE, MARK_WIDTH = 0.7, 1.3
#: The caricature factors accepted (beyond them the face leaves its canvas or folds over).
EXAGGERATE = (0.5, 2.0)


@dataclass(frozen=True, slots=True)
class PortraitReport:
    """What was found in the photo and chosen for the model."""

    photo: str
    box: tuple[float, float, float, float]
    eye_distance: float
    colours: Mapping[str, str]
    warnings: tuple[str, ...]
    bald: bool
    grey: bool
    #: The similarity from photo pixels to model units, as a 2x3 matrix's rows: where each point came from.
    photo_to_canvas: tuple[tuple[float, float, float], tuple[float, float, float]]
    #: The parts drawn from what the photo shows beyond the 72 points (the model's extras' parts).
    parts: tuple[str, ...] = ()

    def summary(self) -> str:
        x0, y0, x1, y1 = (round(v) for v in self.box)
        colours = ", ".join(f"{k} {v}" for k, v in self.colours.items())
        line = (f"face at {x0},{y0}-{x1},{y1} ({x1 - x0} px wide, eyes {self.eye_distance:.0f} px apart); "
                f"{'grey ' if self.grey else ''}colours: {colours}{'; bald' if self.bald else ''}")
        line += f"; drawn: {', '.join(self.parts)}" if self.parts else ""
        return line + (f"; warnings: {'; '.join(self.warnings)}" if self.warnings else "")


def build_portrait(photo: str, *, face: int | None = None, base: str = "male", frame: int = 0,
                   strict: bool = False, exaggerate: float = 1.0, glasses: bool = True
                   ) -> tuple[FaceModel, PortraitReport]:
    """Find the face in ``photo`` and build its model on ``base``'s canvas, style and weights.

    ``glasses=False`` leaves the glasses the sitter wears off the model (they are still looked
    for: a warning says the lids and brows may be off behind them).

    ``exaggerate`` K makes a caricature: every point's offset from the mean face (the built-ins'
    average) times K; 1 is the person as measured.
    """
    if base not in builtin_names():
        raise OptionError("base", f"a built-in model ({', '.join(builtin_names())})", base)
    if not (isinstance(exaggerate, (int, float)) and EXAGGERATE[0] <= exaggerate <= EXAGGERATE[1]):
        raise OptionError("exaggerate", f"a number from {EXAGGERATE[0]:g} to {EXAGGERATE[1]:g}", exaggerate)
    sitting = find_face(photo, face=face, frame=frame)
    base_model = load_model(base)
    regions = segment(sitting.image, sitting.points, sitting.roll)
    base_right, base_left = eye_centres(dict(base_model.points))
    base_unit = float(np.hypot(*(base_left - base_right)))
    outline = head_outline(regions, base_model.points, base_unit)
    warnings = expression_warnings(regions.points)
    if abs(sitting.yaw) > WARN_YAW:
        warnings.append(f"head turned {sitting.yaw:+.0f} degrees")
    worn = detect_glasses(regions)
    if worn is not None:
        warnings.append("glasses suspected (lids and brows may be off)")
    warnings.extend(occlusion_warnings(regions, worn))
    warnings.extend(outline.notes)
    if strict and warnings:
        raise UsageError(f"not a neutral frontal photo ({'; '.join(warnings)}); drop --strict to build it anyway",
                         path=sitting.path)
    scale = base_unit / WORK_EYES
    work_mid = (np.mean([regions.points[n] for n in ("3.8", "3.12", "3.7", "3.11")], axis=0))
    base_mid = (base_left + base_right) / 2.0

    def canvas(p: Point) -> Point:
        return (float(base_mid[0] + (p[0] - work_mid[0]) * scale), float(base_mid[1] + (p[1] - work_mid[1]) * scale))

    points = {name: canvas(p) for name, p in regions.points.items()}
    points.update({name: canvas(p) for name, p in outline.hairline.items()})
    points.update({name: canvas(p) for name, p in outline.ears.items()})
    points.update({name: canvas(p) for name, p in hair_points(outline.hair).items()})
    hat = None if outline.uncertain else detect_hat(regions, photo=sitting.image)
    shape = None if outline.uncertain else trace_hair(regions, bald=outline.bald,
                                                            cover=None if hat is None else (hat.brim, hat.outline))
    extras = hair_extras(shape, canvas) if shape is not None else []
    facial = detect_facial_hair(regions)
    extras += facial_hair_extras(facial.parts, canvas)
    if glasses and worn is not None:
        extras += glasses_extras(worn, canvas)
    if hat is not None:
        extras += hat_extras(hat, canvas)
    found_marks = detect_age_marks(regions, facial=facial, glasses=worn is not None)
    marks = mark_extras(found_marks, canvas, smiling=smile_lift(regions.points) > SMILE_LIFT)
    extras += marks
    lids = lid_extras(both_eyes(detect_lids(regions, photo=sitting.image, glasses=worn), regions.points), canvas)
    extras += lids
    measured = dict(points) | _nose_bones(points, base_model.points)
    _neutralise(points, base_model)
    points.update(_nose_bones(points, base_model.points))
    if exaggerate != 1.0:
        points = _caricature(points, float(exaggerate))
    points.update(inner_hair(points))
    extras = carried(extras, measured, points)
    fit = _fit(points, base_model, base_mid, extras)

    def shrunk(p: Point) -> Point:
        return (float(base_mid[0] + (p[0] - base_mid[0]) * fit), float(base_mid[1] + (p[1] - base_mid[1]) * fit))

    points = {n: _clamped(shrunk(p), base_model) for n, p in points.items()}
    extras = [e | {"points": [list(_on_canvas(shrunk(p), base_model)) for p in e["points"]]} for e in extras]
    k = scale * fit
    dressed = detect_clothes(regions, photo=sitting.image, covered=[facial.parts[n] for n in ("beard", "goatee")
                                                                     if n in facial.parts])
    if dressed is not None:  # the body's own shapes, placed on the drawn body after the fit
        extras += [e | {"points": [list(_on_canvas(p, base_model)) for p in e["points"]]}
                   for e in clothes_extras(dressed, points, base_model.height)]
    palette = sample_palette(regions, outline.hairline, bald=outline.bald, photo=sitting.image)
    brows = brow_thickness(regions, ("4.4", "4.4a")), brow_thickness(regions, ("4.3", "4.3a"))
    data = model_to_dict(base_model)
    data["name"] = _model_name(sitting.path)
    data["description"] = _description(sitting.path, base)
    data["points"] = {name: [round(points[name][0], 2), round(points[name][1], 2)] for name in base_model.points}
    data["parameters"] = _parameters(data["parameters"], points, brows, outline.ear_offset * scale,
                                     base_model, base_unit, fit)
    data["style"] = build_style(palette, data["style"], grey=sitting.grey, bald=outline.bald)
    if any(e["style"] == "strands" for e in extras):  # the strands: the hair's own colour, darker
        data["style"]["strands"] = {"fill": None, "stroke": darker(data["style"]["hair"]["fill"] or "#000000", STRAND_SHADE),
                                    "width": STRAND_WIDTH * base_unit / 96.0}
    data["style"].update(facial_hair_style(facial, data["style"]))
    if marks:  # thin strokes in the skin's own shade
        data["style"]["marks"] = {"fill": None, "stroke": darker(data["style"]["skin"]["fill"] or "#000000", MARK_SHADE),
                                  "width": MARK_WIDTH * base_unit / 96.0}
    if lids:  # the lids' crease: the marks' shade and width
        data["style"]["lids"] = {"fill": None, "stroke": darker(data["style"]["skin"]["fill"] or "#000000", MARK_SHADE),
                                 "width": MARK_WIDTH * base_unit / 96.0}
    if glasses and worn is not None:
        data["style"]["glasses"] = glasses_style(worn, k)
    if hat is not None:
        data["style"]["hat"] = hat_style(hat, data["style"])
    if dressed is not None:
        data["style"].update(clothes_style(dressed, data["style"]))
    if extras:
        data["extras"] = extras
    model = model_from_dict(data, source="")
    linear = k * regions.matrix[:, :2]
    shift = base_mid + k * (regions.matrix[:, 2] - work_mid)
    matrix = tuple(tuple(float(v) for v in (*linear[i], shift[i])) for i in range(2))
    report = PortraitReport(sitting.path, sitting.box, sitting.eye_distance, palette, tuple(warnings),
                            outline.bald, sitting.grey, matrix, tuple(dict.fromkeys(e.part for e in model.extras)))
    return model, report


def _neutralise(points: dict[str, Point], base: FaceModel) -> None:
    """Pupils between the lids; an open mouth closed; closed eyes opened to the base's proportion."""
    if mouth_gap(points) > 0.0:
        gap = points["2.3"][1] - points["2.2"][1]
        points["2.3"] = points["2.2"]
        points["8.2"] = (points["8.2"][0], points["8.2"][1] - gap)
        for name, share in (("2.1", JAW_SHARE), ("2.13", JAW_SHARE / 2), ("2.14", JAW_SHARE / 2)):
            points[name] = (points[name][0], points[name][1] - share * gap)
    closed = lid_gap(points) < 0.12
    ratio = base.parameters.eye_height / base.inter_ocular
    unit = float(np.hypot(*np.subtract(*eye_centres(points))))
    for upper, lower, pupil in (("3.2", "3.4", "3.6"), ("3.1", "3.3", "3.5")):
        cx = (points[upper][0] + points[lower][0]) / 2.0
        cy = (points[upper][1] + points[lower][1]) / 2.0
        half = ratio * unit / 2.0 if closed else (points[lower][1] - points[upper][1]) / 2.0
        points[pupil] = (cx, cy)
        points[upper], points[lower] = (cx, cy - half), (cx, cy + half)


def _caricature(points: Mapping[str, Point], k: float) -> dict[str, Point]:
    """Each point's offset from the mean face (the built-ins' average, same canvas) times ``k``."""
    models = [load_model(name) for name in MEAN_FACE]
    mean = {n: np.mean([m.points[n] for m in models], axis=0) for n in points}
    out = {n: (float(mean[n][0] + k * (x - mean[n][0])), float(mean[n][1] + k * (y - mean[n][1])))
           for n, (x, y) in points.items()}
    # The hair and its hairline are a style, not features: their offsets from the built-ins' mean
    # hair (a short cut and a bob) mean nothing, and exaggerated they became streamers and a
    # hairline under the brows. They keep their shape and follow the exaggerated face (a
    # similarity fitted on every other point).
    styled = [n for n in points if n.startswith("hair.") or n in HAIRLINE]
    face = [n for n in points if n not in styled]
    follow = fit_similarity(np.array([points[n] for n in face]), np.array([out[n] for n in face]))
    out.update({n: follow.apply(points[n]) for n in styled})
    # An eye's opening is exaggerated as a ratio to the mean's: offsets would shut a narrow eye
    # past closed (at K = 2.5 the astronaut's lids crossed, a negative H'eye), a ratio never does.
    # The pupil stays centred between the lids, as _neutralise left it.
    for upper, lower, pupil in (("3.2", "3.4", "3.6"), ("3.1", "3.3", "3.5")):
        gap, mean_gap = points[lower][1] - points[upper][1], mean[lower][1] - mean[upper][1]
        if gap <= 0 or mean_gap <= 0:
            continue
        middle = (out[upper][1] + out[lower][1]) / 2.0
        half = 0.5 * mean_gap * (gap / mean_gap) ** k
        out[upper], out[lower] = (out[upper][0], middle - half), (out[lower][0], middle + half)
        out[pupil] = (out[pupil][0], middle)
    return out


def inner_hair(points: Mapping[str, Point]) -> dict[str, Point]:
    """hair.17-23, the hair's inner edge, which the face is painted over: from beside the
    image-right side's lowest hair point, under the forehead's outline (11.3 .. 11.2, a
    quarter of the way to the face's middle), to the image-left side's. Where hair falls
    past the chin, its ends sit beside the neck, so hair shows there."""
    unit = float(np.hypot(*np.subtract(*eye_centres(dict(points)))))
    centre = np.mean([points["3.5"], points["3.6"], points["9.15"]], axis=0)
    chin = points["2.1"][1]

    def inwards(p: Point, share: float = SHRINK) -> Point:
        return (float(p[0] + (centre[0] - p[0]) * share), float(p[1] + (centre[1] - p[1]) * share))

    def end(bottom: Point, chain: tuple[str, ...], side: float) -> Point:
        if bottom[1] > chin:
            return (float(points["2.1"][0] + side * NECK * unit), float(bottom[1]))
        ys = [points[n][1] for n in chain]
        xs = [points[n][0] for n in chain]
        return inwards((float(np.interp(bottom[1], ys, xs)), float(bottom[1])))

    right = end(points["hair.16"], ("11.3", "10.9", "2.13", "2.1"), 1.0)
    left = end(points["hair.1"], ("11.2", "10.10", "2.14", "2.1"), -1.0)
    middle = [inwards(points[n]) for n in ("11.3", "11.3a", "11.1", "11.2a", "11.2")]
    return {f"hair.{17 + i}": p for i, p in enumerate([right, *middle, left])}


def _nose_bones(points: Mapping[str, Point], base: Mapping[str, Point]) -> dict[str, Point]:
    """9.6, 9.13 and 9.14, which no landmark gives: the base model's, through an affine map
    fitted on the nose and the inner eye corners."""
    anchors = ("3.12", "3.11", "9.1", "9.2", "9.3", "9.4", "9.5", "9.15")
    src = np.array([base[n] for n in anchors] + [[0.0, 0.0]])[:-1]
    dst = np.array([points[n] for n in anchors])
    design = np.hstack([src, np.ones((len(src), 1))])
    coef, *_ = np.linalg.lstsq(design, dst, rcond=None)
    return {n: tuple(float(v) for v in np.array([*base[n], 1.0]) @ coef) for n in ("9.6", "9.13", "9.14")}


def _fit(points: Mapping[str, Point], base: FaceModel, centre: np.ndarray, extras: list[dict[str, Any]]) -> float:
    """The shrink (about the eyes' midpoint) that keeps the head on the canvas, at most to MIN_FIT;
    the extras' points above the chin count (hair below it may be cut at the canvas's edge)."""
    chin = points["2.1"][1]
    above = [(x, y) for e in extras for x, y in e["points"] if y <= chin]
    xs = np.array([p[0] for p in points.values()] + [x for x, _ in above])
    lo_x, hi_x = MARGIN * base.width, (1 - MARGIN) * base.width
    lo_y, hi_y = MARGIN * base.height, (1 - MARGIN) * base.height
    head = [n for n in points if not n.startswith("hair.") or n in (f"hair.{i}" for i in range(3, 15))]
    hy = np.array([points[n][1] for n in head] + [y for _, y in above])
    limits = [1.0]
    for values, lo, hi, c in ((xs, lo_x, hi_x, centre[0]), (hy, lo_y, hi_y, centre[1])):
        if values.min() < lo:
            limits.append((c - lo) / (c - values.min()))
        if values.max() > hi:
            limits.append((hi - c) / (values.max() - c))
    return max(min(limits), MIN_FIT)


def _on_canvas(p: Point, base: FaceModel) -> tuple[float, float]:
    """An extra's point, rounded, within the canvas (long hair past its edge is cut there)."""
    return (round(min(max(p[0], 0.0), float(base.width)), 2), round(min(max(p[1], 0.0), float(base.height)), 2))


def _clamped(p: Point, base: FaceModel) -> Point:
    m = MARGIN
    return (min(max(p[0], m * base.width), (1 - m) * base.width), min(max(p[1], m * base.height), (1 - m) * base.height))


def _parameters(base: dict[str, Any], p: Mapping[str, Point], brows: tuple[Any, Any], ear_offset: float,
                model: FaceModel, base_unit: float, fit: float) -> dict[str, Any]:
    """The model side of the ratio principle, measured on the photo (as calibration measures a clip)."""
    out = dict(base)
    mouth = ((p["8.3"][0] + p["8.4"][0]) / 2.0, (p["2.2"][1] + p["2.3"][1]) / 2.0)
    upper = mouth[1] - (p["8.9"][1] + p["8.10"][1]) / 2.0
    lower = p["8.2"][1] - mouth[1]
    unit = float(np.hypot(*np.subtract(*eye_centres(dict(p)))))
    k = unit / base_unit
    out["eye_height"] = float(np.mean([p["3.4"][1] - p["3.2"][1], p["3.3"][1] - p["3.1"][1]]))
    out["mouth_width"] = float(p["8.3"][0] - p["8.4"][0])
    out["upper_lip_height"] = max(float(upper), 0.5)
    out["lower_lip_height"] = max(float(lower), 0.5)
    out["mouth_height"] = out["upper_lip_height"] + out["lower_lip_height"]
    out["mouth_point"] = [float(mouth[0]), float(mouth[1])]
    measured = [b for b in brows if b is not None]
    work_to_model = unit / WORK_EYES
    if measured:
        middle = float(np.mean([b[0] for b in measured])) * work_to_model
        outer = float(np.mean([b[1] for b in measured])) * work_to_model
        out["brow_height"] = min(max(middle, 0.03 * unit), 0.25 * unit)
        out["brow_height_outer"] = min(max(outer, 0.02 * unit), out["brow_height"])
    else:
        out["brow_height"] = model.parameters.brow_height * k
        out["brow_height_outer"] = model.parameters.brow_height_outer * k
    out["ear_offset"] = float(ear_offset * fit)
    eye_width = float(np.mean([p["3.7"][0] - p["3.11"][0], p["3.12"][0] - p["3.8"][0]]))
    base_eye_width = float(np.mean([model.points["3.7"][0] - model.points["3.11"][0],
                                    model.points["3.12"][0] - model.points["3.8"][0]]))
    ratio = eye_width / base_eye_width
    out["iris_radius"] = min(model.parameters.iris_radius * ratio, 0.45 * out["eye_height"] + 0.3 * model.parameters.iris_radius)
    out["pupil_radius"] = model.parameters.pupil_radius / model.parameters.iris_radius * out["iris_radius"]
    return out


def _model_name(path: str) -> str:
    """The photo's file name as a plain-text model name (what the schema allows)."""
    stem = re.sub(r"[^A-Za-z0-9 _.-]+", "-", Path(path).stem).strip(" -._")[:60]
    return stem if stem and stem[0].isalnum() else f"photo-{stem}"[:60] if stem else "photo"


def _description(path: str, base: str) -> str:
    name = re.sub(r"[<>&\"\x00-\x1f\x7f]", "?", Path(path).name)[:200]
    return f"Built from the photo {name} by toonvec model (base {base})."
