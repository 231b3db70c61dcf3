"""Drawing an artist's rig for a pose: the art, deformed by its control points.

Each shape's vertices and Bezier handles carry fixed MLS weights over the
control points of its part (:mod:`toonvec.deform`), so a frame is the
pose's points (turned like the built-in drawer's, ``draw.turn``) times the
weights; the operations never change. Per part:

* hair, face contour, ears, nose, brows: their model points;
* eye white, outline and the rest of an eye: its corners and lid middles;
  iris and pupil follow the pupil point and are pulled inside the deformed
  eye white (as the built-in drawer clamps its iris between the lids); a
  blink layer follows the corners and replaces the eye while it is shut;
* mouth: the upper lip follows the outer upper points and the upper inner
  lip, the lower lip the corners, the lower inner lip and 8.2; a shape of
  both (the mouth's inside) splits by which side of the mouth line each
  vertex lies on (on the line: the side its segment runs along, right to
  left for the upper edge, as ``toonvec draw`` writes it); teeth show as
  the built-in drawer shows them. Mouth shapes (visemes) follow the mouth's
  middle; the one the voice cues is shown (:mod:`toonvec.rig.visemes`), else
  the nearest one to the pose's opening and width;
* the body (neck, clothes) and shapes in no part stay put: they do not
  turn, and they are turned back against the head's roll, like the
  built-in drawer's body.

A hidden shape keeps its geometry and gets opacity 0, so the topology stays. A
gradient stays where it was drawn in the head's frame (it turns with the
roll, not with its part's deformation).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..contracts import Drawing, Gradient, Op, PathOp, Point, Pose, Recording, Shape
from ..draw.turn import turned_points
from ..geometry import Affine
from ..deform import mls_weights
from ..model.facemodel import CONTOUR_POINTS, FOLLOW, HAIR_POINTS, NOSE_POINTS, FaceModel
from .controls import BROWS, EYES, contours
from .parts import Member
from .visemes import cued_layer

UPPER = ("8.4", "8.9", "8.1", "8.10", "8.3", "2.2")
LOWER = ("8.4", "2.3", "8.2", "8.3")
OUTER = ("8.4", "8.9", "8.1", "8.10", "8.3", "8.2")
TEETH_EDGE = "teeth-edge"
MOUTH_MIDDLE = "mouth-middle"
#: Teeth show once the lips are this share of the mouth width apart, at most ``TEETH_MAX`` deep
#: (the built-in drawer's measures, so a redrawn template opens like the built-in model).
TEETH_FROM = 0.08
TEETH_MAX = 0.14
#: An eye whose lid gap is below this share of its neutral gap is shut (its blink layer shows).
SHUT = 0.25
#: The parts a photo model's extras become (``toonvec draw`` writes them as layers), and the
#: points each follows, as the built-in drawer binds them.
WORN = {"glasses": FOLLOW["eyes"], "beard": FOLLOW["jaw"], "moustache": FOLLOW["upper-lip"], "goatee": FOLLOW["chin"],
        "stubble": FOLLOW["jaw"], "hat": FOLLOW["head"], "marks": FOLLOW["cheeks"], "lids": FOLLOW["lids"]}
FIXED = {"hair": HAIR_POINTS, "face": CONTOUR_POINTS, "nose": NOSE_POINTS,
         "left-ear": ("10.1", "10.7"), "right-ear": ("10.2", "10.8"), **BROWS, **WORN}


@dataclass(frozen=True, slots=True)
class RiggedShape:
    """One shape of the art, ready to deform: operations, weights over named controls, paint."""

    shape: Shape
    member_part: str | None
    role: str
    ops: tuple[Op, ...]
    controls: tuple[str, ...]
    weights: np.ndarray
    offsets: np.ndarray
    neutral: np.ndarray


def teeth_depth(p: Mapping[str, Point]) -> float:
    """How far the upper teeth show below the upper inner lip (none until the lips part)."""
    width = max(p["8.3"][0] - p["8.4"][0], 1e-9)
    gap = p["2.3"][1] - p["2.2"][1]
    return min(max(0.5 * (gap - TEETH_FROM * width), 0.0), TEETH_MAX * width)


def virtual_points(points: Mapping[str, Point]) -> dict[str, Point]:
    """The controls that are not model points: the teeth's edge and the mouth's middle."""
    p = points
    return {TEETH_EDGE: (p["2.2"][0], p["2.2"][1] + teeth_depth(p)),
            MOUTH_MIDDLE: ((p["8.3"][0] + p["8.4"][0]) / 2, (p["8.3"][1] + p["8.4"][1]) / 2)}


def _flat(rec: Recording) -> tuple[tuple[Op, ...], np.ndarray, np.ndarray]:
    """Operations, their points (N, 2), and the x run of the segment each point belongs to."""
    pts, runs = [], []
    last = (0.0, 0.0)
    ops = tuple(op.op for op in rec)
    for i, op in enumerate(rec):
        if op.op is Op.MOVE_TO:
            nxt = next((o.points[-1] for o in rec[i + 1 :] if o.points), op.points[0])
            run = nxt[0] - op.points[0][0]
        elif op.points:
            run = op.points[-1][0] - last[0]
        for p in op.points:
            pts.append(p)
            runs.append(run)
        if op.points:
            last = op.points[-1]
    return ops, np.asarray(pts, dtype=float).reshape(-1, 2), np.asarray(runs, dtype=float)


def _controls_for(member: Member, has_lips: bool) -> tuple[tuple[str, ...], tuple[str, ...] | None]:
    """The control names of a member's vertices: (above the mouth line or everywhere, below it or None)."""
    part, role = member.part, member.role
    if part in FIXED:
        return FIXED[part], None
    if part in EYES:
        outer, upper, inner, lower, pupil = EYES[part]
        if role in ("iris", "pupil", "shine"):
            return (pupil,), None
        if role == "blink":
            return (outer, inner), None
        return (outer, upper, inner, lower), None
    if role.startswith("viseme:"):
        return (MOUTH_MIDDLE,), None
    if role == "upper-lip":
        return UPPER, None
    if role == "lower-lip":
        return LOWER, None
    if role == "teeth":
        return UPPER, ("8.4", TEETH_EDGE, "8.3")
    if not has_lips and role == "other":
        return OUTER, None
    return UPPER, LOWER


def rig_shapes(members: Sequence[Member], shapes: Sequence[Shape], points: Mapping[str, Point]) -> tuple[RiggedShape, ...]:
    """Weights for every shape, against the model's neutral ``points``."""
    controls = {**points, **virtual_points(points)}
    has_lips = any(m.role in ("upper-lip", "lower-lip", "inside") for m in members)
    line = (points["2.2"][1] + points["2.3"][1]) / 2
    tie = 1e-3 * max(points["8.3"][0] - points["8.4"][0], 1.0)
    out = []
    for member, shape in zip(members, shapes):
        ops, pts, runs = _flat(member.shape.path)
        if member.part in (None, "body") or len(pts) == 0:
            out.append(RiggedShape(shape, None, member.role, ops, (), np.zeros((len(pts), 0)), pts, pts))
            continue
        above, below = _controls_for(member, has_lips)
        names = tuple(dict.fromkeys(above + (below or ())))
        weights = np.zeros((len(pts), len(names)))
        offsets = np.zeros_like(pts)
        upper_side = np.ones(len(pts), dtype=bool)
        if below is not None:
            upper_side = (pts[:, 1] < line - tie) | ((np.abs(pts[:, 1] - line) <= tie) & (runs < 0))
        for side, chosen in ((upper_side, above), (~upper_side, below)):
            if chosen is None or not side.any():
                continue
            w, c = mls_weights(pts[side], np.array([controls[n] for n in chosen]))
            cols = np.array([names.index(n) for n in chosen])
            weights[np.ix_(np.flatnonzero(side), cols)] = w
            offsets[side] = c
        out.append(RiggedShape(shape, member.part, member.role, ops, names, weights, offsets, pts))
    return tuple(out)


@dataclass(frozen=True, slots=True)
class RigArtwork:
    """An artist's drawing rigged to a face model: what :func:`toonvec.draw.draw_face` draws for it."""

    shapes: tuple[RiggedShape, ...]
    neutral: Mapping[str, Point]
    #: Iris and pupil shapes (by index) and the eye whites they stay inside.
    clips: Mapping[int, tuple[int, ...]]
    #: Each mouth shape's (height over width, width) as drawn, and the one drawn as the rest pose.
    mouths: Mapping[str, tuple[float, float]]
    rest_mouth: str

    def draw(self, model: FaceModel, pose: Pose, size: int | None) -> Drawing:
        scale = 1.0 if size is None else size / model.width
        width, height = round(model.width * scale), round(model.height * scale)
        turned = turned_points(model, pose.points, pose.turn)
        controls = {**turned, **virtual_points(turned)}
        mid_x, mid_y = model.mid_eye
        pivot = (mid_x, (mid_y + model.points["2.1"][1]) / 2.0)
        level = Affine.rotation(-pose.roll, pivot)
        moved = [self._moved(s, controls, level) for s in self.shapes]
        hidden = self._hidden(controls, pose.viseme)
        for i, whites in self.clips.items():
            moved[i] = _inside(moved[i], [self._recording(self.shapes[j], moved[j]) for j in whites])
        out = []
        for s, pts in zip(self.shapes, moved):
            shape = replace(s.shape, path=self._recording(s, pts * scale), stroke_width=s.shape.stroke_width * scale,
                            fill_gradient=_scaled(s.shape.fill_gradient, scale),
                            stroke_gradient=_scaled(s.shape.stroke_gradient, scale))
            if s.shape.name in hidden:
                shape = replace(shape, opacity=0.0)
            out.append(shape)
        return Drawing(width, height, tuple(out), title=model.name, rotation=pose.roll,
                       pivot=(pivot[0] * scale, pivot[1] * scale))

    @staticmethod
    def _moved(s: RiggedShape, controls: Mapping[str, Point], level: Affine) -> np.ndarray:
        if not s.controls:  # stays put on the canvas: undo the head's roll
            return s.neutral @ np.array([[level.a, level.b], [level.c, level.d]]) + (level.e, level.f)
        q = np.array([controls[n] for n in s.controls], dtype=float)
        return s.weights @ q + s.offsets

    @staticmethod
    def _recording(s: RiggedShape, pts: np.ndarray) -> Recording:
        out, k = [], 0
        flat = pts.tolist()  # Python floats at once, not a conversion per coordinate
        for op in s.ops:
            n = op.arity
            out.append(PathOp(op, tuple(map(tuple, flat[k : k + n]))))
            k += n
        return tuple(out)

    def _hidden(self, controls: Mapping[str, Point], cue: str = "") -> set[str]:
        """Names of the shapes not shown this frame: a shut eye under its blink, the visemes not chosen."""
        hidden: set[str] = set()
        for part, (_, upper, _, lower, _) in EYES.items():
            blinks = [s for s in self.shapes if s.member_part == part and s.role == "blink"]
            if not blinks:
                continue
            gap = math.dist(controls[upper], controls[lower]) / max(math.dist(self.neutral[upper], self.neutral[lower]), 1e-9)
            shut = gap < SHUT
            for s in self.shapes:
                if s.member_part == part and (s.role == "blink") != shut:
                    hidden.add(s.shape.name)
        if self.mouths:
            chosen = (cue and cued_layer(cue, self.mouths, self.rest_mouth)) or self._viseme(controls)
            hidden.update(s.shape.name for s in self.shapes if s.role.startswith("viseme:") and s.role != chosen)
        return hidden

    def _viseme(self, controls: Mapping[str, Point]) -> str:
        """The mouth shape nearest the pose's opening (over its width) and width, both from neutral."""
        def opening(p: Mapping[str, Point]) -> tuple[float, float]:
            width = max(p["8.3"][0] - p["8.4"][0], 1e-9)
            return (p["2.3"][1] - p["2.2"][1]) / width, width

        (o, w), (o0, w0) = opening(controls), opening(self.neutral)
        rest = self.mouths[self.rest_mouth]
        return min(self.mouths, key=lambda r: ((self.mouths[r][0] - rest[0]) - (o - o0)) ** 2
                   + (self.mouths[r][1] / rest[1] - w / w0) ** 2)


def _scaled(gradient: Gradient | None, scale: float) -> Gradient | None:
    """A gradient on the canvas drawn ``scale`` times the model's size (it stays where it was drawn)."""
    if gradient is None or scale == 1.0:
        return gradient
    return gradient.mapped(lambda p: (p[0] * scale, p[1] * scale))


def eye_clips(shapes: Sequence[RiggedShape]) -> dict[int, tuple[int, ...]]:
    """Each iris and pupil and the shapes bounding it: its eye's white, else the eye's other shapes."""
    out = {}
    for i, s in enumerate(shapes):
        if s.role not in ("iris", "pupil", "shine"):
            continue
        same = [j for j, o in enumerate(shapes) if o.member_part == s.member_part]
        whites = [j for j in same if shapes[j].role == "white"]
        bound = whites or [j for j in same if shapes[j].role == "other"]
        if bound:
            out[i] = tuple(bound)
    return out


def _inside(pts: np.ndarray, whites: Sequence[Recording]) -> np.ndarray:
    """Points pulled inside the eye white: x into its span, y between its top and bottom there."""
    polys = [c for rec in whites for c in contours(rec, steps=12)]
    if not polys:
        return pts
    edge = np.vstack(polys)
    lo, hi = edge[:, 0].min(), edge[:, 0].max()
    out = pts.copy()
    out[:, 0] = np.clip(out[:, 0], lo, hi)
    # Every point against every edge at once: where the vertical line through the point crosses
    # the edge, the white's y there; the point's y is held between the lowest and highest of them.
    x = out[:, 0, None]
    top, bottom = np.full(len(out), np.inf), np.full(len(out), -np.inf)
    for a in polys:
        b = np.roll(a, -1, axis=0)
        hit = ((a[:, 0] - x) * (b[:, 0] - x) <= 0) & (a[:, 0] != b[:, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            ys = a[:, 1] + (x - a[:, 0]) / (b[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
        top = np.minimum(top, np.where(hit, ys, np.inf).min(axis=1))
        bottom = np.maximum(bottom, np.where(hit, ys, -np.inf).max(axis=1))
    crossed = top <= bottom
    out[crossed, 1] = np.minimum(np.maximum(out[crossed, 1], top[crossed]), bottom[crossed])
    return out
