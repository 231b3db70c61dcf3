"""The oblique face: seed Algorithm 2.4's shifts, and what else a turning head shows.

Algorithm 2.4 moves every point by ``-w * t`` in x. Read as a rotation about a
vertical axis by the angle ``theta`` (``MAX_YAW`` degrees at the model's
``max_turn``), a point's weight ``w`` is its depth in front of the axis and the
shift is the rotation's sine term. The seed stops there, so the features slide
across a fixed mask. This module keeps the shifts and adds the rest:

* Foreshortening: the inner features (eyes, brows, nose, mouth) close in on the
  face's centre line by ``cos(theta)``. With the depth differences in the weight
  table (inner eye corners deeper than outer ones), the far side compresses and
  the near side spreads.
* The silhouette is not foreshortened (a head is round seen from above), but the
  far cheekbone becomes the outline and bulges, and the near cheek flattens
  towards the line from temple to jaw.
* Ears: the far ear folds behind the contour (its top and lobe slide onto its
  attachment point A, under the face, so it is hidden at the largest turn), and
  the near ear opens out.
* Hair: the outline spreads on the near side (more of the side of the head shows)
  and closes in on the far side.

"Far" is the side the face turns towards: positive ``t`` moves the front left,
so the image's left half is the far one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from ..contracts import Point
from ..model.facemodel import HAIR_POINTS, MAX_YAW, FaceModel

#: Points of the outline: they shift but are not foreshortened.
SILHOUETTE = frozenset(HAIR_POINTS) | {"11.1", "11.2", "11.3", "11.2a", "11.3a", "10.9", "10.10", "2.13", "2.14",
                                         "2.1", "10.1", "10.2", "10.7", "10.8"}
#: (cheek, temple, jaw) on the image's left and right.
CHEEKS = {-1.0: ("10.10", "11.2", "2.14"), 1.0: ("10.9", "11.3", "2.13")}
#: (top, lobe, subject's side as image sign) of each ear.
EARS = (("10.2", "10.8", -1.0), ("10.1", "10.7", 1.0))
#: At the largest turn: far cheek's bulge (share of the half face width), near cheek's flattening
#: (share of its distance from the temple-jaw line), hair spread, near ear's opening (shares).
CHEEK_BULGE = 0.07
CHEEK_FLATTEN = 0.6
HAIR_SPREAD = 0.08
EAR_OPENING = 0.25


def clamped_turn(model: FaceModel, turn: float) -> float:
    """``turn`` held within the model's ``max_turn``."""
    limit = model.parameters.max_turn
    return max(-limit, min(limit, turn))


def turn_angle(model: FaceModel, turn: float) -> float:
    """The head's yaw in radians for a turn ``t`` in model units (``max_turn`` is ``MAX_YAW``)."""
    limit = model.parameters.max_turn
    return 0.0 if limit <= 0 else math.radians(MAX_YAW) * clamped_turn(model, turn) / limit


def ear_anchor(model: FaceModel, points: Mapping[str, Point], top: str, lobe: str, side: float,
               turn: float) -> Point:
    """Where an ear joins the head (the seed's point A), shifted like its top point."""
    x = model.mid_eye[0] + side * model.parameters.ear_offset - model.oblique_weights.get(top, 0.5) * turn
    return (x, (4 * points[top][1] + points[lobe][1]) / 5.0)


def turned_points(model: FaceModel, points: Mapping[str, Point], turn: float) -> dict[str, Point]:
    """The control points of ``points`` seen with the head turned by ``turn`` (model units)."""
    turn = clamped_turn(model, turn)
    weights = model.oblique_weights
    theta = turn_angle(model, turn)
    cx = model.mid_eye[0]
    cos = math.cos(theta)
    out = {
        name: ((x - weights.get(name, 0.5) * turn) if name in SILHOUETTE else (cx + (x - cx) * cos
                                                                             - weights.get(name, 0.5) * turn), y)
        for name, (x, y) in points.items()
    }
    if turn == 0:
        return out
    depth = abs(theta) / math.radians(MAX_YAW)  # 0 frontal .. 1 at the largest turn
    far = -1.0 if turn > 0 else 1.0
    half_width = abs(model.points["10.9"][0] - model.points["10.10"][0]) / 2.0
    _cheeks(out, far, depth, half_width)
    _hair(out, model, far, depth, turn)
    _ears(out, model, points, far, depth, turn)
    return out


def _cheeks(out: dict[str, Point], far: float, depth: float, half_width: float) -> None:
    cheek, _, _ = CHEEKS[far]
    x, y = out[cheek]
    out[cheek] = (x + far * CHEEK_BULGE * depth * half_width, y)
    cheek, temple, jaw = CHEEKS[-far]
    (x, y), (xt, yt), (xj, yj) = out[cheek], out[temple], out[jaw]
    share = 0.0 if yj == yt else min(max((y - yt) / (yj - yt), 0.0), 1.0)
    on_line = xt + (xj - xt) * share
    out[cheek] = (x + (on_line - x) * CHEEK_FLATTEN * depth, y)


def _hair(out: dict[str, Point], model: FaceModel, far: float, depth: float, turn: float) -> None:
    shift = sum(model.oblique_weights.get(name, 0.5) for name in HAIR_POINTS) / len(HAIR_POINTS) * turn
    cx = model.mid_eye[0] - shift
    for name in HAIR_POINTS:
        x, y = out[name]
        side = 1.0 if (x - cx) * far > 0 else -1.0  # +1 on the far side
        out[name] = (cx + (x - cx) * (1.0 - side * HAIR_SPREAD * depth), y)


def _ears(out: dict[str, Point], model: FaceModel, neutral: Mapping[str, Point], far: float, depth: float,
          turn: float) -> None:
    for top, lobe, side in EARS:
        ax = ear_anchor(model, neutral, top, lobe, side, turn)[0]
        for name in (top, lobe):
            x, y = out[name]
            if side == far:
                out[name] = (x + (ax - x) * depth, y)
            else:
                out[name] = (x + (x - ax) * EAR_OPENING * depth, y)
