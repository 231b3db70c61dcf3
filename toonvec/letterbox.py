"""A picture whose size or shape changed mid-clip, fitted into the first frame's geometry.

Why: clips joined from pieces (``cat a.ts b.ts``, screen and WebRTC recordings) change their
frame size, pixel shape or aspect part-way. The tracker and every format work in one geometry,
the first frame's, so a later frame is scaled to fit inside it as it is shown (its pixels' aspect
counted), centred, with black bars where its shape differs: a face keeps its proportions.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Geometry:
    """A frame's size in pixels and its pixels' aspect (width over height, 1.0 when unknown)."""

    width: int
    height: int
    sar: float = 1.0

    def __str__(self) -> str:
        shape = "" if abs(self.sar - 1.0) < 1e-9 else f" (pixel aspect {self.sar:.4g})"
        return f"{self.width}x{self.height}{shape}"


def sample_aspect(text: str) -> float:
    """``num/den`` as ffmpeg prints a sample aspect ratio; 1.0 for ``0/1`` (unknown) or junk."""
    numerator, _, denominator = text.partition("/")
    try:
        value = int(numerator) / int(denominator or "1")
    except (ValueError, ZeroDivisionError):
        return 1.0
    return value if value > 0 else 1.0


def fitted_size(source: Geometry, target: Geometry) -> tuple[int, int]:
    """The (width, height) ``source`` takes inside ``target``, its displayed shape kept."""
    shown = source.width * source.sar / target.sar  # its width in the target's pixels
    scale = min(target.width / shown, target.height / source.height)
    width = min(target.width, max(1, round(shown * scale)))
    height = min(target.height, max(1, round(source.height * scale)))
    return width, height


def fit(image: np.ndarray, source: Geometry, target: Geometry) -> np.ndarray:
    """``image`` (of ``source``'s size) scaled into ``target``'s, centred on black."""
    width, height = fitted_size(source, target)
    shrink = width * height < source.width * source.height
    scaled = cv2.resize(image, (width, height), interpolation=cv2.INTER_AREA if shrink else cv2.INTER_LINEAR)
    if (width, height) == (target.width, target.height):
        return scaled
    out = np.zeros((target.height, target.width, *image.shape[2:]), image.dtype)
    top, left = (target.height - height) // 2, (target.width - width) // 2
    out[top:top + height, left:left + width] = scaled
    return out
