"""Pupils from the darkest region inside each eye contour (landmark models give no pupil).

The eye contours come from the backend (:class:`toonvec.tracker.backend.FaceFix`), so this works
for any backend whose contour goes corner, upper lid, corner, lower lid. Inside the eye polygon the iris and pupil are the darkest area. The eye patch is blurred with
a kernel about the size of the iris, the darkest blurred pixel inside the (shrunken) polygon
is taken, and a darkness-weighted centroid around it gives a sub-pixel position. This costs
well under a millisecond per eye because the patch is tiny.

When the answer is doubtful (eye nearly closed, eye too small in the image, too little
contrast between the dark spot and the rest of the eye) the pupil falls back to the eye
centre; in between the two are blended by a confidence, so the pupil never jumps between
methods from one frame to the next.
"""

from __future__ import annotations

import math
import operator
from functools import reduce

import cv2
import numpy as np

from toonvec.contracts import Point

#: Below this eye width (pixels) the patch has too few pixels to find a pupil.
MIN_EYE_WIDTH = 12.0
#: Opening (lid distance / eye width) at and below which the eye counts as closed.
CLOSED_OPENING = 0.12
FULL_OPENING = 0.22
#: Relative contrast (eye median - darkest) / eye median that counts as a clear pupil.
LOW_CONTRAST = 0.08
HIGH_CONTRAST = 0.25


def _ramp(value: float, low: float, high: float) -> float:
    return min(max((value - low) / (high - low), 0.0), 1.0)


def _total(values: list[float]) -> float:
    """Left-to-right sum (no compensation): the same rounding whatever the Python version."""
    return reduce(operator.add, values)


def locate_pupil(gray: np.ndarray, eye: np.ndarray) -> tuple[Point, float]:
    """Pupil (x, y) in ``gray``'s coordinates for an eye contour, and a confidence in 0..1.

    ``eye`` is an (n, 2) polygon, n even and at least 4: one corner, the upper lid, the
    other corner at n / 2, the lower lid back (as :class:`~toonvec.tracker.backend.FaceFix`
    gives it). The result is a blend of the darkest-region estimate and the eye centre,
    weighted by the confidence; confidence 0 means the eye centre was returned.
    """
    points = eye.tolist()
    count = len(points)
    if count < 4 or count % 2:
        raise ValueError(f"an eye contour needs an even number of points (4 or more), not {count}")
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    centre = (_total(xs) / count, _total(ys) / count)
    half = count // 2
    (ax, ay), (dx, dy) = points[0], points[half]
    width = math.hypot(dx - ax, dy - ay)
    # Lid to lid across the eye: each upper-lid point against the lower-lid point facing it.
    gaps = [math.hypot(points[i][0] - points[count - i][0], points[i][1] - points[count - i][1])
            for i in range(1, half)]
    opening = _total(gaps) / (half - 1)
    if width < MIN_EYE_WIDTH:
        return centre, 0.0
    open_weight = _ramp(opening / width, CLOSED_OPENING, FULL_OPENING)
    if open_weight == 0.0:
        return centre, 0.0

    height, img_width = gray.shape[:2]
    margin = 2
    x0 = max(math.floor(min(xs)) - margin, 0)
    y0 = max(math.floor(min(ys)) - margin, 0)
    x1 = min(math.ceil(max(xs)) + margin + 1, img_width)
    y1 = min(math.ceil(max(ys)) + margin + 1, height)
    if x1 - x0 < 4 or y1 - y0 < 3:
        return centre, 0.0
    patch = gray[y0:y1, x0:x1].astype(np.float32)
    mask = np.zeros(patch.shape, np.uint8)
    cv2.fillConvexPoly(mask, np.round(eye - (x0, y0)).astype(np.int32), 1)
    if cv2.countNonZero(mask) < 6:
        return centre, 0.0
    # Keep the search away from the lid line and lashes, which are dark too.
    shrink = max(1, round(opening * 0.15))
    inner = cv2.erode(mask, np.ones((2 * shrink + 1, 2 * shrink + 1), np.uint8))
    if cv2.countNonZero(inner) < 4:
        inner = mask

    iris = max(1.0, width * 0.12)  # about the iris radius
    blurred = cv2.GaussianBlur(patch, (0, 0), iris / 2.0)
    darkest, _, (col, row), _ = cv2.minMaxLoc(blurred, mask=inner)
    median = float(np.median(patch[mask > 0]))
    contrast = (median - darkest) / max(median, 1.0)
    weight = open_weight * _ramp(contrast, LOW_CONTRAST, HIGH_CONTRAST)
    if weight == 0.0:
        return centre, 0.0

    # Darkness-weighted centroid in an iris-sized window around the minimum.
    r = math.ceil(iris)
    ry0, rx0 = max(row - r, 0), max(col - r, 0)
    window = blurred[ry0:row + r + 1, rx0:col + r + 1]
    darkness = np.maximum(median - window, 0.0) * mask[ry0:row + r + 1, rx0:col + r + 1]
    moments = cv2.moments(darkness)
    if moments["m00"] > 0:
        px, py = moments["m10"] / moments["m00"] + rx0, moments["m01"] / moments["m00"] + ry0
    else:
        px, py = float(col), float(row)
    return ((weight * (px + x0) + (1.0 - weight) * centre[0]),
            (weight * (py + y0) + (1.0 - weight) * centre[1])), weight


def locate_pupils(image: np.ndarray, left_eye: np.ndarray, right_eye: np.ndarray) -> tuple[Point, Point, float]:
    """(left pupil 3.5, right pupil 3.6, mean confidence) from a BGR or grey frame and the eye contours.

    Only the two small eye patches of a BGR frame are converted to grey.
    """
    results = []
    height, width = image.shape[:2]
    for eye in (left_eye, right_eye):
        x0 = int(max(0, np.floor(eye[:, 0].min()) - 4))
        y0 = int(max(0, np.floor(eye[:, 1].min()) - 4))
        x1 = int(min(width, np.ceil(eye[:, 0].max()) + 5))
        y1 = int(min(height, np.ceil(eye[:, 1].max()) + 5))
        if x1 - x0 < 2 or y1 - y0 < 2:
            centre = eye.mean(axis=0)
            results.append(((float(centre[0]), float(centre[1])), 0.0))
            continue
        patch = image[y0:y1, x0:x1]
        gray = patch if patch.ndim == 2 else cv2.cvtColor(patch, cv2.COLOR_BGR2GRAY)
        (px, py), confidence = locate_pupil(gray, eye - (x0, y0))
        results.append(((px + x0, py + y0), confidence))
    (left, c_left), (right, c_right) = results
    return left, right, (c_left + c_right) / 2.0
