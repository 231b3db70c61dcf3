"""How expressive a cartoon is, measured the same way in the tests and the benchmark (issue #12).

Poses are compared with the person through shares that do not depend on scale: the eye
height over the model's open height, the inner-lip gap over the mouth width.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from toonvec.contracts import Pose
from toonvec.model import FaceModel

#: The points that move when the lips part (left out when a pose is compared with neutral).
LIPS = ("2.2", "2.3", "8.1", "8.2", "8.9", "8.10")


def eye_share(pose: Pose, model: FaceModel) -> float:
    """Cartoon eye height (both eyes' lid gaps, mean) over the model's open height."""
    p = pose.points
    return ((p["3.3"][1] - p["3.1"][1]) + (p["3.4"][1] - p["3.2"][1])) / 2.0 / model.parameters.eye_height


def opening(pose: Pose) -> float:
    """The cartoon's inner-lip gap over its mouth width."""
    p = pose.points
    return (p["2.3"][1] - p["2.2"][1]) / (p["8.3"][0] - p["8.4"][0])


def distance_from_neutral(pose: Pose, model: FaceModel, skip: Sequence[str] = ()) -> float:
    """The largest point distance from the model's neutral, in model inter-ocular distances."""
    return max(math.dist(pose.points[k], model.points[k]) for k in pose.points if k not in skip) / model.inter_ocular


def spearman(a: Sequence[float], b: Sequence[float]) -> float:
    """Rank correlation (ties share their mean rank)."""

    def ranks(v: Sequence[float]) -> np.ndarray:
        values = np.asarray(v, dtype=float)
        r = np.empty(len(values))
        r[values.argsort(kind="stable")] = np.arange(len(values))
        for x in np.unique(values):
            r[values == x] = r[values == x].mean()
        return r

    return float(np.corrcoef(ranks(a), ranks(b))[0, 1])


def steady_clip(source: Path, path: Path) -> Path:
    """``source``'s first 18 frames (blink-smile's still, neutral face) played forwards and back, 2 s at 30 fps."""
    capture = cv2.VideoCapture(str(source))
    frames = [capture.read()[1] for _ in range(18)]
    capture.release()
    loop = (frames + frames[-2:0:-1]) * 2
    height, width = loop[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), 30.0, (width, height))
    for frame in loop:
        writer.write(frame)
    writer.release()
    return path
