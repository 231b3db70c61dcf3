"""The face drawer: seed Algorithms 2.3 (frontal face) and 2.4 (oblique face).

This is the only face-aware drawing code (with ``features`` for the inner
features and ``turn`` for the oblique view). It takes a model and a pose (the
72 control points, the head turn ``t`` and roll) and returns a
:class:`Drawing` whose path operations depend on nothing but the model, so
every frame of an animation morphs into the next vertex by vertex.

Paint order, bottom first: neck, clothes, hair (its sheen and parting), ears,
face, fringe, nose, eyebrows, eyes, mouth. Ears are painted before the face
contour, so the contour hides where an ear joins the cheek, and a far ear
folded behind it disappears. Optional parts are drawn when the model's style
has them (``neck``, ``clothes``, ``sheen``, ``parting``, ``fringe``,
``catchlight``, ``teeth``).

* The face contour is one closed Catmull-Rom curve through its ten points,
  so every join is smooth; an ear is a closed curve from where it joins the
  head (A, under the face) round its top and lobe.
* Neck and clothes belong to the body: the clothes do not turn with the head
  and are drawn against the head's roll (so they stay level), and the neck
  follows the jaw at the top and the body at the bottom.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import partial

from ..contracts import Drawing, Point, Pose
from ..geometry import Affine
from ..model.facemodel import HAIR_POINTS, NECK_WIDTH, SHOULDER_LINE, SHOULDER_WIDTH, FaceModel
from . import features
from .curves import corner_cut, through_bezier
from .extras import draw_extras
from .features import arcs, line, polyline
from .painter import Painter
from .pens import Pen
from .strokes import draw_segments
from .turn import clamped_turn, ear_anchor, turned_points

CONTOUR = ("11.3", "10.9", "2.13", "2.1", "2.14", "10.10", "11.2", "11.2a", "11.1", "11.3a")
#: Chaikin passes for the fringe.
FRINGE_PASSES = 3
#: The ear's crest: from its top point towards A (share of the way) and up (share of the ear's height).
EAR_CREST = (0.4, 0.22)
#: The rim below the top and the lobe, as (share of the reach outwards, share of the height down).
EAR_RIM = (0.02, 0.45)
EAR_LOBE = (0.28, 0.02)
#: The eye distance (model units) the fringe's and neck's offsets below are drawn for; a model
#: on another scale gets them in proportion, so it draws as the same face.
DRAWN_AT_EYES = 96.0


def neutral_pose(model: FaceModel, *, turn: float = 0.0) -> Pose:
    """The model as authored: what the neutral frame of a clip maps to."""
    return Pose(model.points, turn=turn)


def draw_face(model: FaceModel, pose: Pose | None = None, *, size: int | None = None) -> Drawing:
    """Draw ``pose`` of ``model`` on a canvas ``size`` pixels wide (default: the model's)."""
    pose = pose or neutral_pose(model)
    artwork = getattr(model, "artwork", None)
    if artwork is not None:  # an artist's drawing (toonvec.rig.RigModel): its own art, deformed
        return artwork.draw(model, pose, size)
    missing = [name for name in model.points if name not in pose.points]
    if missing:
        raise ValueError(f"pose lacks model points {missing[:5]}")
    scale = 1.0 if size is None else size / model.width
    width, height = round(model.width * scale), round(model.height * scale)
    turn = clamped_turn(model, pose.turn)
    pts = turned_points(model, pose.points, turn)
    mid_x, mid_y = model.mid_eye
    pivot_model = (mid_x, (mid_y + model.points["2.1"][1]) / 2.0)
    to_canvas = Affine.scale(scale)
    painter = Painter(model.style, to_canvas)
    level = Affine.rotation(-pose.roll, pivot_model)  # undoes the head's roll for the body
    extras = model.extras
    draw_extras(painter, extras, "back", pts)
    if painter.has("neck"):
        _neck(painter, model, pts, level)
    if painter.has("clothes"):
        _clothes(painter, model, level)
    draw_extras(painter, extras, "body", pts, through=level)  # a shirt, a collar, a tie: level, like the clothes
    if any(e.layer == "hair" for e in extras):  # the hair's own silhouette, in place of the 23 points'
        draw_extras(painter, extras, "hair", pts)
    else:
        _hair(painter, model, pts)
    _ears(painter, model, pose.points, pts, turn)
    _face(painter, pts)
    if painter.has("fringe"):
        _fringe(painter, pts, model.inter_ocular / DRAWN_AT_EYES)
    draw_extras(painter, extras, "face", pts)
    features.nose(painter, pts, mid_y)
    features.eyebrows(painter, model, pts)
    features.eyes(painter, model, pts)
    features.mouth(painter, pts)
    draw_extras(painter, extras, "front", pts)
    return Drawing(width, height, tuple(painter.shapes), title=model.name, rotation=pose.roll,
                   pivot=to_canvas.apply(pivot_model))


def _hair(painter: Painter, model: FaceModel, pts: Mapping[str, Point]) -> None:
    outline = [pts[name] for name in HAIR_POINTS]
    passes = model.parameters.hair_smoothing
    if passes:
        outline = corner_cut(outline, passes, closed=True)
    painter.add("hair", "hair-outline", "hair", partial(polyline, points=outline, closed=True))
    top = [pts[f"hair.{i}"] for i in range(6, 13)]
    centre = (pts["11.1"][0], (pts["11.1"][1] + pts["hair.9"][1]) / 2.0)
    if painter.has("sheen"):  # a highlight along the crown gives the hair volume
        inset = [_towards(p, centre, 0.22) for p in corner_cut(top, 1)[1:-1]]
        line(painter, "hair", "hair-sheen", "sheen", inset, weight=1.0)
    if painter.has("parting"):  # from the crown down to the hairline above the right brow
        crown = _towards(pts["hair.8"], centre, 0.15)
        end = _towards(pts["11.2a"], centre, -0.08)
        bend = _towards(((crown[0] + end[0]) / 2.0, (crown[1] + end[1]) / 2.0), centre, -0.12)
        line(painter, "hair", "hair-parting", "parting", corner_cut([crown, bend, end], 1), start=0.0, end=0.7)


def _fringe(painter: Painter, pts: Mapping[str, Point], u: float) -> None:
    """A side-swept fringe over the forehead, from the crown's front to the right temple, by corner cutting.

    ``u`` scales the offsets (drawn for an eye distance of :data:`DRAWN_AT_EYES`) to the model's.
    """
    (x1, y1), (x2, y2), (x2a, y2a) = pts["11.1"], pts["11.2"], pts["11.2a"]
    x3a, y3a = pts["11.3a"]
    cheek_y = pts["10.10"][1]
    loop = [
        (x3a + 6.0 * u, y3a - 12.0 * u), (x1, y1 - 10.0 * u), (x2a - 4.0 * u, y2a - 8.0 * u), (x2, y2),
        (x2 + 4.0 * u, y2 + 0.15 * (cheek_y - y2)), (x2 + 0.4 * (x1 - x2), y2a + 24.0 * u), (x1 + 10.0 * u, y1 + 22.0 * u),
        (x3a - 6.0 * u, y3a + 8.0 * u),
    ]
    outline = corner_cut(loop, FRINGE_PASSES, closed=True)  # cut like the hair it belongs to
    painter.add("fringe", "hair-fringe", "fringe", partial(polyline, points=outline, closed=True))


def _ears(painter: Painter, model: FaceModel, neutral: Mapping[str, Point], pts: Mapping[str, Point],
          turn: float) -> None:
    for part, top, lobe, side in (("right-ear", "10.2", "10.8", -1.0), ("left-ear", "10.1", "10.7", 1.0)):
        a = ear_anchor(model, neutral, top, lobe, side, turn)
        (xt, yt), (xl, yl) = pts[top], pts[lobe]
        out, h = xt - a[0], yl - yt  # the ear's reach beyond A (signed) and its height
        crest = (xt - EAR_CREST[0] * out, yt - EAR_CREST[1] * h)  # rounds the top
        rim = (xt + EAR_RIM[0] * out, yt + EAR_RIM[1] * h)  # the outer rim bows out on its way down
        lobe_round = (xl + EAR_LOBE[0] * out, yl + EAR_LOBE[1] * h)  # a rounded lobe, not a point
        loop = (a, crest, (xt, yt), rim, lobe_round, (xl, yl), a)
        painter.add(part, f"{part}-outline", "skin", partial(arcs, chain=[loop], closed=True))


def _face(painter: Painter, pts: Mapping[str, Point]) -> None:
    loop = through_bezier([pts[n] for n in CONTOUR], closed=True)
    painter.add("face", "face-contour", "skin", partial(draw_segments, segments=loop, closed=True))


def _neck(painter: Painter, model: FaceModel, pts: Mapping[str, Point], level: Affine) -> None:
    """From under the jaw (moving with the head) down behind the collar (staying with the body)."""
    half = NECK_WIDTH * (pts["2.13"][0] - pts["2.14"][0]) / 2.0
    cx = (pts["2.13"][0] + pts["2.14"][0]) / 2.0
    top_y = pts["10.9"][1]
    bottom_y = float(model.height)
    base_x = model.mid_eye[0]
    waist_y = (top_y + pts["2.1"][1]) / 2.0 + 20.0 * model.inter_ocular / DRAWN_AT_EYES
    left = [(cx - half, top_y), (cx - 0.92 * half, waist_y), level.apply((base_x - 1.1 * half, bottom_y))]
    right = [level.apply((base_x + 1.1 * half, bottom_y)), (cx + 0.92 * half, waist_y), (cx + half, top_y)]

    painter.add("body", "neck", "neck", partial(_sides, left=left, right=[right], back=True))


def _clothes(painter: Painter, model: FaceModel, level: Affine) -> None:
    """The top of the shoulders, level whatever the head does, with a round neckline."""
    m = model.points
    cx, chin_y, bottom = model.mid_eye[0], m["2.1"][1], float(model.height)
    collar = 1.25 * NECK_WIDTH * (m["2.13"][0] - m["2.14"][0]) / 2.0
    shoulder_y = chin_y + SHOULDER_LINE * (bottom - chin_y)
    reach = SHOULDER_WIDTH * (m["10.9"][0] - m["10.10"][0])
    drop = bottom - shoulder_y
    left = [(cx - collar, shoulder_y), (cx - 0.6 * reach, shoulder_y + 0.25 * drop), (cx - reach, bottom)]
    right = [(cx + reach, bottom), (cx + 0.6 * reach, shoulder_y + 0.25 * drop), (cx + collar, shoulder_y)]
    neckline = [(cx + collar, shoulder_y), (cx, shoulder_y + 0.45 * drop), (cx - collar, shoulder_y)]

    painter.add("body", "clothes", "clothes", partial(_sides, left=left, right=[right, neckline], back=False),
                through=level)


def _sides(pen: Pen, left: list[Point], right: list[list[Point]], *, back: bool) -> None:
    """A body part: down its left side, straight across the bottom, up the arcs of ``right``, and
    (``back``) straight across the top; the operations never depend on the coordinates."""
    arcs(pen, [left], closed=False)
    pen.line_to(right[0][0])
    for arc in right:
        for _, c1, c2, p in through_bezier(arc):
            pen.curve_to(c1, c2, p)
    if back:
        pen.line_to(left[0])
    pen.close_path()


def _towards(p: Point, centre: Point, share: float) -> Point:
    return (p[0] + (centre[0] - p[0]) * share, p[1] + (centre[1] - p[1]) * share)
