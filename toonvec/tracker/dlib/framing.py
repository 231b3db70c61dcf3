"""Where the dlib tracker expects the face: a box calibrated on the landmarks, and the crop.

dlib's predictor was trained on detector boxes, so the box for a tracked frame is the
detector's box *relative to the rigid landmarks* (:class:`Calibration`), carried from frame
to frame on the landmarks. :class:`GreyCrop` converts the pixels around it to grey once per
frame, for both the landmark prediction and the cut check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from toonvec.tracker.backend import Box
from toonvec.tracker.dlib.layout import RIGID


@dataclass(frozen=True, slots=True)
class Calibration:
    """Detector box relative to the rigid landmarks: centre offset and size, in landmark-spread units."""

    dx: float
    dy: float
    width: float
    height: float

    @staticmethod
    def frame_of(landmarks: np.ndarray) -> tuple[np.ndarray, float]:
        """Centre and RMS spread of the rigid landmarks: the frame the box is measured in."""
        rigid = landmarks[list(RIGID)]
        centre = rigid.mean(axis=0)
        spread = float(np.sqrt(((rigid - centre) ** 2).sum(axis=1).mean()))
        return centre, max(spread, 1e-6)

    @classmethod
    def measure(cls, box: Box, landmarks: np.ndarray) -> Calibration:
        centre, spread = cls.frame_of(landmarks)
        x0, y0, x1, y1 = box
        return cls(((x0 + x1) / 2 - centre[0]) / spread, ((y0 + y1) / 2 - centre[1]) / spread,
                   (x1 - x0) / spread, (y1 - y0) / spread)

    def blend(self, other: Calibration, weight: float) -> Calibration:
        keep = 1.0 - weight
        return Calibration(self.dx * keep + other.dx * weight, self.dy * keep + other.dy * weight,
                           self.width * keep + other.width * weight, self.height * keep + other.height * weight)

    def box_for(self, landmarks: np.ndarray) -> Box:
        centre, spread = self.frame_of(landmarks)
        cx, cy = centre[0] + self.dx * spread, centre[1] + self.dy * spread
        hw, hh = self.width * spread / 2, self.height * spread / 2
        return (cx - hw, cy - hh, cx + hw, cy + hh)


def iou(a: Box, b: Box) -> float:
    """Intersection over union of two boxes: how a detection is matched to the face followed."""
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0



class GreyCrop:
    """The grey full-resolution pixels around a box (of a BGR or a grey frame): converted once, used
    for the cut check and the landmark prediction of the same frame."""

    __slots__ = ("gray", "x0", "y0")

    def __init__(self, image: np.ndarray, box: Box, margin: float) -> None:
        height, width = image.shape[:2]
        bw, bh = box[2] - box[0], box[3] - box[1]
        self.x0 = int(min(max(0, math.floor(box[0] - margin * bw)), max(width - 1, 0)))
        self.y0 = int(min(max(0, math.floor(box[1] - margin * bh)), max(height - 1, 0)))
        x1 = int(max(min(width, math.ceil(box[2] + margin * bw)), self.x0 + 1))
        y1 = int(max(min(height, math.ceil(box[3] + margin * bh)), self.y0 + 1))
        patch = image[self.y0:y1, self.x0:x1]
        self.gray = np.ascontiguousarray(patch) if patch.ndim == 2 else cv2.cvtColor(patch, cv2.COLOR_BGR2GRAY)

    def thumbnail(self, box: Box) -> np.ndarray | None:
        """The box as a 16x16 patch, zero mean and unit norm; None when off the picture or flat."""
        height, width = self.gray.shape
        x0, y0 = int(max(0, box[0] - self.x0)), int(max(0, box[1] - self.y0))
        x1, y1 = int(min(width, box[2] - self.x0)), int(min(height, box[3] - self.y0))
        if x1 - x0 < 4 or y1 - y0 < 4:
            return None
        step = max(1, min(x1 - x0, y1 - y0) // 32)  # subsample first: 16x16 needs few pixels
        patch = self.gray[y0:y1:step, x0:x1:step]
        patch = cv2.resize(patch, (16, 16), interpolation=cv2.INTER_AREA).astype(np.float32).ravel()
        patch -= patch.mean()
        norm = float(np.linalg.norm(patch))
        return None if norm < 16.0 else patch / norm
