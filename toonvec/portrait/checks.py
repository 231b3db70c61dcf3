"""What a photo shows besides geometry: a neutral face or not, glasses, brow thickness.

Every threshold is in the face's own units (its mouth width, its eye width, the work frame's
eye distance), so the checks do not depend on the photo's size. They warn; the model is still
built from the neutral geometry as far as the photo gives it (``--strict`` makes them errors).
"""

from __future__ import annotations

from collections.abc import Mapping

import cv2
import numpy as np

from ..contracts import Point
from .glasses import detect_glasses
from .segment import WORK_EYES, Regions

#: Inner-lip gap over mouth width above which the mouth is open (a closed mouth measures ~0.02).
OPEN_MOUTH = 0.06
#: Lid gap over eye width below which the eyes are closed (an open eye measures 0.25-0.4).
CLOSED_EYES = 0.12
#: Mouth corners raised above the lips' middle line by this share of the mouth width: a smile.
SMILE_LIFT = 0.10


def lid_gap(points: Mapping[str, Point]) -> float:
    """The eyes' mean lid gap over their mean width."""
    gaps = [abs(points[lo][1] - points[up][1]) for up, lo in (("3.2", "3.4"), ("3.1", "3.3"))]
    widths = [abs(points[a][0] - points[b][0]) for a, b in (("3.8", "3.12"), ("3.7", "3.11"))]
    return float(np.mean(gaps) / max(np.mean(widths), 1e-6))


def mouth_gap(points: Mapping[str, Point]) -> float:
    """The inner lips' gap over the mouth width."""
    return float(max(points["2.3"][1] - points["2.2"][1], 0.0) / max(points["8.3"][0] - points["8.4"][0], 1e-6))


def smile_lift(points: Mapping[str, Point]) -> float:
    """How far the mouth corners sit above the middle of the lips, over the mouth width."""
    middle = (points["8.1"][1] + points["8.2"][1]) / 2.0
    corners = (points["8.3"][1] + points["8.4"][1]) / 2.0
    return float((middle - corners) / max(points["8.3"][0] - points["8.4"][0], 1e-6))


def expression_warnings(points: Mapping[str, Point]) -> list[str]:
    """The ways this face is not neutral (work-frame or photo points: the measures are ratios)."""
    out = []
    if lid_gap(points) < CLOSED_EYES:
        out.append("eyes closed (the lids were opened to the base model's proportion)")
    if mouth_gap(points) > OPEN_MOUTH:
        out.append("mouth open (the model's mouth was closed)")
    if smile_lift(points) > SMILE_LIFT:
        out.append("smiling (the mouth corners stay raised)")
    return out


def glasses_suspected(regions: Regions) -> bool:
    """Whether the sitter wears glasses (:func:`~toonvec.portrait.glasses.detect_glasses`: the
    bridge and both temples as thin lines at one height, or two dark lenses)."""
    return detect_glasses(regions) is not None


def brow_thickness(regions: Regions, names: tuple[str, str]) -> tuple[float, float] | None:
    """The brow's thickness (work pixels) under its middle and its outer-middle point: the run of
    rows darker than halfway from the skin to the brow's darkest, or None when it is not dark."""
    grey = cv2.cvtColor(regions.image, cv2.COLOR_BGR2GRAY).astype(float)
    skin = float(np.median(grey[regions.skin > 0])) if regions.skin.any() else float(np.median(grey))
    u = WORK_EYES
    out = []
    for name in names:
        x, y = regions.points[name]
        x0, x1 = max(0, round(x - 0.05 * u)), round(x + 0.05 * u) + 1
        y0, y1 = max(0, round(y - 0.08 * u)), round(y + 0.35 * u)
        profile = grey[y0:y1, x0:x1].mean(axis=1)
        if profile.size < 3 or skin - profile.min() < 12:
            return None
        dark = profile < (skin + profile.min()) / 2.0
        start = int(np.argmax(dark))
        run = int(np.argmin(dark[start:])) if not dark[start:].all() else int(dark[start:].size)
        out.append(float(run))
    return out[0], out[1]
