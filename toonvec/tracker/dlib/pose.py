"""Head yaw, pitch and roll from the 68 landmarks alone (no 3-D face data).

* Roll is the angle of the line through the two eye centres (clockwise on screen > 0).
* Yaw: with the roll taken out, the nose bridge and tip (dlib 27-30) sit off the middle of
  the face's silhouette (contour pairs 0/16, 1/15, 2/14) when the head turns. Modelling the
  head as a cylinder whose silhouette half-width is ``w`` and whose nose bridge stands
  ``NOSE_DEPTH * w`` from its axis, the offset is ``NOSE_DEPTH * w * sin(yaw)``. Yaw > 0 when
  the nose moves towards the image's right.
* Pitch: the nose tip (30) moves along the eye-to-mouth axis when the head nods, while the
  eyes and mouth corners, nearly in one plane, do not. Its position on that axis, relative
  to ``LEVEL_NOSE_RATIO`` (the ratio for a level head) and scaled by the nose's depth, gives
  the angle; pitch > 0 when the nose turns down. Mouth corners are used, not the lips, so
  speech does not read as nodding.

Both models are deliberately coarse: they are monotonic and smooth in the landmarks, which is
what a cartoon's head turn needs; absolute angles are approximate (several degrees).
"""

from __future__ import annotations

import math

import numpy as np

from toonvec.tracker.dlib.layout import LEFT_EYE, RIGHT_EYE

#: Nose bridge distance from the head's vertical axis, in silhouette half-widths.
NOSE_DEPTH = 1.25
#: Nose-tip position between eye line (0) and mouth-corner line (1) for a level head, as
#: dlib places these points on frontal faces (0.36-0.38 on the test clip's speaker).
LEVEL_NOSE_RATIO = 0.37
#: Nose tip depth in front of the eye-mouth plane, in eye-to-mouth distances.
NOSE_TIP_DEPTH = 0.55

_CONTOUR_PAIRS = ((0, 16), (1, 15), (2, 14))
_NOSE_MIDLINE = (27, 28, 29, 30)


def head_pose(landmarks: np.ndarray) -> tuple[float, float, float]:
    """(yaw, pitch, roll) in degrees for a (68, 2) landmark array."""
    right_eye = landmarks[list(RIGHT_EYE)].mean(axis=0)  # image left
    left_eye = landmarks[list(LEFT_EYE)].mean(axis=0)  # image right
    dx, dy = left_eye - right_eye
    roll = math.atan2(dy, dx)
    cos_r, sin_r = math.cos(roll), math.sin(roll)
    origin = (left_eye + right_eye) / 2.0
    # Rotate by -roll about the eye midpoint: the eye line becomes horizontal.
    rel = landmarks - origin
    upright = np.column_stack((rel[:, 0] * cos_r + rel[:, 1] * sin_r, -rel[:, 0] * sin_r + rel[:, 1] * cos_r))

    mids = [(upright[a, 0] + upright[b, 0]) / 2.0 for a, b in _CONTOUR_PAIRS]
    halves = [abs(upright[b, 0] - upright[a, 0]) / 2.0 for a, b in _CONTOUR_PAIRS]
    half_width = max(float(np.mean(halves)), 1e-6)
    nose_x = float(upright[list(_NOSE_MIDLINE), 0].mean())
    yaw = math.asin(float(np.clip((nose_x - float(np.mean(mids))) / (NOSE_DEPTH * half_width), -1.0, 1.0)))

    mouth_y = float((upright[48, 1] + upright[54, 1]) / 2.0)  # eye line is y = 0 here
    if mouth_y <= 1e-6:
        pitch = 0.0
    else:
        ratio = float(upright[30, 1]) / mouth_y
        pitch = math.asin(float(np.clip((ratio - LEVEL_NOSE_RATIO) / NOSE_TIP_DEPTH, -1.0, 1.0)))
    return math.degrees(yaw), math.degrees(pitch), math.degrees(roll)
