"""What any model can wear through a style key: glasses, a beard, a moustache, a goatee, stubble,
a hat, a shirt (with its collar) and a tie.

A model that has the style key ``glasses`` (say) and no extra of that part wears these, made
from its own points on the neutral face: the same shapes a photo model measures, in a plain
cut, so a built-in can be given glasses or a beard by editing its style alone. The shirt and
tie are the photo model's own cut (:func:`suit`), held level with the body.
"""

from __future__ import annotations

import math
from dataclasses import replace
from collections.abc import Collection, Mapping

import numpy as np

from ..contracts import Point
from .facemodel import NECK_WIDTH, SHOULDER_LINE, Extra

#: Lens half-width as a share of the eye's width, at most this share of the pupils' distance.
LENS_WIDTH, LENS_MAX = 0.78, 0.47
#: Lens height over its width, and how square its corners are (2 an ellipse, larger squarer).
LENS_ASPECT, LENS_SQUARENESS = 0.72, 3.2
#: Points on each lens outline, and on each facial-hair outline.
LENS_POINTS = 16


def _p(points: Mapping[str, Point], name: str) -> np.ndarray:
    return np.asarray(points[name], dtype=float)


def superellipse(centre: np.ndarray, half: tuple[float, float], n: int, squareness: float) -> tuple[Point, ...]:
    """``n`` points round a superellipse, from its outermost-left point, clockwise on screen."""
    out = []
    for k in range(n):
        a = math.pi + 2.0 * math.pi * k / n  # starts at the left, goes up (clockwise with y down)
        c, s = math.cos(a), math.sin(a)
        x = math.copysign(abs(c) ** (2.0 / squareness), c) * half[0]
        y = math.copysign(abs(s) ** (2.0 / squareness), s) * half[1]
        out.append((float(centre[0] + x), float(centre[1] + y)))
    return tuple(out)


def glasses(points: Mapping[str, Point]) -> tuple[Extra, ...]:
    """Two lenses round the eyes, a bridge over the nose and temples to the face's sides."""
    unit = float(np.hypot(*(_p(points, "3.5") - _p(points, "3.6"))))
    shapes, inner, outer = [], {}, {}
    for side, (a, b), cheek in (("right", ("3.8", "3.12"), "10.10"), ("left", ("3.11", "3.7"), "10.9")):
        pa, pb = _p(points, a), _p(points, b)
        centre = (pa + pb) / 2.0
        half_w = min(LENS_WIDTH * abs(pb[0] - pa[0]), LENS_MAX * unit)
        lens = superellipse(centre + (0.0, 0.05 * unit), (half_w, LENS_ASPECT * half_w), LENS_POINTS, LENS_SQUARENESS)
        if side == "left":  # mirrored, so each lens starts at its outer edge
            lens = tuple((float(2 * centre[0] - x), y) for x, y in lens)
        shapes.append(Extra("glasses", f"glasses-{side}-lens", "glasses", "fill", "front", "eyes", lens))
        first = np.asarray(lens[0])
        outer[side] = (first, _p(points, cheek))
        inner[side] = np.asarray(lens[LENS_POINTS // 2])
    r, l = inner["right"], inner["left"]
    arch = (r + l) / 2.0 - (0.0, 0.08 * unit)
    shapes.append(Extra("glasses", "glasses-bridge", "glasses", "stroke", "front", "eyes",
                        (tuple(map(float, r)), tuple(map(float, arch)), tuple(map(float, l)))))
    for side in ("right", "left"):
        start, cheek = outer[side]
        end = np.array([cheek[0], start[1] - 0.05 * unit])
        if abs(end[0] - start[0]) < 0.05 * unit:  # a lens reaching the face's side: a stub of a temple
            end[0] = start[0] + math.copysign(0.05 * unit, end[0] - start[0] or (1.0 if side == "left" else -1.0))
        shapes.append(Extra("glasses", f"glasses-{side}-temple", "glasses", "stroke", "front", "temples",
                            (tuple(map(float, start)), tuple(map(float, end)))))
    return tuple(shapes)


def moustache(points: Mapping[str, Point]) -> tuple[Extra, ...]:
    top, lip = _p(points, "9.15"), _p(points, "8.1")
    c_r, c_l = _p(points, "8.4"), _p(points, "8.3")
    mid_x = float((c_r[0] + c_l[0]) / 2.0)
    half = float(c_l[0] - c_r[0]) / 2.0
    y_top, y_lip = float(top[1] + 0.3 * (lip[1] - top[1])), float(lip[1] + 0.1 * (lip[1] - top[1]))
    corner_y = float((c_r[1] + c_l[1]) / 2.0)
    left = [(mid_x - 0.55 * half, y_top + 0.05 * (y_lip - y_top)), (mid_x - 1.02 * half, corner_y - 0.06 * half),
            (mid_x - 1.0 * half, corner_y + 0.06 * half), (mid_x - 0.55 * half, y_lip), (mid_x - 0.1 * half, y_lip)]
    outline = [(mid_x, y_top)] + left + [(mid_x, y_lip - 0.06 * half)]
    outline = outline + [(2.0 * mid_x - x, y) for x, y in reversed(left)]
    return (Extra("moustache", "moustache", "moustache", "fill", "front", "upper-lip", tuple(outline)),)


def _chin_band(points: Mapping[str, Point], full: bool) -> list[Point]:
    """Round the chin under the lower lip; ``full`` follows the jaw up to the ear lobes (a beard),
    else a patch under the lip (a goatee). Clockwise on screen from the image's left."""
    lip, chin = _p(points, "8.2"), _p(points, "2.1")
    c_r, c_l = _p(points, "8.4"), _p(points, "8.3")
    drop = float(chin[1] - lip[1])
    down = np.array([0.0, 1.0])
    if full:
        lobe_r, lobe_l = _p(points, "10.8"), _p(points, "10.7")
        jaw_r, jaw_l = _p(points, "2.14"), _p(points, "2.13")
        outer = [lobe_r, (lobe_r + jaw_r) / 2.0, jaw_r + 0.08 * drop * down, (jaw_r + chin) / 2.0 + 0.12 * drop * down,
                 chin + 0.14 * drop * down, (jaw_l + chin) / 2.0 + 0.12 * drop * down, jaw_l + 0.08 * drop * down,
                 (lobe_l + jaw_l) / 2.0, lobe_l]
        inner = [(lobe_l + c_l) / 2.0 + 0.1 * drop * down, c_l + (0.12 * drop, 0.15 * drop), lip + 0.15 * drop * down,
                 c_r + (-0.12 * drop, 0.15 * drop), (lobe_r + c_r) / 2.0 + 0.1 * drop * down]
        return [(float(x), float(y)) for x, y in outer + inner]
    mid_x = float((c_r[0] + c_l[0]) / 2.0)
    quarter = 0.55 * float(mid_x - c_r[0])
    top, middle, bottom = float(lip[1] + 0.12 * drop), float(lip[1] + 0.55 * drop), float(chin[1])
    return [(mid_x - quarter, top), (mid_x - 1.1 * quarter, middle), (mid_x - 0.6 * quarter, bottom + 0.05 * drop),
            (mid_x, bottom + 0.12 * drop), (mid_x + 0.6 * quarter, bottom + 0.05 * drop),
            (mid_x + 1.1 * quarter, middle), (mid_x + quarter, top), (mid_x, top + 0.08 * drop)]


def beard(points: Mapping[str, Point]) -> tuple[Extra, ...]:
    return (Extra("beard", "beard", "beard", "fill", "face", "jaw", tuple(_chin_band(points, True))),)


def goatee(points: Mapping[str, Point]) -> tuple[Extra, ...]:
    return (Extra("goatee", "goatee", "goatee", "fill", "face", "chin", tuple(_chin_band(points, False))),)


def stubble(points: Mapping[str, Point]) -> tuple[Extra, ...]:
    return (Extra("stubble", "stubble", "stubble", "fill", "face", "jaw", tuple(_chin_band(points, True))),)


def hat(points: Mapping[str, Point]) -> tuple[Extra, ...]:
    """A plain cap: the head's top above a straight brim across the forehead's top, a little
    fuller than the hair it sits on."""
    top, side = _p(points, "11.1"), _p(points, "11.2")
    brim = float(top[1] + 0.15 * (side[1] - top[1]))
    crown = [_p(points, f"hair.{i}") for i in range(1, 17)]  # up the head's left side, over, down its right
    middle = np.mean(crown, axis=0)
    fuller = [middle + 1.04 * (q - middle) for q in crown]
    over = [(float(q[0]), float(q[1])) for q in fuller if q[1] < brim]
    ends = []  # where the head's outline rises through the brim's line, each side
    for run in (fuller, fuller[::-1]):
        for lower, upper in zip(run, run[1:]):
            if lower[1] >= brim > upper[1]:
                t = (lower[1] - brim) / (lower[1] - upper[1])
                ends.append(float(lower[0] + t * (upper[0] - lower[0])))
                break
    if len(over) < 3 or len(ends) < 2:
        return ()
    return (Extra("hat", "hat-crown", "hat", "fill", "front", "head", ((ends[0], brim), *over, (ends[1], brim))),)


def neckline(points: Mapping[str, Point], height: float) -> tuple[float, float, float, float]:
    """The built-in body's neckline, which a shirt or a V is cut to: its middle x, its half-width
    (NECK_WIDTH of the jaw's, a quarter wider), the shoulders' line (SHOULDER_LINE of the way from
    the chin to the canvas's foot) and the drop from that line to the foot."""
    jaw = (points["2.13"][0] - points["2.14"][0]) / 2.0
    cx, chin = (points["3.5"][0] + points["3.6"][0]) / 2.0, points["2.1"][1]
    top = chin + SHOULDER_LINE * (height - chin)
    return float(cx), 1.25 * NECK_WIDTH * jaw, top, height - top


def suit(points: Mapping[str, Point], height: float, *, tie: bool, open_neck: bool = False) -> tuple[Extra, ...]:
    """A shirt's front between the lapels with its two collar points meeting at the top button,
    and a tie (knot and blade) or an open neck's skin V, as a cartoonist draws them on the built-in
    body: sized by its :func:`neckline`, from the shoulders' line to the canvas's foot; level with it."""
    cx, c, top, drop = neckline(points, height)

    def at(*corners: tuple[float, float]) -> tuple[Point, ...]:
        return tuple((float(cx + dx * c), float(top + dy * drop)) for dx, dy in corners)

    def body(part: str, name: str, style: str, outline: tuple[Point, ...]) -> Extra:
        return Extra(part, name, style, "fill", "body", "body", outline, smooth=False)

    out = [body("shirt", "shirt", "shirt", at((-1.0, -0.02), (1.0, -0.02), (0.45, 1.0), (-0.45, 1.0)))]
    if tie:
        out.append(body("tie", "tie", "tie", at((-0.2, 0.03), (0.2, 0.03), (0.12, 0.2), (0.3, 1.0), (-0.3, 1.0),
                                                  (-0.12, 0.2))))
    elif open_neck:
        out.append(body("neckline", "neckline-v", "neck", at((-0.55, -0.02), (0.55, -0.02), (0.0, 0.42))))
    for side, k in (("right", -1.0), ("left", 1.0)):
        out.append(body("collar", f"collar-{side}", "collar", at((0.9 * k, -0.16), (0.0, 0.06), (0.5 * k, 0.42),
                                                                  (1.05 * k, 0.1))))
    return tuple(out)


def v_neck(points: Mapping[str, Point], height: float) -> tuple[Extra, ...]:
    """A V neckline's skin, cut into the built-in body's round one."""
    cx, c, top, drop = neckline(points, height)
    outline = ((float(cx - c), float(top)), (float(cx + c), float(top)), (float(cx), float(top + 0.6 * drop)))
    return (Extra("neckline", "neckline-v", "neck", "fill", "body", "body", outline, smooth=False),)


#: The parts a ``shirt`` key brings (with a ``tie`` key, or an open neck): one garment, so a model
#: that has any of them as its own extras keeps its own and gets none of these.
SUIT = frozenset(("shirt", "tie", "collar", "neckline"))


def wearable_extras(key: str, points: Mapping[str, Point], height: float, style: Collection[str],
                    worn: Collection[str] = ()) -> tuple[Extra, ...]:
    """What the style key ``key`` dresses a model in, which already wears the parts ``worn`` (a tie
    only on the shirt a ``shirt`` key brings; a collar in the shirt's own style unless the model
    has a ``collar`` key)."""
    if key == "shirt":
        if SUIT & set(worn):
            return ()
        made = suit(points, height, tie="tie" in style)
        return tuple(e if e.style != "collar" or "collar" in style else replace(e, style="shirt") for e in made)
    if key == "tie":
        return ()  # worn with the shirt
    return MAKERS[key](points)


MAKERS = {"glasses": glasses, "beard": beard, "moustache": moustache, "goatee": goatee, "stubble": stubble, "hat": hat}
