"""The sitting: one photo (or one frame of a clip), the face in it, and whether it can be used.

The face comes from the same tracker a clip goes through (dlib's 68 landmarks named after
FACE_MODEL.md, pupils found in the eyes), so a model built here and a clip tracked later
measure the same points. What a photo cannot give is refused here, in one line naming it:
no face, several faces without ``face`` (a second face at least :data:`OTHER_FACE_SHARE` as wide as
the largest: a face on a poster behind the sitter does not count), a face index past the faces found, eyes closer than
:data:`MIN_EYE_DISTANCE` pixels, a head turned past :data:`MAX_YAW` or rolled past :data:`MAX_ROLL`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..clip import open_clip
from ..contracts import Point
from ..errors import ClipError, NoFaceError, OptionError, UsageError
from ..model.facemodel import MAX_YAW
from .segment import eye_centres

if TYPE_CHECKING:
    from ..tracker.backend import FaceFix

#: Smallest distance between the eye centres, in pixels, a model is built from (a face about
#: 90 px wide; below it the lids and lips are a few pixels each and their measures are noise).
MIN_EYE_DISTANCE = 40.0
#: Head turn (degrees of yaw) past which a photo is warned of; past the largest turn toonvec draws
#: (:data:`~toonvec.model.facemodel.MAX_YAW`) it is refused.
WARN_YAW = 12.0
#: Head roll (degrees) past which a photo is refused; any roll below it is removed.
MAX_ROLL = 35.0
#: A second face at least this share of the first's width counts as another sitter.
OTHER_FACE_SHARE = 0.5
#: Frames of a clip read at most to reach ``frame``.
MAX_FRAME = 100_000


@dataclass(frozen=True, slots=True)
class Sitting:
    """The photo in BGR and the face found in it, in photo pixels (x right, y down)."""

    path: str
    frame: int
    image: np.ndarray
    points: dict[str, Point]
    box: tuple[float, float, float, float]
    yaw: float
    roll: float
    eye_distance: float

    @property
    def grey(self) -> bool:
        """Whether the photo has no colour (every pixel's channels equal, within JPEG noise)."""
        small = self.image[:: max(1, self.image.shape[0] // 200), :: max(1, self.image.shape[1] // 200)].astype(int)
        return bool(np.percentile(small.max(axis=2) - small.min(axis=2), 99) <= 6)


def read_photo(path: str | os.PathLike[str], frame: int = 0) -> tuple[str, np.ndarray]:
    """The BGR image of a still photo, or of frame ``frame`` of a clip."""
    if not (isinstance(frame, int) and 0 <= frame <= MAX_FRAME):
        raise OptionError("frame", f"a whole number from 0 to {MAX_FRAME}", frame)
    with open_clip(path) as clip:
        for decoded in clip:
            if decoded.index == frame:
                return os.fspath(path), decoded.image
            if decoded.index > frame:
                break
    raise ClipError(f"has no frame {frame}", path=path)


def find_face(path: str | os.PathLike[str], *, face: int | None = None, frame: int = 0) -> Sitting:
    """Read the photo and find the sitter: the largest face, or face number ``face`` by size."""
    from ..tracker.dlib import DlibTracker
    from ..tracker.tracking import observe

    if face is not None and not (isinstance(face, int) and 0 <= face <= 1000):
        raise OptionError("face", "a face number, 0 or more", face)
    name, image = read_photo(path, frame)

    tracker = DlibTracker(small_face_every=1)  # one thorough search (both detector scales) per call

    def nth(k: int) -> FaceFix | None:  # the k-th largest face
        tracker.face = k
        tracker.reset()
        return tracker.observe(image)

    chosen = nth(face or 0)
    if chosen is None:
        if face:
            count = next((k for k in range(face) if nth(k) is None), face)
            raise NoFaceError(f"has {count} face{'s' if count != 1 else ''}; there is no face {face} "
                              "(faces are numbered from 0, largest first)", path=name)
        raise NoFaceError("no face found (a frontal face with both eyes visible is needed)", path=name)
    other = nth(1) if face is None else None
    width = chosen.box[2] - chosen.box[0]
    if other is not None and (other.box[2] - other.box[0]) >= OTHER_FACE_SHARE * width:
        raise UsageError("shows several faces; pick one with --face N (0 is the largest)", path=name)
    obs = observe(frame, 0.0, image, chosen)
    points = dict(obs.points)
    distance = obs.eye_distance
    if distance < MIN_EYE_DISTANCE:
        raise UsageError(f"the face is too small: its eyes are {distance:.0f} px apart, at least "
                         f"{MIN_EYE_DISTANCE:.0f} are needed (use a larger photo or crop closer)", path=name)
    roll = eye_line_roll(points)
    if abs(roll) > MAX_ROLL:
        raise UsageError(f"the head is tilted {roll:+.0f} degrees; at most {MAX_ROLL:.0f} can be "
                         "straightened (rotate the photo)", path=name)
    if abs(chosen.yaw) > MAX_YAW:
        raise UsageError(f"the head is turned {chosen.yaw:+.0f} degrees; at most {MAX_YAW:.0f} "
                         "(a frontal photo is needed)", path=name)
    return Sitting(name, frame, image, points, tuple(map(float, chosen.box)), float(chosen.yaw), roll,
                   float(distance))


def eye_line_roll(points: dict[str, Point]) -> float:
    """The roll of the line through the eye centres (mean of each eye's corners), in degrees,
    positive clockwise on screen (y down)."""
    (rx, ry), (lx, ly) = eye_centres(points)
    return math.degrees(math.atan2(ly - ry, lx - rx))
