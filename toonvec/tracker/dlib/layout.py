"""dlib's 68 landmarks (iBUG 300-W order): their FACE_MODEL names, eyes and rigid points.

Only the dlib backend knows these numbers; it hands the rest of toonvec named points, eye
contours and rigid points (:class:`toonvec.tracker.backend.FaceFix`).

Left and right are the *subject's* (MPEG-4), so the subject's right eye is on the image's
left. dlib numbers its points from the image's left. The map (a name from the mean of the
listed indices):

=========  ==========  ===================================================================
group      name        dlib index
=========  ==========  ===================================================================
eyes       3.8 / 3.12  36 / 39: right eye (image left) outer / inner corner
           3.2 / 3.4   mean(37, 38) / mean(40, 41): right upper / lower lid middle
           3.11 / 3.7  42 / 45: left eye (image right) inner / outer corner
           3.1 / 3.3   mean(43, 44) / mean(46, 47): left upper / lower lid middle
           3.6 / 3.5   right / left pupil: not a dlib point; ``pupils.py`` finds them
mouth      8.4 / 8.3   48 / 54: right (image-left) / left mouth corner
           8.1 / 8.2   51 / 57: outer upper / lower lip middle
           8.9 / 8.10  50 / 52: right / left upper-lip peak
           2.2 / 2.3   62 / 66: inner upper / lower lip middle
brows      4.2 4.4     21 19: right brow inner, middle
           4.4a 4.6    18 17: right brow between middle and outer, outer
           4.1 4.3     22 24: left brow inner, middle
           4.3a 4.5    25 26: left brow between middle and outer, outer
nose       9.3 / 9.15  30 / 33: tip / bottom middle
           9.2 / 9.1   31 / 35: right / left nostril wing
           9.4 / 9.5   32 / 34: right / left end of the nose bottom
contour    2.1         8: chin
           2.14 / 2.13 3 / 13: right / left jaw angle
           10.10/10.9  0 / 16: right / left face border at ear height
=========  ==========  ===================================================================

dlib gives no hairline (11.x), ears (10.1/10.2/10.7/10.8) or nose-bone sides (9.6, 9.13,
9.14); those stay with the face model. Sides for 2.13/2.14 and 10.9/10.10 follow MPEG-4's
"odd is left" numbering, which matches the seed's drawing arcs (11.3, 10.9, 2.13 on one side).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from toonvec.contracts import Point

LANDMARK_COUNT = 68

#: FACE_MODEL name -> the dlib indices whose mean is that point.
DLIB_TO_NAMES: Mapping[str, tuple[int, ...]] = {
    # eyes
    "3.8": (36,), "3.12": (39,), "3.2": (37, 38), "3.4": (40, 41),
    "3.11": (42,), "3.7": (45,), "3.1": (43, 44), "3.3": (46, 47),
    # mouth
    "8.4": (48,), "8.3": (54,), "8.1": (51,), "8.2": (57,), "8.9": (50,), "8.10": (52,),
    "2.2": (62,), "2.3": (66,),
    # brows
    "4.2": (21,), "4.4": (19,), "4.4a": (18,), "4.6": (17,),
    "4.1": (22,), "4.3": (24,), "4.3a": (25,), "4.5": (26,),
    # nose
    "9.3": (30,), "9.15": (33,), "9.2": (31,), "9.1": (35,), "9.4": (32,), "9.5": (34,),
    # contour
    "2.1": (8,), "2.14": (3,), "2.13": (13,), "10.10": (0,), "10.9": (16,),
}

#: Every FACE_MODEL name is the mean of one or two dlib points: a first and a last index.
_FIRST = tuple(v[0] for v in DLIB_TO_NAMES.values())
_LAST = tuple(v[-1] for v in DLIB_TO_NAMES.values())

#: The six dlib points around each eye, in dlib's order (corner, two upper, corner, two lower):
#: the eye contour the pupil finder expects.
RIGHT_EYE = (36, 37, 38, 39, 40, 41)
LEFT_EYE = (42, 43, 44, 45, 46, 47)

#: Landmarks that move with the skull, not with the jaw or lips: brows, nose, eyes.
RIGID = tuple(range(17, 48))


def named_points(landmarks: np.ndarray) -> dict[str, Point]:
    """FACE_MODEL points from a (68, 2) landmark array (pupils are added elsewhere)."""
    if landmarks.shape != (LANDMARK_COUNT, 2):
        raise ValueError(f"expected (68, 2) landmarks, got {landmarks.shape}")
    table = ((landmarks[list(_FIRST)] + landmarks[list(_LAST)]) * 0.5).tolist()
    return {name: (xy[0], xy[1]) for name, xy in zip(DLIB_TO_NAMES, table)}


def eye_centres(landmarks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centres (mean of the six points) of the subject's left and right eye."""
    return landmarks[list(LEFT_EYE)].mean(axis=0), landmarks[list(RIGHT_EYE)].mean(axis=0)


def inter_ocular(landmarks: np.ndarray) -> float:
    """Distance between the two eye centres: the face's unit of length."""
    left, right = eye_centres(landmarks)
    return float(np.hypot(*(left - right)))
