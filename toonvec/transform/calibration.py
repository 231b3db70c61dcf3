"""Neutral calibration: the image side of the geometric ratio principle.

Measured once, on the neutral frame: eye heights, mouth width and height, lip
heights, the basic mouth point M_image, and the neutral head pose that later
frames are measured against.

The neutral frame is the first frame with a *well-exposed* face unless the
user picks another: a shot that fades in from black shows a face the tracker
finds in the first dark frames, but its landmarks and pupils are off there,
and every later frame would be measured against them (a calm face then reads
as a frown). Frames whose face is darker than ``EXPOSED_SHARE`` of the clip's
median face exposure are passed over; a track without exposures (older track
files) calibrates on its first face frame.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..contracts import Observation, Point, Track
from ..errors import NoFaceError, OptionError
from .headframe import stable_array

#: A face at least this share of the clip's median face exposure counts as well exposed.
EXPOSED_SHARE = 0.9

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
    """Measure the neutral frame: the first with a face, or ``neutral_frame`` (a clip frame index)."""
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
        typical = float(np.median([obs.exposure for obs in faces]))
        return next((obs for obs in faces if obs.exposure >= EXPOSED_SHARE * typical), faces[0])
    for obs in track.frames:
        if obs.index == neutral_frame:
            if not obs.found:
                raise NoFaceError("the chosen neutral frame has no face", path=track.origin, frame=neutral_frame)
            return obs
    first, last = track.frames[0].index, track.frames[-1].index
    raise OptionError("neutral_frame", f"a frame of the track's window ({first}-{last})", neutral_frame,
                      path=track.origin)
