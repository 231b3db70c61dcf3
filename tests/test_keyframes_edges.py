"""Edge cases of the keyframe planner's error guarantee, each measured against what a player
draws of the written Lottie (tests/readers.py), not the planner's own arithmetic."""

from __future__ import annotations

import json

import numpy as np
from readers import lottie_drawing

from toonvec.contracts import Animation, Drawing, Op, PathOp, Shape
from toonvec.draw.drawing import baked
from toonvec.formats.lottie import lottie_bytes
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.tracks import contour_points, read_tracks


def _deviation(a: Drawing, b: Drawing) -> float:
    a, b = baked(a), baked(b)
    worst = 0.0
    for sa, sb in zip(a.shapes, b.shapes):
        _, pa = contour_points(sa.path)
        _, pb = contour_points(sb.path)
        worst = max(worst, float(np.sqrt(((pa - pb) ** 2).sum(-1)).max()))
    return worst


def _rolling_line(count: int = 40) -> Animation:
    """A two-point stroke and a small closed curve, far from the pivot, under a roll of +-30 degrees."""

    def drawing(k: int) -> Drawing:
        x = 100.0 + 0.3 * np.sin(k)
        line = (PathOp(Op.MOVE_TO, ((x, 100.0),)), PathOp(Op.LINE_TO, ((x + 40.0, 130.0),)))
        curve = (PathOp(Op.MOVE_TO, ((200.0, 200.0 + 3.0 * np.sin(k / 3.0)),)),
                 PathOp(Op.CURVE_TO, ((210.0, 190.0), (230.0 + k, 190.0), (240.0, 200.0))), PathOp(Op.CLOSE_PATH))
        shapes = (Shape("p", "a", line, None, "#000000", 2.0), Shape("p", "b", curve, "#ff0000", None, 0.0))
        return Drawing(512, 512, shapes, "", 30.0 * np.sin(k / 7.0), (256.0, 256.0))

    return Animation(512, 512, 30.0, count, lambda: (drawing(k) for k in range(count)), title="rolling-line")


def test_a_large_roll_stays_within_a_tiny_tolerance():
    # The roll's angle was rounded to 3 decimals with no budget for it: 0.0005 degrees moves a point
    # 220 px from the pivot by 0.0019 px, which took this clip to 0.00157 px at a 0.001 px tolerance.
    animation = _rolling_line()
    tolerance = 0.001
    plan = plan_keyframes(read_tracks(animation), tolerance, motion=True, easing=True)
    doc = json.loads(lottie_bytes(plan))
    exact = list(animation.frames())
    worst = max(_deviation(exact[f], lottie_drawing(doc, f)) for f in range(len(exact)))
    assert worst <= tolerance
    assert plan.max_error <= tolerance
    assert abs(plan.max_error - worst) < 1e-5


def test_the_animated_svg_writes_the_roll_as_planned():
    from readers import svg_drawing

    from toonvec.formats.svg_anim import animated_svg_text

    animation = _rolling_line()
    plan = plan_keyframes(read_tracks(animation), 0.001)
    data = "".join(animated_svg_text(plan)).encode()
    exact = list(animation.frames())
    worst = max(_deviation(exact[f], svg_drawing(data, f / animation.fps)) for f in range(len(exact)))
    assert worst <= 0.001  # (SMIL's rounded keyTimes move it from the plan's 0.00006 px to 0.00013)


def _rolling_about(pivot: tuple[float, float], roll: float = 150.0, count: int = 40) -> Animation:
    """:func:`_rolling_line` turned by up to ``roll`` degrees about ``pivot``."""
    base = _rolling_line(count)

    def frames():
        for d in base.frames():
            yield Drawing(d.width, d.height, d.shapes, "", d.rotation * roll / 30.0, pivot)

    return Animation(512, 512, 30.0, count, frames, title="rolling-about")


def test_the_pivot_is_measured_as_written():
    # Lottie wrote the pivot at 3 places while the planner measured about the exact one: a
    # 150 degree roll about (256.00049, 255.99951) drew 0.00136 px off where 0.00005 was reported.
    animation = _rolling_about((256.00049, 255.99951))
    exact = list(animation.frames())
    for tolerance in (0.001, 0.01):
        plan = plan_keyframes(read_tracks(animation), tolerance, motion=True, easing=True)
        doc = json.loads(lottie_bytes(plan))
        worst = max(_deviation(exact[f], lottie_drawing(doc, f)) for f in range(len(exact)))
        assert worst <= tolerance
        assert abs(plan.max_error - worst) < 1e-5
