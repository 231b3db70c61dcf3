"""Each mouth shape as a pose of the model's mouth: the corners (8.3, 8.4), the lip peaks (8.9,
8.10), the outer lips (8.1, 8.2) and the inner lips (2.2, 2.3) moved from the model's neutral.

So every model draws them, built-in, photo and SVG rig alike. The opening is set as the
transformer sets a tracked one (:func:`toonvec.transform.transformer.set_opening`: a share of the
mouth's width, the jaw taking most of it), so a voiced and a tracked mouth open alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from ..contracts import Point
from ..transform.transformer import set_opening


@dataclass(frozen=True, slots=True)
class MouthShape:
    """``gap``: inner-lip opening over the mouth's width (None: the model's own, at rest);
    ``width``: the mouth's width over its neutral width; ``pout``: the lips' thickness over the
    neutral (rounded lips push out); ``tuck``: share of the lower lip drawn up under the teeth (f, v)."""

    gap: float | None
    width: float = 1.0
    pout: float = 1.0
    tuck: float = 0.0


SHAPES = {
    "X": MouthShape(None),
    "A": MouthShape(0.0, 1.0, 0.9),
    "B": MouthShape(0.1, 1.05),
    "C": MouthShape(0.26, 1.0),
    "D": MouthShape(0.46, 1.04),
    "E": MouthShape(0.22, 0.84, 1.1),
    "F": MouthShape(0.12, 0.62, 1.35),
    "G": MouthShape(0.17, 1.0, 1.0, 0.45),
    "H": MouthShape(0.22, 0.96),
}

MOUTH = ("8.1", "8.2", "8.3", "8.4", "8.9", "8.10", "2.2", "2.3")


def mixed(a: MouthShape, b: MouthShape, weight: float, rest_gap: float) -> MouthShape:
    """``a`` moved towards ``b`` by ``weight`` (a rest shape opens as the model does at rest)."""
    w = min(max(weight, 0.0), 1.0)
    ga, gb = (rest_gap if s.gap is None else s.gap for s in (a, b))
    return MouthShape(ga + (gb - ga) * w, a.width + (b.width - a.width) * w, a.pout + (b.pout - a.pout) * w,
                      a.tuck + (b.tuck - a.tuck) * w)


def rest_gap(neutral: Mapping[str, Point]) -> float:
    """The model's own opening at rest, over its width."""
    width = max(neutral["8.3"][0] - neutral["8.4"][0], 1e-9)
    return max(neutral["2.3"][1] - neutral["2.2"][1], 0.0) / width


def shape_mouth(points: dict[str, Point], neutral: Mapping[str, Point], shape: MouthShape, jaw_share: float,
                amplitude: float = 1.0) -> None:
    """Put ``shape`` on the mouth points of ``points`` (in place), from the model's ``neutral``;
    ``amplitude`` scales the opening beyond rest (a mumbled word opens less)."""
    n = neutral
    cx = (n["8.3"][0] + n["8.4"][0]) / 2.0
    for name in ("8.3", "8.4", "8.9", "8.10"):
        points[name] = (cx + (n[name][0] - cx) * shape.width, points[name][1])
    upper, lower = n["2.2"][1] - n["8.1"][1], n["8.2"][1] - n["2.3"][1]
    grow = shape.pout - 1.0
    points["8.1"] = (points["8.1"][0], points["8.1"][1] - upper * grow)
    points["8.9"] = (points["8.9"][0], points["8.9"][1] - upper * grow)
    points["8.10"] = (points["8.10"][0], points["8.10"][1] - upper * grow)
    points["8.2"] = (points["8.2"][0], points["8.2"][1] + lower * grow - lower * shape.tuck)
    width = points["8.3"][0] - points["8.4"][0]
    base = rest_gap(n)
    gap = base if shape.gap is None else base + (shape.gap - base) * amplitude if shape.gap > base else shape.gap
    set_opening(points, gap * width, jaw_share)
