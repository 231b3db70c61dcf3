"""The face model transformer: seed Algorithms 2.1 and 2.2, brows, gaze, roll and turn.

Every displacement is measured in the head-fixed frame (see ``headframe``)
relative to the neutral frame, scaled by the geometric ratio principle, and
added to the model's own neutral point. That "delta form" equals the seed's
formulas whenever the model's points agree with its parameters, and maps the
neutral frame exactly onto the model's neutral pose in every case.

* Eyes (Alg. 2.1): openness ``o = h / H_eye``; ``h' = o * H'eye``; the lids
  sit symmetrically about the model's lid midpoint (the model's pupil), the
  model's own lid gap scaled by ``h' / H'eye``. dlib never reports a shut eye
  as shut (about a third of the open height remains), so openness at or below
  ``closed_eye_ratio`` reads as closed and the range above it is stretched
  linearly (0 turns this off and gives the seed's plain ratio). A blink
  (``blinks``) closes the lids further by its closure: a blink the landmarks
  show as a squint is drawn shut.
* Mouth (Alg. 2.2, corrected): width by W'mouth/W_mouth about the basic
  mouth point; every vertical displacement by H'mouth/H_mouth; the upper-lip
  peaks keep their share of the width; upper and lower lips never cross, and
  the lips keep part of their thickness. The *opening* is then set apart:
  the cartoon's inner-lip gap, as a share of its mouth width, is the person's
  (gap over width, measured beyond the neutral frame's, stretched so the
  full range survives): scaling by H'mouth/H_mouth alone under-plays a mouth
  whose model is taller or shorter than the person's. The jaw takes
  ``jaw_share`` of the change (the lower lip), the upper lip the rest.
* Brows rise and fall (vertical displacement only: sideways brow motion in
  the image comes from yaw, which Algorithm 2.4 already draws) by the ratio of
  the eye distances; pupils move with gaze by the ratio of the eye widths,
  limited to ``gaze_limit`` of the eye.
* Roll: the head-frame rotation; turn ``t``: yaw from the neutral yaw, with
  the model's ``max_turn`` reached at ``degrees_for_max_turn``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from ..contracts import Observation, Point, Pose
from ..model.facemodel import MAX_YAW, FaceModel
from ..tracker.measures import mouth_ratio
from ..tracker.reliability import ReliabilitySettings
from .calibration import Calibration
from .headframe import to_head_frame

MOUTH_OUTER = ("8.1", "8.2", "8.3", "8.4", "8.9", "8.10")
BROWS = ("4.1", "4.2", "4.3", "4.4", "4.3a", "4.4a", "4.5", "4.6")


@dataclass(frozen=True, slots=True)
class TransformSettings:
    """Knobs of the transformer (the CLI exposes the useful ones)."""

    closed_eye_ratio: float = 0.3
    degrees_for_max_turn: float = MAX_YAW
    gaze_limit: float = 0.3
    #: Frames without a face hold the last pose this long, then ease to neutral over ``ease_seconds``.
    hold_seconds: float = 0.25
    ease_seconds: float = 0.5
    #: Smallest lip thickness kept, as a share of the model's.
    min_lip_share: float = 0.3
    #: Share of a change in the mouth's opening the lower lip makes (the jaw drops).
    jaw_share: float = 0.65
    #: How dark, unsure and just-found faces are eased (see ``reliability``).
    reliability: ReliabilitySettings = field(default_factory=ReliabilitySettings)


class FaceTransformer:
    """Turns one observation into the model's control points (a :class:`Pose`)."""

    def __init__(self, model: FaceModel, calibration: Calibration, settings: TransformSettings | None = None) -> None:
        self.model = model
        self.calibration = calibration
        self.settings = settings or TransformSettings()
        m, c = model.points, calibration
        mp = model.parameters
        self._mouth_x = mp.mouth_point[0]
        self._rx = mp.mouth_width / c.mouth_width
        self._ry = mp.mouth_height / c.mouth_height
        model_eye_w = (_dist(m["3.8"], m["3.12"]) + _dist(m["3.7"], m["3.11"])) / 2.0
        self._gaze_scale = model_eye_w / c.eye_width
        self._gaze_box = (self.settings.gaze_limit * model_eye_w, self.settings.gaze_limit * mp.eye_height)
        self._brow_scale = model.inter_ocular / c.inter_ocular
        self._mouth_ratio0 = min(mouth_ratio(c.points), 0.9)
        self._model_ratio0 = (m["2.3"][1] - m["2.2"][1]) / mp.mouth_width if mp.mouth_width > 0 else 0.0

    def neutral(self) -> Pose:
        return Pose(self.model.points)

    def pose(self, obs: Observation, closure: float = 0.0) -> Pose:
        """The model pose for a frame with a face; ``closure`` (0..1) shuts the lids that far further."""
        pts, fit = to_head_frame(obs.points, self.calibration.stable)
        out = dict(self.model.points)
        self._eyes(pts, out, min(max(closure, 0.0), 1.0))
        self._mouth(pts, out)
        self._brows(pts, out)
        s = self.settings
        yaw = -(obs.yaw - self.calibration.yaw) * MAX_YAW / s.degrees_for_max_turn  # positive faces image-left
        return Pose(out, turn=self.model.turn_for_yaw(yaw), roll=-fit.angle)

    def _eyes(self, pts: Mapping[str, Point], out: dict[str, Point], closure: float) -> None:
        m, c = self.model.points, self.calibration
        cut = self.settings.closed_eye_ratio
        for upper, lower, pupil, outer, inner, neutral_h in (
            ("3.2", "3.4", "3.6", "3.8", "3.12", c.eye_height_right),
            ("3.1", "3.3", "3.5", "3.7", "3.11", c.eye_height_left),
        ):
            openness = _dist(pts[upper], pts[lower]) / neutral_h
            opened = min(max((openness - cut) / (1.0 - cut), 0.0), 1.6) * (1.0 - closure)
            gap = m[lower][1] - m[upper][1]
            shut = gap * (1.0 - opened) / 2.0
            out[upper] = (m[upper][0], m[upper][1] + shut)
            out[lower] = (m[lower][0], m[lower][1] - shut)
            centre = _mid(pts[outer], pts[inner])
            centre0 = _mid(c.points[outer], c.points[inner])
            dx = (pts[pupil][0] - centre[0]) - (c.points[pupil][0] - centre0[0])
            dy = (pts[pupil][1] - centre[1]) - (c.points[pupil][1] - centre0[1])
            bx, by = self._gaze_box
            dx = max(-bx, min(bx, dx * self._gaze_scale))
            dy = max(-by, min(by, dy * self._gaze_scale))
            out[pupil] = (m[pupil][0] + dx, m[pupil][1] + dy)

    def _mouth(self, pts: Mapping[str, Point], out: dict[str, Point]) -> None:
        m, c = self.model.points, self.calibration
        w_model = self.model.parameters.mouth_width
        w = (pts["8.3"][0] - pts["8.4"][0]) * self._rx
        widen = (w - w_model) / 2.0
        stretch = w / w_model if w_model > 0 else 1.0

        def dy(name: str) -> float:
            return (pts[name][1] - c.points[name][1]) * self._ry

        xm = self._mouth_x
        out["8.4"] = (m["8.4"][0] - widen, m["8.4"][1] + dy("8.4"))
        out["8.3"] = (m["8.3"][0] + widen, m["8.3"][1] + dy("8.3"))
        for peak in ("8.9", "8.10"):
            out[peak] = (xm + (m[peak][0] - xm) * stretch, m[peak][1] + dy(peak))
        for name in ("8.1", "8.2", "2.2", "2.3"):
            out[name] = (m[name][0], m[name][1] + dy(name))
        self._opening(pts, out, w)
        # Keep the mouth a mouth: lips never cross and keep part of their thickness.
        share = self.settings.min_lip_share
        upper_min = share * (m["2.2"][1] - m["8.1"][1])
        lower_min = share * (m["8.2"][1] - m["2.3"][1])
        y81 = out["8.1"][1]
        y22 = max(out["2.2"][1], y81 + upper_min)
        y23 = max(out["2.3"][1], y22)
        y82 = max(out["8.2"][1], y23 + lower_min)
        out["2.2"], out["2.3"], out["8.2"] = (m["2.2"][0], y22), (m["2.3"][0], y23), (m["8.2"][0], y82)
        for peak in ("8.9", "8.10"):
            out[peak] = (out[peak][0], min(out[peak][1], y22 - upper_min))

    def _opening(self, pts: Mapping[str, Point], out: dict[str, Point], width: float) -> None:
        """Set the inner-lip gap to the person's share of the mouth width (see the module docstring)."""
        p0, m0 = self._mouth_ratio0, self._model_ratio0
        p = mouth_ratio(pts)
        share = m0 * p / p0 if p < p0 else m0 + (p - p0) * (1.0 - m0) / (1.0 - p0)
        set_opening(out, share * width, self.settings.jaw_share)

    def _brows(self, pts: Mapping[str, Point], out: dict[str, Point]) -> None:
        m, c, s = self.model.points, self.calibration, self._brow_scale
        for name in BROWS:
            out[name] = (m[name][0], m[name][1] + (pts[name][1] - c.points[name][1]) * s)


def set_opening(points: dict[str, Point], gap: float, jaw_share: float) -> None:
    """Move the lips apart (or together) until the inner-lip gap is ``gap``; the jaw takes ``jaw_share``."""
    change = gap - (points["2.3"][1] - points["2.2"][1])
    down, up = change * jaw_share, change * (1.0 - jaw_share)
    for name in ("2.3", "8.2"):
        points[name] = (points[name][0], points[name][1] + down)
    for name in ("2.2", "8.1", "8.9", "8.10"):
        points[name] = (points[name][0], points[name][1] - up)


def blend(a: Pose, b: Pose, weight: float) -> Pose:
    """``a`` moved towards ``b`` by ``weight`` in [0, 1]."""
    w = min(max(weight, 0.0), 1.0)
    pts = {k: (ax + (b.points[k][0] - ax) * w, ay + (b.points[k][1] - ay) * w) for k, (ax, ay) in a.points.items()}
    return Pose(pts, turn=a.turn + (b.turn - a.turn) * w, roll=a.roll + (b.roll - a.roll) * w,
                viseme=a.viseme if w < 0.5 else b.viseme)


def _dist(a: Point, b: Point) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def _mid(a: Point, b: Point) -> Point:
    return ((a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0)
