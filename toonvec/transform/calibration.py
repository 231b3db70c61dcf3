"""Neutral calibration: the image side of the geometric ratio principle.

Measured once, on the neutral frame: eye heights, mouth width and height, lip
heights, the basic mouth point M_image, and the neutral head pose that later
frames are measured against.

The neutral frame is a *well-exposed* face with the mouth closed and the eyes
open, unless the user picks another (``neutral_frame``). Every later frame is
measured against it, so a calibration on parted lips hides every smaller
opening, and one on a half-blink makes every open eye look wide:

* a shot that fades in from black shows a face the tracker finds in the first
  dark frames, but its landmarks and pupils are off there (a calm face then
  reads as a frown): faces darker than ``tracker.reliability.EXPOSED_SHARE`` of the clip's median
  face exposure are passed over (a track without exposures, an older track
  file, keeps them all);
* eyes count as open at ``OPEN_SHARE`` of the clip's typical open level (a
  high percentile of the lid-gap/eye-width ratio) or more;
* of those, the frame whose mouth stays closed with its neighbours (the
  largest inner-lip gap/mouth width ratio over the frame and the face frames
  beside it, so a mouth passing through closed mid-word does not win) is the
  neutral one; within ``MOUTH_TIE`` of the best, the earliest.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..contracts import Observation, Point, Track
from ..errors import NoFaceError, OptionError
from ..tracker.measures import eyes_ratio, mouth_ratio
from ..tracker.reliability import well_exposed
from .headframe import stable_array

#: Eyes at least this share of the clip's open level (``OPEN_PERCENTILE``) count as open.
OPEN_SHARE = 0.9
OPEN_PERCENTILE = 75.0
#: Mouth ratios (inner gap / width) this close to the most closed one count as a tie.
MOUTH_TIE = 0.01

#: Everything the transformer reads from an observation.
REQUIRED = (
    "3.1", "3.2", "3.3", "3.4", "3.5", "3.6", "3.7", "3.8", "3.11", "3.12",
    "8.1", "8.2", "8.3", "8.4", "8.9", "8.10", "2.2", "2.3",
    "4.1", "4.2", "4.3", "4.4", "4.3a", "4.4a", "4.5", "4.6",
    "9.15", "9.4", "9.5",
)  # fmt: skip


@dataclass(frozen=True, slots=True)
class Calibration:
    """Image-side measurements of the neutral frame, in image pixels.

    ``eye_height_right``/``eye_height_left`` are H_eye for each eye (the
    neutral h1 and h2), ``mouth_point`` is M_image (midpoint of the inner lips),
    ``eye_width`` the mean corner-to-corner eye width, ``inter_ocular`` the
    distance of the two eye centres.
    """

    frame: int
    points: Mapping[str, Point]
    stable: np.ndarray
    eye_height_right: float
    eye_height_left: float
    mouth_width: float
    mouth_height: float
    upper_lip_height: float
    lower_lip_height: float
    mouth_point: Point
    eye_width: float
    inter_ocular: float
    yaw: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "points", MappingProxyType(dict(self.points)))


def _dist(a: Point, b: Point) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def calibrate(track: Track, *, neutral_frame: int | None = None) -> Calibration:
    """Measure the neutral frame: closed mouth and open eyes (module docstring), or ``neutral_frame``."""
    obs = _neutral_observation(track, neutral_frame)
    missing = [name for name in REQUIRED if name not in obs.points]
    if missing:
        raise NoFaceError(f"the neutral frame lacks points {missing[:4]}", path=track.origin, frame=obs.index)
    p = obs.points
    mouth_point = ((p["8.3"][0] + p["8.4"][0]) / 2.0, (p["2.2"][1] + p["2.3"][1]) / 2.0)
    upper = mouth_point[1] - (p["8.9"][1] + p["8.10"][1]) / 2.0
    lower = p["8.2"][1] - mouth_point[1]
    centre_r = np.mean([p["3.8"], p["3.12"]], axis=0)
    centre_l = np.mean([p["3.7"], p["3.11"]], axis=0)
    floor = 1e-3 * max(_dist(tuple(centre_r), tuple(centre_l)), 1.0)
    return Calibration(
        frame=obs.index,
        points=p,
        stable=stable_array(p),
        eye_height_right=max(_dist(p["3.2"], p["3.4"]), floor),
        eye_height_left=max(_dist(p["3.1"], p["3.3"]), floor),
        mouth_width=max(p["8.3"][0] - p["8.4"][0], floor),  # Alg. 2.2 measures x only
        mouth_height=max(upper + lower, floor),
        upper_lip_height=upper,
        lower_lip_height=lower,
        mouth_point=mouth_point,
        eye_width=max((_dist(p["3.8"], p["3.12"]) + _dist(p["3.7"], p["3.11"])) / 2.0, floor),
        inter_ocular=max(float(np.hypot(*(centre_r - centre_l))), floor),
        yaw=obs.yaw,
    )


def _neutral_observation(track: Track, neutral_frame: int | None) -> Observation:
    if neutral_frame is None:
        faces = [obs for obs in track.frames if obs.found]
        if not faces:
            raise NoFaceError("no frame has a face to calibrate on", path=track.origin)
        return choose_neutral(track.frames)
    for obs in track.frames:
        if obs.index == neutral_frame:
            if not obs.found:
                raise NoFaceError("the chosen neutral frame has no face", path=track.origin, frame=neutral_frame)
            return obs
    first, last = track.frames[0].index, track.frames[-1].index
    raise OptionError("neutral_frame", f"a frame of the track's window ({first}-{last})", neutral_frame,
                      path=track.origin)


def choose_neutral(frames: tuple[Observation, ...]) -> Observation:
    """The well-exposed face frame with the mouth closed and the eyes open (see the module docstring)."""
    exposed = well_exposed(frames)
    usable = [k for k, ok in enumerate(exposed) if ok and all(n in frames[k].points for n in REQUIRED)]
    if not usable:
        return next(obs for obs in frames if obs.found)
    eyes = {k: eyes_ratio(frames[k].points) for k in usable}
    mouth = {k: mouth_ratio(frames[k].points) for k in usable}
    open_level = float(np.percentile(list(eyes.values()), OPEN_PERCENTILE))
    candidates = [k for k in usable if eyes[k] >= OPEN_SHARE * open_level] or usable

    def held(k: int) -> float:  # the mouth over the frame and its face-frame neighbours
        return max(mouth[j] for j in (k - 1, k, k + 1) if j in mouth)

    best = min(held(k) for k in candidates)
    return frames[next(k for k in candidates if held(k) <= best + MOUTH_TIE)]
